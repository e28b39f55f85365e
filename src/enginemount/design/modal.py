"""Rigid-body modes inside the NLP: the undamped modes ``K phi = lambda M phi`` of the
time-averaged system, identified by their kinetic-energy fractions, with exact first
derivatives.

For mode ``i`` (``phi_i^T M phi_i = 1``) the kinetic-energy fraction of DOF ``k`` is
``e_ik = phi_ik (M phi_i)_k`` (``sum_i e_ik = 1``). "The bounce mode" is the one whose
fraction in ``u3`` is largest; but where two modes share a DOF (an avoided crossing of
bounce and pitch, say) that choice jumps from one mode to the other, and with it the
frequency: a constraint on it would be discontinuous. Inside the NLP the mode of DOF
``k`` is therefore the energy-weighted blend, with weights ``w_i = e_ik^m`` (``m = 8``)::

    lambda*_k = sum_i w_i lambda_i / sum_i w_i,   e*_k = sum_i w_i e_ik / sum_i w_i

Both are smooth. For a decoupled mode they equal the dominant mode's values (a mode
with fraction 0.97 against 0.03 elsewhere weighs (0.03/0.97)^8 ~ 1e-12); ``e*_k`` never
exceeds the largest fraction, so ``e*_k >= threshold`` implies that the dominant mode
has at least that fraction (a conservative decoupling constraint).

Modes closer than :data:`CLUSTER_WIDTH` in frequency count as one. Where a mode of
another DOF crosses the bounce mode with almost no coupling (on an engine that is nearly
symmetric left to right, lateral and bounce), the two eigenvectors swap within a design
change of the order of the coupling, and in between each is half one, half the other: the
fraction ``e_ik`` of either drops to about half over a sliver of the design space, a notch
that Ipopt's steps jump across and its quasi-Newton model cannot represent (on the
24-variable inline-4 with a full-load case, ``e*`` fell from 0.900 to 0.64 within 5 % of
one Ipopt step). Only the span of such a pair is determined by the design, not its
basis, and the sum of the pair's fractions is the fraction of the span. So the values
averaged into ``e*`` are the merged fractions::

    ẽ_ik = sum_j g(z_ij) e_jk,   z_ij = (lambda_i - lambda_j) / (w (|lambda_i| + |lambda_j|)),
    g(z) = (1 - z^2)^3 for |z| < 1, else 0,      e*_k = sum_i w_i ẽ_ik / sum_i w_i

(``z_ij`` is about the relative frequency difference over ``w``); the weights stay
``e_ik^m``, which single out one member of a merged pair away from the crossing and
average equal values at it. ``g`` is twice continuously differentiable; for modes more
than ``w`` apart ``ẽ = e`` exactly, so ``e*`` is the former blend wherever no two modes
are that close. ``e*_k`` never exceeds the largest merged fraction, which the
verification checks (:func:`identified_modes`).

Derivatives for distinct eigenvalues (symmetric perturbations)::

    d lambda_i = phi_i^T (dK - lambda_i dM) phi_i
    d phi_i    = sum_{j != i} phi_j phi_j^T (dK - lambda_i dM) phi_i / (lambda_i - lambda_j)
                 - 1/2 (phi_i^T dM phi_i) phi_i
    d e_ik     = d phi_ik (M phi_i)_k + phi_ik (dM phi_i + M d phi_i)_k
    d ẽ_ik     = sum_j g_ij d e_jk + g'(z_ij) e_jk (dz_ij/dlambda_i d lambda_i
                 + dz_ij/dlambda_j d lambda_j)

For a pair of exactly equal eigenvalues the rotation terms of ``d phi`` (``1/0``) are
dropped: they cancel in the merged fractions, where ``g = 1`` for the pair.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sl

from enginemount.design.symbolic import ModalCallback, ModalJacobian

__all__ = ["BLEND_POWER", "CLUSTER_WIDTH", "modal_energy", "merged_fractions",
           "identified_modes", "blended_modes", "blended_modes_jacobian", "merged_derivatives",
           "ModeCallback"]

#: ``m`` of the weights ``e_ik^m`` (module docstring).
BLEND_POWER = 8

#: ``w``: modes whose frequencies differ by less than about this fraction count as one
#: (module docstring). 1 %: the half-power bandwidth of a mount with 0.5 % of critical
#: damping; closer modes cannot be told apart by a modal test or a forced response.
CLUSTER_WIDTH = 0.01


def modal_energy(K: np.ndarray, M: np.ndarray):
    """``(lambda (n,), Phi (n, n) columns M-normalised, E (n, n) with E[i, k] = e_ik)``."""
    lam, Phi = sl.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
    E = (Phi * (0.5 * (M + M.T) @ Phi)).T
    return lam, Phi, E


def _closeness(lam, width):
    """``G`` (n, n) with ``G_ij = g(z_ij)``, and ``g'(z_ij) dz_ij/dlambda_i``,
    ``g'(z_ij) dz_ij/dlambda_j`` (module docstring)."""
    li, lj = lam[:, None], lam[None, :]
    s = np.abs(li) + np.abs(lj)
    s = np.where(s > 0, s, 1.0)
    z = (li - lj) / (width * s)
    inside = np.abs(z) < 1
    z = np.where(inside, z, 0.0)
    G = np.where(inside, (1 - z**2) ** 3, 0.0)
    gp = np.where(inside, -6 * z * (1 - z**2) ** 2, 0.0)
    dzi = (s - (li - lj) * np.sign(li)) / (width * s**2)
    dzj = (-s - (li - lj) * np.sign(lj)) / (width * s**2)
    return G, gp * dzi, gp * dzj


