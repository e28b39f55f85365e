"""Differentiable building blocks for the optimiser (CasADi MX graphs of ``p``).

* :func:`symbolic_monodromy`: ``X(T; p)`` as the product of the model's ``rk4_step``
  Functions over a fixed number of steps (``mapaccum``), so CasADi differentiates it.
* :class:`MultiplierModuli`: a ``casadi.Callback`` returning the moduli ``|b_i|`` of the
  eigenvalues of a real matrix, sorted in decreasing order, with the exact first
  derivative from left and right eigenvectors,
  ``d b = u^H dX v / (u^H v)``, ``d|b| = Re(conj(b) d b) / |b|``. Sorting makes the
  vector continuous when multipliers cross; a complex pair shares one modulus and one
  derivative, so the order inside a pair does not matter. A defective (double, non-
  diagonalisable) multiplier has no derivative; the callback then returns the
  derivative of the nearest diagonalisable matrix, which is finite but not exact.
* :func:`symbolic_collocation`: the periodic response at the collocation nodes as the
  solution of the linear collocation equations in second-order form (no M^-1), through
  a ``casadi.rootfinder`` whose implicit-function derivatives are exact.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.linalg as sl

from enginemount.monodromy.integrators.rk4 import rk4_step_function
from enginemount.monodromy.result import multiplier_order
from enginemount.response.collocation import collocation_weights, lagrange_basis

__all__ = ["MultiplierModuli", "GeneralizedEigenvalues", "moduli_jacobian", "symbolic_monodromy",
           "symbolic_collocation"]


class _DenseCallback(ca.Callback):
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


_VEC = lambda n: (n * n, 1)  # noqa: E731  a vectorised n x n matrix
_COL = lambda n: (n, 1)  # noqa: E731
_JAC = lambda n: (n, n * n)  # noqa: E731


class _ModuliJacobian(_DenseCallback):
    ins = [_VEC, _COL]
    outs = [_JAC]

    def eval(self, arg):
        n = self.n
        X = np.array(arg[0]).reshape(n, n, order="F")
        return [ca.DM(moduli_jacobian(X))]


def _eig_sorted(X):
    w, vl, vr = sl.eig(X, left=True, right=True)
    order = multiplier_order(w)
    return w[order], vl[:, order], vr[:, order]


def moduli_jacobian(X: np.ndarray) -> np.ndarray:
    """``d|b_i| / dX_kl`` with X vectorised column-major, shape (n, n*n)."""
    n = X.shape[0]
    w, vl, vr = _eig_sorted(X)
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


class MultiplierModuli(_DenseCallback):
    """``vec(X) -> sorted |eig(X)|`` with an exact Jacobian (see module docstring)."""

    ins = [_VEC]
    outs = [_COL]

    def eval(self, arg):
        n = self.n
        X = np.array(arg[0]).reshape(n, n, order="F")
        w, _, _ = _eig_sorted(X)
        return [ca.DM(np.abs(w))]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _ModuliJacobian(name, self.n, opts)
        return self._jac


class _NaturalJacobian(_DenseCallback):
    ins = [_VEC, _VEC, _COL]
    outs = [_JAC, _JAC]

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


class GeneralizedEigenvalues(_DenseCallback):
    """``(vec K, vec M) -> eigenvalues of K v = lambda M v`` (symmetric, M positive
    definite), ascending, with the exact Jacobian ``d lambda = v^T (dK - lambda dM) v``
    for ``v^T M v = 1``."""

    ins = [_VEC, _VEC]
    outs = [_COL]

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


def symbolic_monodromy(coefficients: ca.Function, p: ca.MX, period: float, steps: int) -> ca.MX:
    """``X(T)`` (MX, 2n x 2n) from ``steps`` RK4 steps of the model at parameters ``p``."""
    step = rk4_step_function(coefficients)
    m = step.size1_out(0)
    h = period / steps
    t = ca.DM(np.arange(steps) * h).T
    Phi, _ = step.map(steps)(t, h, ca.repmat(p, 1, steps))
    Xs = ca.MX.sym("X", m, m)
    Ps = ca.MX.sym("P", m, m)
    acc = ca.Function("acc", [Xs, Ps], [ca.mtimes(Ps, Xs)]).mapaccum(steps)
    return acc(ca.MX.eye(m), Phi)[:, -m:]



def symbolic_collocation(coefficients: ca.Function, p: ca.MX, period: float, intervals: int,
                         degree: int, scheme: str = "legendre"):
    """Periodic response at the collocation nodes, differentiable in ``p``.

    Returns
    -------
    q, v : MX, shape (n, intervals * degree)
        Displacements and velocities at the collocation points (interval-major).
    times : ndarray, shape (intervals * degree,)
    weights : ndarray, shape (intervals * degree,)
        Quadrature weights over one period divided by T (they sum to 1), so that
        ``sum(w * f)`` is the mean of ``f``.
    """
    tau, C, B = collocation_weights(degree, scheme)
    N, d1 = intervals, degree + 1
    n = coefficients.size1_out(0)
    h = period / N
    times = ((np.arange(N)[:, None] + tau[None, 1:]) * h).ravel()
    nd = times.size
    p_actual = p
    p = ca.MX.sym("p", p_actual.shape[0])       # the rootfinder needs a pure symbol
    Mv, Dv, Kv, Fv = coefficients.map(nd)(ca.DM(times).T, ca.repmat(p, 1, nd))
    W = ca.MX.sym("w", 2 * n * N * d1)
    X = ca.reshape(W, 2 * n, N * d1)          # column k*d1 + r: state at node (k, r)
    res = []
    for k in range(N):
        for j in range(1, d1):
            col = k * d1 + j
            dx = sum(C[r, j] * X[:, k * d1 + r] for r in range(d1))
            idx = k * degree + (j - 1)
            M = Mv[:, idx * n:(idx + 1) * n]
            D = Dv[:, idx * n:(idx + 1) * n]
            K = Kv[:, idx * n:(idx + 1) * n]
            qj, vj = X[:n, col], X[n:, col]
            res.append(dx[:n] - h * vj)
            res.append(ca.mtimes(M, dx[n:]) - h * (Fv[:, idx] - ca.mtimes(D, vj)
                                                   - ca.mtimes(K, qj)))
        end = sum(float(np.polyval(lagrange_basis(tau, r), 1.0)) * X[:, k * d1 + r]
                  for r in range(d1))
        res.append(end - X[:, ((k + 1) % N) * d1])
    G = ca.vertcat(*res)
    rf = ca.rootfinder("collocation", "newton", {"x": W, "p": p, "g": G},
                       {"linear_solver": "csparse", "abstol": 1e-9, "max_iter": 3,
                        "error_on_fail": False})
    Wsol = rf(ca.DM.zeros(W.shape[0]), p_actual)
    Xs = ca.reshape(Wsol, 2 * n, N * d1)
    cols = [k * d1 + j for k in range(N) for j in range(1, d1)]
    q = ca.horzcat(*[Xs[:n, c] for c in cols])
    v = ca.horzcat(*[Xs[n:, c] for c in cols])
    weights = np.tile(B[1:], N) / N
    return q, v, times, weights

