"""Eigenvalue callbacks with exact first derivatives, for the optimiser's graphs.

* :class:`DenseCallback`: the base of the project's ``casadi.Callback`` classes (dense
  inputs and outputs whose shapes are functions of the matrix size ``n``).
* :func:`moduli_jacobian`: ``d|b_i| / dX`` of the multipliers sorted by
  :func:`~enginemount.monodromy.result.multiplier_order`, from left and right
  eigenvectors, ``d b = u^H dX v / (u^H v)``, ``d|b| = Re(conj(b) d b) / |b|``. A
  defective (double, non-diagonalisable) multiplier has no derivative; the formula then
  gives that of the nearest diagonalisable matrix, finite but not exact.
* :class:`GeneralizedEigenvalues`: the eigenvalues of ``K v = lambda M v``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.linalg as sl

from enginemount.monodromy.result import multiplier_order

__all__ = ["DenseCallback", "VEC", "COL", "JAC", "matrix_pair", "ModalCallback",
           "ModalJacobian", "eig_sorted", "GeneralizedEigenvalues", "moduli_jacobian"]


class DenseCallback(ca.Callback):
    """A Callback with dense inputs and outputs whose shapes are functions of ``n``:
    subclasses set ``ins`` and ``outs`` to lists of ``lambda n: (rows, cols)``."""

    ins: list = []
    outs: list = []

    def __init__(self, name: str, n: int, opts=None):
        ca.Callback.__init__(self)
        self.n = n
        self._jac = None
        self.construct(name, opts or {})

    def get_n_in(self):
        return len(self.ins)

    def get_n_out(self):
        return len(self.outs)

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(*self.ins[i](self.n))

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(*self.outs[i](self.n))


VEC = lambda n: (n * n, 1)  # noqa: E731  a vectorised n x n matrix
COL = lambda n: (n, 1)  # noqa: E731
JAC = lambda n: (n, n * n)  # noqa: E731


def matrix_pair(arg, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``K, M`` (n, n) from a callback's first two inputs, ``vec K`` and ``vec M``."""
    return (np.array(arg[0]).reshape(n, n, order="F"),
            np.array(arg[1]).reshape(n, n, order="F"))


class ModalCallback(DenseCallback):
    """``(vec K, vec M) -> values(K, M)`` for the DOFs ``dofs``, with the exact Jacobian
    of :attr:`jacobian_type` (a :class:`DenseCallback` whose ``values`` are the
    Jacobians). Subclasses set ``shapes(m)`` (the outputs' shapes for ``m`` DOFs),
    ``values`` and ``jacobian_type``."""

    ins = [VEC, VEC]
    jacobian_type = None

    def __init__(self, name: str, n: int, dofs, opts=None):
        self.dofs = tuple(int(k) for k in dofs)
        self.outs = self.shapes(len(self.dofs))
        DenseCallback.__init__(self, name, n, opts)

    def shapes(self, m: int) -> list:
        raise NotImplementedError

    def values(self, K, M) -> tuple:
        raise NotImplementedError

    def eval(self, arg):
        return [ca.DM(x) for x in self.values(*matrix_pair(arg, self.n))]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = self.jacobian_type(name, self.n, self.dofs, opts)
        return self._jac


class ModalJacobian(DenseCallback):
    """The Jacobian callback of a :class:`ModalCallback`: inputs ``vec K``, ``vec M`` and
    the nominal outputs (``out_shapes(m)``), outputs ``jacobian_shapes(m)``, values
    ``values(K, M)``."""

    def __init__(self, name, n, dofs, opts=None):
        self.dofs = tuple(dofs)
        m = len(self.dofs)
        self.ins = [VEC, VEC, *self.out_shapes(m)]
        self.outs = self.jacobian_shapes(m)
        DenseCallback.__init__(self, name, n, opts)

    def eval(self, arg):
        return [ca.DM(x) for x in self.values(*matrix_pair(arg, self.n))]


def eig_sorted(X):
    w, vl, vr = sl.eig(X, left=True, right=True)
    order = multiplier_order(w)
    return w[order], vl[:, order], vr[:, order]


def moduli_jacobian(X: np.ndarray) -> np.ndarray:
    """``d|b_i| / dX_kl`` with X vectorised column-major, shape (n, n*n)."""
    n = X.shape[0]
    w, vl, vr = eig_sorted(X)
    J = np.zeros((n, n * n))
    for i in range(n):
        u, v, b = vl[:, i], vr[:, i], w[i]
        denom = np.vdot(u, v)
        if abs(denom) < 1e-14:
            denom = 1e-14
        dB = np.outer(np.conj(u), v) / denom          # d b / d X_kl
        dmod = np.real(np.conj(b) * dB) / max(abs(b), 1e-300)
        J[i] = dmod.ravel(order="F")
    return J


class _NaturalJacobian(DenseCallback):
    ins = [VEC, VEC, COL]
    outs = [JAC, JAC]

    def eval(self, arg):
        n = self.n
        K = np.array(arg[0]).reshape(n, n, order="F")
        M = np.array(arg[1]).reshape(n, n, order="F")
        lam, V = sl.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))     # V^T M V = I
        JK = np.zeros((n, n * n))
        JM = np.zeros((n, n * n))
        for i in range(n):
            vv = np.outer(V[:, i], V[:, i]).ravel(order="F")
            JK[i] = vv
            JM[i] = -lam[i] * vv
        return [ca.DM(JK), ca.DM(JM)]


class GeneralizedEigenvalues(DenseCallback):
    """``(vec K, vec M) -> eigenvalues of K v = lambda M v`` (symmetric, M positive
    definite), ascending, with the exact Jacobian ``d lambda = v^T (dK - lambda dM) v``
    for ``v^T M v = 1``."""

    ins = [VEC, VEC]
    outs = [COL]

    def eval(self, arg):
        n = self.n
        K = np.array(arg[0]).reshape(n, n, order="F")
        M = np.array(arg[1]).reshape(n, n, order="F")
        return [ca.DM(sl.eigh(0.5 * (K + K.T), 0.5 * (M + M.T), eigvals_only=True))]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _NaturalJacobian(name, self.n, opts)
        return self._jac