def merged_fractions(lam, E, width: float = CLUSTER_WIDTH):
    """``ẽ`` (n, n): the kinetic-energy fractions with modes closer than ``width`` in
    frequency merged (module docstring); ``E`` itself where no two modes are that close."""
    G = _closeness(lam, width)[0]
    if np.count_nonzero(G) == G.shape[0]:
        return E
    return G @ E


def identified_modes(K, M, dofs, width: float = CLUSTER_WIDTH):
    """For each DOF in ``dofs``: ``(lambda, e)`` of the mode with the largest merged
    kinetic-energy fraction ``ẽ`` in it (module docstring: modes closer than ``width``
    in frequency count as one). Returns two arrays of shape (len(dofs),)."""
    lam, _, E = modal_energy(K, M)
    E = merged_fractions(lam, E, width)
    idx = [int(np.argmax(E[:, k])) for k in dofs]
    return lam[idx], np.array([E[i, k] for i, k in zip(idx, dofs, strict=True)])


def blended_modes(K, M, dofs, power: int = BLEND_POWER, width: float = CLUSTER_WIDTH):
    """``(lambda*, e*)`` per DOF in ``dofs`` (module docstring), shape (len(dofs),): the
    weights ``e_ik^m`` of the individual fractions, the merged fractions ``ẽ_ik`` as the
    values of ``e*``."""
    lam, _, E = modal_energy(K, M)
    Et = merged_fractions(lam, E, width)
    out_l, out_e = [], []
    for k in dofs:
        w = E[:, k] ** power
        out_l.append(w @ lam / w.sum())
        out_e.append(w @ Et[:, k] / w.sum())
    return np.array(out_l), np.array(out_e)


