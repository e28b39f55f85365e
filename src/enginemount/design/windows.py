"""Frequency windows of named modes inside the NLP: a conservative, smooth formulation.

The verification (:func:`~enginemount.design.verify.mode_window_check`) takes "the bounce
mode" to be the mode with the largest merged kinetic-energy fraction ``ẽ_ik`` in the
window's DOF ``k`` (:func:`~enginemount.design.modal.identified_modes`) and checks its
frequency. Which mode that is jumps where two modes share the DOF, so the NLP cannot
bound that mode's frequency directly. The energy-weighted blend of
:mod:`~enginemount.design.modal` is smooth, but it is not conservative: where two modes
share a DOF, the blend's frequency can lie inside a window that the dominant mode breaks.

Here every mode that could be the dominant one is bounded instead. Mode ``i`` is a
*candidate* of DOF ``k`` with the weight::

    h_ik = s(a_ik),   a_ik = ẽ_ik - max_{j != i} ẽ_jk,
    s(a) = 1 for a >= 0,  0 for a <= -delta,  t^3 (10 - 15 t + 6 t^2) between,
    t = (a + delta) / delta

(``delta`` = :data:`CANDIDATE_MARGIN`; ``s`` is twice continuously differentiable). The
dominant mode has ``a >= 0``, so ``h = 1``; a mode whose fraction is more than ``delta``
below the largest has ``h = 0``. The window's rows, one per mode::

    lambda_min <= h_ik lambda_i + (1 - h_ik) c <= lambda_max,
    lambda_min, lambda_max = (2 pi min_hz)^2, (2 pi max_hz)^2 (0 and inf if not given),
    c = (lambda_min + lambda_max) / 2, or 2 lambda_min without max_hz

(each divided by the larger finite bound, as every static row). With ``h = 1`` a row is
the window on that mode, the blend's former row with ``lambda_i`` in place of ``lambda*``;
with ``h = 0`` it is the constant ``c``, strictly inside (no degenerate rows, no pull of a
barrier on modes that are not the window's); between, ``lambda_i`` is held partly.
So rows that hold imply that the
dominant mode's frequency lies in the window: the NLP's feasible set lies inside the
verification's. The price is that a mode within ``delta`` of the dominant fraction must
meet the window too (in part, as ``h`` rises from 0 to 1): where two modes share a DOF
almost equally, both count as that DOF's mode.

``max_{j != i}`` switches between modes where the two largest other fractions tie. For
the dominant mode ``a >= 0`` there, where ``s`` is flat, so its row stays smooth; for a
partial candidate (``-delta < a < 0``) whose two larger neighbours tie, ``a`` and its row
have a kink there. Elsewhere the rows are continuously differentiable wherever the
merged fractions of :mod:`~enginemount.design.modal` are. Conservativeness holds at the
kinks too.

Derivatives: ``d h_ik = s'(a_ik) (d ẽ_ik - d ẽ_jk)`` with ``j`` the other mode of the
largest fraction, ``d lambda_i = phi_i^T (dK - lambda_i dM) phi_i``.
"""

from __future__ import annotations

import numpy as np

from enginemount.design.modal import (
    CLUSTER_WIDTH,
    merged_derivatives,
    merged_fractions,
    modal_energy,
)
from enginemount.design.symbolic import COL, JAC, ModalCallback, ModalJacobian

__all__ = ["CANDIDATE_MARGIN", "candidate_weights", "candidate_weights_jacobian",
           "WindowCallback"]

#: ``delta`` (module docstring): modes whose merged fraction in a window's DOF is within
#: 0.1 of the largest are held to the window. A tenth of the DOF's energy: below that, a
#: modal test tells the two modes apart as "mostly bounce" and "partly bounce".
CANDIDATE_MARGIN = 0.1


def _step(a, delta):
    """``s(a)`` and ``s'(a)`` (module docstring)."""
    t = np.clip((a + delta) / delta, 0.0, 1.0)
    return t**3 * (10 - 15 * t + 6 * t**2), 30 * t**2 * (1 - t) ** 2 / delta


def _gaps(Et, dofs):
    """``a`` (m, n) with ``a[r, i] = ẽ_ik - max_{j != i} ẽ_jk`` for ``k = dofs[r]``, and
    the index ``j`` of that maximum."""
    n = Et.shape[0]
    a = np.empty((len(dofs), n))
    other = np.empty((len(dofs), n), dtype=int)
    for r, k in enumerate(dofs):
        col = Et[:, k]
        for i in range(n):
            rest = np.delete(np.arange(n), i)
            j = rest[int(np.argmax(col[rest]))]
            a[r, i], other[r, i] = col[i] - col[j], j
    return a, other


def candidate_weights(K, M, dofs, margin: float = CANDIDATE_MARGIN,
                      width: float = CLUSTER_WIDTH):
    """``(lambda (n,), H (len(dofs), n))``: the eigenvalues of ``K phi = lambda M phi``,
    ascending, and the candidate weights ``H[r, i] = h_ik`` of each mode for the DOF
    ``k = dofs[r]`` (module docstring)."""
    lam, _, E = modal_energy(K, M)
    a, _ = _gaps(merged_fractions(lam, E, width), tuple(dofs))
    return lam, _step(a, margin)[0]


def candidate_weights_jacobian(K, M, dofs, margin: float = CANDIDATE_MARGIN,
                               width: float = CLUSTER_WIDTH):
    """Jacobians of :func:`candidate_weights` with respect to ``vec(K)`` and ``vec(M)``
    (column-major): ``dlambda/dK, dlambda/dM`` of shape (n, n*n) and ``dH/dK, dH/dM`` of
    shape (len(dofs) * n, n*n), the rows of ``H`` in column-major order (``r + m i``)."""
    dofs = tuple(dofs)
    lam, _, dlK, dlM, _, _, Et, dEtK, dEtM = merged_derivatives(K, M, width)
    n, m = lam.size, len(dofs)
    a, other = _gaps(Et, dofs)
    ds = _step(a, margin)[1]
    out = [dlK.reshape(n, n * n, order="F"), dlM.reshape(n, n * n, order="F")]
    for dEt in (dEtK, dEtM):
        J = np.zeros((m * n, n * n))
        for r, k in enumerate(dofs):
            for i in range(n):
                if ds[r, i] != 0.0:
                    d = ds[r, i] * (dEt[i, k] - dEt[other[r, i], k])
                    J[r + m * i] = d.ravel(order="F")
        out.append(J)
    return tuple(out)


class _WindowJacobian(ModalJacobian):
    @staticmethod
    def out_shapes(m):
        return [COL, lambda n: (m, n)]

    @staticmethod
    def jacobian_shapes(m):
        return [JAC, JAC, lambda n: (m * n, n * n), lambda n: (m * n, n * n)]

    def values(self, K, M):
        return candidate_weights_jacobian(K, M, self.dofs)


class WindowCallback(ModalCallback):
    """``(vec K, vec M) -> (lambda (n, 1), H (len(dofs), n))`` of
    :func:`candidate_weights`, with the exact Jacobian (module docstring)."""

    jacobian_type = _WindowJacobian

    def shapes(self, m):
        return [COL, lambda n: (m, n)]

    def values(self, K, M):
        return candidate_weights(K, M, self.dofs)
