"""Gauss-Legendre collocation for the monodromy of ``M(t) q'' + D(t) q' + K(t) q = 0``.

The ``s``-stage Gauss-Legendre method has order ``2s``, is A-stable and symplectic
(undamped Lagrangian systems keep their multipliers on the unit circle), and its error
per step on an oscillation of frequency ``w`` is the Pade error of the diagonal
``[s/s]`` approximant of ``exp``, ``(s!)^2 / ((2s)! (2s+1)!) (h w)^(2s+1)``. With
``s = 8`` (order 16) a step may span a third of the fastest natural period at 1e-8,
where RK4 needs hundreds of steps per period: that is what makes low speeds cheap.

The method is applied to the second-order form directly, so no ``M^-1`` is formed.
With stage accelerations ``a_i`` (velocity stages eliminated),

    M_i a_i + sum_k (h a_ik D_i + h^2 (A^2)_ik K_i) a_k = -K_i q0 - (h c_i K_i + D_i) v0

one ``sn x sn`` solve per step with the ``2n`` columns of ``[q0, v0] = I``, and

    q1 = q0 + h v0 + h^2 sum_i (b A)_i a_i,    v1 = v0 + h sum_i b_i a_i.

This is algebraically the same step as the first-order collocation (``2sn`` unknowns)
at a quarter of its unknowns' cube (tested against it).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numpy.polynomial import legendre

from .errors import ModelError
from .rk4 import CHUNK, ordered_product
from .system import PeriodicSystem, check_mass

__all__ = ["gauss_tableau", "monodromy_gauss", "pade_error_constant"]

def _chunk(stages: int) -> int:
    """Steps per vectorised chunk for ``stages`` stages (about :data:`CHUNK` nodes)."""
    return max(64, CHUNK // stages)


@cache
def gauss_tableau(stages: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Butcher tableau ``(A, b, c)`` of the ``stages``-stage Gauss-Legendre method.

    ``c`` are the Gauss nodes on [0, 1], ``b`` the weights, and
    ``A_ij = int_0^{c_i} l_j`` with ``l_j`` the Lagrange basis on ``c``, computed through
    the Legendre expansion ``l_j = b_j sum_k (2k+1) P_k(c_j) P_k`` (shifted), which
    stays accurate where a Vandermonde inverse does not (``stages`` > 10).
    """
    s = int(stages)
    if s < 1:
        raise ValueError(f"`stages` must be >= 1, got {stages}")
    x, w = legendre.leggauss(s)
    c, b = (x + 1.0) / 2.0, w / 2.0

    def P(k, arg):
        return legendre.legval(arg, np.eye(k + 1)[k])

    # int_0^{c} P_k(2 tau - 1) dtau = (P_{k+1}(x) - P_{k-1}(x)) / (2 (2k+1)), k >= 1
    integ = np.empty((s, s))
    integ[:, 0] = c
    for k in range(1, s):
        integ[:, k] = (P(k + 1, x) - P(k - 1, x)) / (2 * (2 * k + 1))
    Pc = np.stack([P(k, x) for k in range(s)], axis=1)
    A = (integ * (2 * np.arange(s) + 1)) @ Pc.T * b[None, :]
    for arr in (A, b, c):
        arr.setflags(write=False)
    return A, b, c


def pade_error_constant(stages: int) -> float:
    """``(s!)^2 / ((2s)! (2s+1)!)``: the local error constant of ``s``-stage Gauss."""
    s = int(stages)
    return math.factorial(s) ** 2 / (math.factorial(2 * s) * math.factorial(2 * s + 1))


def monodromy_gauss(system: PeriodicSystem, steps: int, stages: int = 8,
                    trace: bool = True):
    """Monodromy ``X(T)`` (state ``[q; q']``) by ``stages``-stage Gauss-Legendre.

    Parameters
    ----------
    system : PeriodicSystem
    steps : int
        Equal steps over one period.
    stages : int
        Stages ``s``; the order is ``2s``.
    trace : bool
        Integrate ``tr P`` too (an ``M^-1`` per node, about 15 % of the work);
        otherwise ``trace_integral`` is None.

    Returns
    -------
    X : ndarray, shape (2n, 2n)
    trace_integral : float or None
        Gauss quadrature (same nodes) of ``tr P = -tr(M^-1 D)`` over the period, for
        Liouville's formula.
    """
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"`steps` must be >= 1, got {steps}")
    A, b, c = gauss_tableau(stages)
    s, n = len(c), system.n
    h = system.period / steps
    CC = np.stack([h * A, h * h * (A @ A)], axis=-1)[None, :, None, :, :]  # (1,s,1,s,2)
    hc = (h * c)[None, :, None, None]
    wq, wv = h * h * (b @ A), h * b
    E = np.eye(2 * n)
    E[:n, n:] = h * np.eye(n)
    X = np.eye(2 * n)
    trace_int = 0.0
    chunk = _chunk(s)
    for start in range(0, steps, chunk):
        k = np.arange(start, min(start + chunk, steps))
        B = k.size
        coef = system.evaluate(((k[:, None] + c[None, :]) * h).ravel())
        check_mass(coef)
        M, D, K = (a.reshape(B, s, n, n) for a in (coef.M, coef.D, coef.K))
        # G[b, i, p, k, q] = h A_ik D_i[p, q] + h^2 (A^2)_ik K_i[p, q] (+ M_i on i = k)
        G = np.matmul(CC, np.stack([D, K], axis=-2))
        for i in range(s):
            G[:, i, :, i, :] += M[:, i]
        R = np.empty((B, s, n, 2 * n))
        np.negative(K, out=R[..., :n])
        np.negative(D + hc * K, out=R[..., n:])
        try:
            acc = np.linalg.solve(G.reshape(B, s * n, s * n), R.reshape(B, s * n, 2 * n))
        except np.linalg.LinAlgError as exc:
            raise ModelError(f"Gauss-Legendre stage system is singular ({exc})") from None
        acc = acc.reshape(B, s, n, 2 * n)
        Phi = np.empty((B, 2 * n, 2 * n))
        Phi[:] = E
        Phi[:, :n] += np.einsum("i,kipq->kpq", wq, acc)
        Phi[:, n:] += np.einsum("i,kipq->kpq", wv, acc)
        if not np.isfinite(Phi).all():
            check_mass(coef)   # names a non-finite coefficient, if that is the cause
            raise ModelError("Gauss-Legendre step matrices are not finite")
        X = ordered_product(Phi) @ X
        if trace:
            trZ = np.einsum("kij,kji->k", np.linalg.inv(coef.M), coef.D).reshape(B, s)
            trace_int -= h * float((trZ * b[None, :]).sum())
    return X, (trace_int if trace else None)