def _mode_derivatives(K, M):
    """``lam, E`` and their derivatives with respect to symmetric perturbations of K and
    M: ``dlam_K, dlam_M`` (n, n, n) [i, a, b] and ``dE_K, dE_M`` (n, n, n, n)
    [i, k, a, b]."""
    n = K.shape[0]
    Ms = 0.5 * (M + M.T)
    lam, Phi, E = modal_energy(K, M)
    MPhi = Ms @ Phi
    dlK = np.einsum("ai,bi->iab", Phi, Phi)
    dlM = -lam[:, None, None] * dlK
    dEK = np.zeros((n, n, n, n))
    dEM = np.zeros((n, n, n, n))
    for i in range(n):
        p = Phi[:, i]
        gap = lam[i] - lam
        gap[gap == 0] = np.inf      # i itself, and an exactly equal eigenvalue (docstring)
        gap[i] = np.inf
        W = np.einsum("aj,j,mj->am", Phi, 1.0 / gap, Phi)
        dphiK = np.einsum("am,b->abm", W, p)
        dphiK = 0.5 * (dphiK + dphiK.transpose(1, 0, 2))
        dphiM = -lam[i] * dphiK - 0.5 * np.einsum("a,b,m->abm", p, p, p)
        for k in range(n):
            dEK[i, k] = dphiK[:, :, k] * MPhi[k, i] + p[k] * np.einsum("m,abm->ab", Ms[k],
                                                                        dphiK)
            extra = np.zeros((n, n))
            extra[k, :] += 0.5 * p
            extra[:, k] += 0.5 * p
            dEM[i, k] = (dphiM[:, :, k] * MPhi[k, i]
                         + p[k] * (np.einsum("m,abm->ab", Ms[k], dphiM) + extra))
    return lam, E, dlK, dlM, dEK, dEM


def merged_derivatives(K, M, width: float = CLUSTER_WIDTH):
    """:func:`_mode_derivatives`, and the merged fractions ``ẽ`` with their derivatives
    ``dẽ_K``, ``dẽ_M`` (module docstring)."""
    lam, E, dlK, dlM, dEK, dEM = _mode_derivatives(K, M)
    G, gi, gj = _closeness(lam, width)
    if np.count_nonzero(G) == G.shape[0]:
        return lam, E, dlK, dlM, dEK, dEM, E, dEK, dEM
    merged = [G @ E]
    for dl, dE in ((dlK, dEK), (dlM, dEM)):
        merged.append(np.einsum("ij,jkab->ikab", G, dE)
                      + np.einsum("ij,jk,iab->ikab", gi, E, dl)
                      + np.einsum("ij,jk,jab->ikab", gj, E, dl))
    return (lam, E, dlK, dlM, dEK, dEM, *merged)


def blended_modes_jacobian(K, M, dofs, power: int = BLEND_POWER,
                           width: float = CLUSTER_WIDTH):
    """Jacobians of :func:`blended_modes` with respect to ``vec(K)`` and ``vec(M)``
    (column-major): four arrays of shape (len(dofs), n*n)."""
    lam, E, dlK, dlM, dEK, dEM, Et, dEtK, dEtM = merged_derivatives(K, M, width)
    rows = {"lk": [], "lm": [], "ek": [], "em": []}
    for k in dofs:
        e, et = E[:, k], Et[:, k]
        w = e ** power
        W = w.sum()
        ls, es = w @ lam / W, w @ et / W
        for key, dl, dE, dEt in (("k", dlK, dEK, dEtK), ("m", dlM, dEM, dEtM)):
            de, det = dE[:, k], dEt[:, k]                     # (i, a, b)
            dw = power * e[:, None, None] ** (power - 1) * de
            dW = dw.sum(0)
            dls = (np.einsum("iab,i->ab", dw, lam) + np.einsum("i,iab->ab", w, dl)
                   - ls * dW) / W
            des = (np.einsum("iab,i->ab", dw, et) + np.einsum("i,iab->ab", w, det)
                   - es * dW) / W
            rows["l" + key].append(dls.ravel(order="F"))
            rows["e" + key].append(des.ravel(order="F"))
    return tuple(np.array(rows[k]) for k in ("lk", "lm", "ek", "em"))


class _ModeJacobian(ModalJacobian):
    @staticmethod
    def out_shapes(m):
        return [lambda n: (m, 1)] * 2

    @staticmethod
    def jacobian_shapes(m):
        return [lambda n: (m, n * n)] * 4

    def values(self, K, M):
        return blended_modes_jacobian(K, M, self.dofs)


class ModeCallback(ModalCallback):
    """``(vec K, vec M) -> (lambda*, e*)`` of the modes of ``dofs``
    (:func:`blended_modes`), with the exact Jacobian (module docstring)."""

    jacobian_type = _ModeJacobian

    def shapes(self, m):
        return [lambda n: (m, 1)] * 2

    def values(self, K, M):
        return blended_modes(K, M, self.dofs)
