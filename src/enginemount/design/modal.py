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
has at least that fraction (a conservative decoupling constraint). The verification
reports the dominant mode itself (:func:`identified_modes`).

Derivatives for distinct eigenvalues (symmetric perturbations)::

    d lambda_i = phi_i^T (dK - lambda_i dM) phi_i
    d phi_i    = sum_{j != i} phi_j phi_j^T (dK - lambda_i dM) phi_i / (lambda_i - lambda_j)
                 - 1/2 (phi_i^T dM phi_i) phi_i
    d e_ik     = d phi_ik (M phi_i)_k + phi_ik (dM phi_i + M d phi_i)_k
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.linalg as sl

from enginemount.design.symbolic import VEC, DenseCallback

__all__ = ["BLEND_POWER", "modal_energy", "identified_modes", "blended_modes",
           "blended_modes_jacobian", "ModeCallback"]

#: ``m`` of the weights ``e_ik^m`` (module docstring).
BLEND_POWER = 8


def modal_energy(K: np.ndarray, M: np.ndarray):
    """``(lambda (n,), Phi (n, n) columns M-normalised, E (n, n) with E[i, k] = e_ik)``."""
    lam, Phi = sl.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
    E = (Phi * (0.5 * (M + M.T) @ Phi)).T
    return lam, Phi, E


def identified_modes(K, M, dofs):
    """For each DOF in ``dofs``: ``(lambda, e)`` of the mode with the largest
    kinetic-energy fraction in it. Returns two arrays of shape (len(dofs),)."""
    lam, _, E = modal_energy(K, M)
    idx = [int(np.argmax(E[:, k])) for k in dofs]
    return lam[idx], np.array([E[i, k] for i, k in zip(idx, dofs, strict=True)])


def blended_modes(K, M, dofs, power: int = BLEND_POWER):
    """``(lambda*, e*)`` per DOF in ``dofs`` (module docstring), shape (len(dofs),)."""
    lam, _, E = modal_energy(K, M)
    out_l, out_e = [], []
    for k in dofs:
        w = E[:, k] ** power
        out_l.append(w @ lam / w.sum())
        out_e.append(w @ E[:, k] / w.sum())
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


def blended_modes_jacobian(K, M, dofs, power: int = BLEND_POWER):
    """Jacobians of :func:`blended_modes` with respect to ``vec(K)`` and ``vec(M)``
    (column-major): four arrays of shape (len(dofs), n*n)."""
    lam, E, dlK, dlM, dEK, dEM = _mode_derivatives(K, M)
    rows = {"lk": [], "lm": [], "ek": [], "em": []}
    for k in dofs:
        e = E[:, k]
        w = e ** power
        W = w.sum()
        ls, es = w @ lam / W, w @ e / W
        for key, dl, dE in (("k", dlK, dEK), ("m", dlM, dEM)):
            de = dE[:, k]                                     # (i, a, b)
            dw = power * e[:, None, None] ** (power - 1) * de
            dW = dw.sum(0)
            dls = (np.einsum("iab,i->ab", dw, lam) + np.einsum("i,iab->ab", w, dl)
                   - ls * dW) / W
            des = (np.einsum("iab,i->ab", dw, e) + np.einsum("i,iab->ab", w, de)
                   - es * dW) / W
            rows["l" + key].append(dls.ravel(order="F"))
            rows["e" + key].append(des.ravel(order="F"))
    return tuple(np.array(rows[k]) for k in ("lk", "lm", "ek", "em"))


class _ModeJacobian(DenseCallback):
    ins = [VEC, VEC, lambda n: (n, 1), lambda n: (n, 1)]

    def __init__(self, name, n, dofs, opts=None):
        self.dofs = tuple(dofs)
        m = len(self.dofs)
        self.outs = [lambda n: (m, n * n)] * 4
        DenseCallback.__init__(self, name, n, opts)

    def get_sparsity_in(self, i):
        m = len(self.dofs)
        shapes = [(self.n * self.n, 1), (self.n * self.n, 1), (m, 1), (m, 1)]
        return ca.Sparsity.dense(*shapes[i])

    def eval(self, arg):
        n = self.n
        K = np.array(arg[0]).reshape(n, n, order="F")
        M = np.array(arg[1]).reshape(n, n, order="F")
        return [ca.DM(a) for a in blended_modes_jacobian(K, M, self.dofs)]


class ModeCallback(DenseCallback):
    """``(vec K, vec M) -> (lambda*, e*)`` of the modes of ``dofs``
    (:func:`blended_modes`), with the exact Jacobian (module docstring)."""

    ins = [VEC, VEC]

    def __init__(self, name: str, n: int, dofs, opts=None):
        self.dofs = tuple(int(k) for k in dofs)
        m = len(self.dofs)
        self.outs = [lambda n: (m, 1)] * 2
        DenseCallback.__init__(self, name, n, opts)

    def eval(self, arg):
        n = self.n
        K = np.array(arg[0]).reshape(n, n, order="F")
        M = np.array(arg[1]).reshape(n, n, order="F")
        lam, e = blended_modes(K, M, self.dofs)
        return [ca.DM(lam), ca.DM(e)]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _ModeJacobian(name, self.n, self.dofs, opts)
        return self._jac
