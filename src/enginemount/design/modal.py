"""Rigid-body modes inside the NLP: the undamped modes ``K phi = lambda M phi`` of the
time-averaged system, identified by their kinetic-energy fractions, with exact first
derivatives.

For mode ``i`` (``phi_i^T M phi_i = 1``) the kinetic-energy fraction of DOF ``k`` is
``e_ik = phi_ik (M phi_i)_k``. The mode that a window names is the one with the largest
fraction in the window's DOF. For distinct eigenvalues (symmetric perturbations)::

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

__all__ = ["modal_energy", "identified_modes", "identified_modes_jacobian", "ModeCallback"]


def modal_energy(K: np.ndarray, M: np.ndarray):
    """``(lambda (n,), Phi (n, n) columns M-normalised, E (n, n) with E[i, k] = e_ik)``."""
    lam, Phi = sl.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
    E = (Phi * (M @ Phi)).T
    return lam, Phi, E


def identified_modes(K, M, dofs):
    """For each DOF in ``dofs``: ``(lambda, e)`` of the mode with the largest
    kinetic-energy fraction in it. Returns two arrays of shape (len(dofs),)."""
    lam, _, E = modal_energy(K, M)
    idx = [int(np.argmax(E[:, k])) for k in dofs]
    return lam[idx], np.array([E[i, k] for i, k in zip(idx, dofs, strict=True)])


def identified_modes_jacobian(K, M, dofs):
    """Jacobians of :func:`identified_modes` with respect to ``vec(K)`` and ``vec(M)``
    (column-major): four arrays of shape (len(dofs), n*n)."""
    n = K.shape[0]
    M = 0.5 * (M + M.T)
    lam, Phi, E = modal_energy(K, M)
    MPhi = M @ Phi
    rows = {"lk": [], "lm": [], "ek": [], "em": []}
    for k in dofs:
        i = int(np.argmax(E[:, k]))
        p = Phi[:, i]
        # d lambda (symmetrised)
        pp = np.outer(p, p)
        rows["lk"].append(pp.ravel(order="F"))
        rows["lm"].append((-lam[i] * pp).ravel(order="F"))
        # d phi_i[m] / d S_ab for S = K and S = M (n, n, n): [a, b, m]
        gap = lam[i] - lam
        gap[i] = np.inf
        c = 1.0 / gap                                   # (n,) 0 at j = i
        # sum_j phi_j[a] p[b] c_j phi_j[m]  -> (a, b, m), symmetrised in (a, b)
        W = np.einsum("aj,j,mj->am", Phi, c, Phi)       # (a, m)
        dK = np.einsum("am,b->abm", W, p)
        dK = 0.5 * (dK + dK.transpose(1, 0, 2))
        dM = -lam[i] * dK - 0.5 * np.einsum("a,b,m->abm", p, p, p)
        Mp_k = MPhi[k, i]
        for key, dphi, dmat in (("ek", dK, False), ("em", dM, True)):
            de = dphi[:, :, k] * Mp_k + p[k] * np.einsum("m,abm->ab", M[k], dphi)
            if dmat:
                # d (M p)_k / d M_ab = delta_ak p_b, symmetrised
                extra = np.zeros((n, n))
                extra[k, :] += 0.5 * p
                extra[:, k] += 0.5 * p
                de = de + p[k] * extra
            rows[key].append(de.ravel(order="F"))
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
        return [ca.DM(a) for a in identified_modes_jacobian(K, M, self.dofs)]


class ModeCallback(DenseCallback):
    """``(vec K, vec M) -> (lambda, e)`` of the modes identified by ``dofs``
    (:func:`identified_modes`), with the exact Jacobian (module docstring)."""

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
        lam, e = identified_modes(K, M, self.dofs)
        return [ca.DM(lam), ca.DM(e)]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _ModeJacobian(name, self.n, self.dofs, opts)
        return self._jac
