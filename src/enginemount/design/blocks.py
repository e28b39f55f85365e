"""Differentiable per-speed building blocks of the mount-design NLP, with the operating
speed ``f`` (Hz) as a symbol, so that one graph serves every speed.

* :func:`monodromy_graph`: ``X(T; p)`` over one revolution ``T = 1 / f`` as the product
  of step matrices, by RK4 (the reference) or by ``s``-stage Gauss-Legendre in
  second-order form (:mod:`enginemount.monodromy.integrators.gauss`). A Gauss step
  solves a linear system for its stage accelerations; CasADi differentiates that solve
  by the implicit-function theorem (the derivative of ``L^-1 R`` is
  ``L^-1 (dR - dL L^-1 R)``), so no iteration is differentiated.
* :func:`collocation_graph`: the periodic forced response at the collocation nodes as
  one sparse linear solve ``A(p) w = b(p)`` of the (linear) collocation equations, whose
  reverse-mode derivative is one solve with ``A^T``.
* :class:`StabilityAggregate`: one smooth, conservative bound on the multipliers of a
  monodromy matrix: the Kreisselmeier-Steinhauser aggregate of the log-moduli,
  ``KS = l_max + log(sum exp(r (l_i - l_max))) / r >= max_i log|b_i|``, with its exact
  gradient from left and right eigenvectors (one row; no per-multiplier constraint).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.design.symbolic import VEC, DenseCallback, eig_sorted
from enginemount.models.averaged import AVERAGE_SAMPLES
from enginemount.monodromy.integrators.gauss import gauss_tableau
from enginemount.monodromy.integrators.rk4 import rk4_step_function
from enginemount.response.collocation import collocation_weights, lagrange_basis

__all__ = ["StabilityAggregate", "aggregate_gradient", "ks_value", "ks_overestimate",
           "gauss_step_function", "averaged_matrices", "monodromy_graph", "collocation_graph"]


def ks_value(moduli: np.ndarray, sharpness: float) -> float:
    """The KS aggregate of ``log(moduli)`` (see the module docstring)."""
    m = np.asarray(moduli, dtype=float)
    lg = np.log(np.maximum(m, 1e-300))
    top = lg.max()
    return float(top + np.log(np.exp(sharpness * (lg - top)).sum()) / sharpness)


def ks_overestimate(count: int, sharpness: float) -> float:
    """Upper bound ``log(count) / r`` of ``KS - max log|b|``."""
    return float(np.log(count) / sharpness)


def aggregate_gradient(X: np.ndarray, sharpness: float) -> np.ndarray:
    """``d KS / d X`` (column-major vector, n*n): ``sum_i w_i d log|b_i|`` with the
    softmax weights ``w_i`` of ``r log|b_i|`` and ``d b_i = u_i^H dX v_i / (u_i^H v_i)``."""
    w, vl, vr = eig_sorted(X)
    mod = np.maximum(np.abs(w), 1e-300)
    lg = np.log(mod)
    wt = np.exp(sharpness * (lg - lg.max()))
    wt /= wt.sum()
    G = np.zeros(X.shape)
    for i in np.flatnonzero(wt > 1e-16):
        u, v = vl[:, i], vr[:, i]
        denom = np.vdot(u, v)
        if abs(denom) < 1e-14:
            denom = 1e-14
        dB = np.outer(np.conj(u), v) / denom
        G += wt[i] * np.real(np.conj(w[i]) * dB) / mod[i] ** 2
    return G.ravel(order="F")


class _AggregateJacobian(DenseCallback):
    ins = [VEC, lambda n: (1, 1)]
    outs = [lambda n: (1, n * n)]

    def __init__(self, name, n, sharpness, opts=None):
        self.sharpness = sharpness
        DenseCallback.__init__(self, name, n, opts)

    def eval(self, arg):
        n = self.n
        X = np.array(arg[0]).reshape(n, n, order="F")
        return [ca.DM(aggregate_gradient(X, self.sharpness)).T]


class StabilityAggregate(DenseCallback):
    """``vec(X) -> KS(log |eig X|)`` with its exact first derivative.

    Parameters
    ----------
    name : str
    n : int
        Size of ``X``.
    sharpness : float
        ``r``; the aggregate exceeds the largest log-modulus by at most
        ``log(n) / r`` (:func:`ks_overestimate`), and never falls below it, so
        ``KS <= log(rho_max)`` implies ``|b_i| <= rho_max`` for every multiplier.
    """

    ins = [VEC]
    outs = [lambda n: (1, 1)]

    def __init__(self, name: str, n: int, sharpness: float, opts=None):
        self.sharpness = float(sharpness)
        DenseCallback.__init__(self, name, n, opts)

    def eval(self, arg):
        n = self.n
        X = np.array(arg[0]).reshape(n, n, order="F")
        return [ca.DM(ks_value(np.abs(np.linalg.eigvals(X)), self.sharpness))]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _AggregateJacobian(name, self.n, self.sharpness, opts)
        return self._jac


def _gauss_step(h, Ms, Ds, Ks, stages: int):
    """One Gauss-Legendre step matrix from the stage matrices (lists of ``stages``)."""
    A, b, c = gauss_tableau(stages)
    A2, bA = A @ A, b @ A
    n = Ms[0].shape[0]
    rows, rhs = [], []
    for i in range(stages):
        blocks = []
        for k in range(stages):
            blk = h * A[i, k] * Ds[i] + h**2 * A2[i, k] * Ks[i]
            if i == k:
                blk = blk + Ms[i]
            blocks.append(blk)
        rows.append(ca.horzcat(*blocks))
        rhs.append(ca.horzcat(-Ks[i], -(h * c[i] * Ks[i] + Ds[i])))
    acc = ca.solve(ca.vertcat(*rows), ca.vertcat(*rhs))       # (s n, 2n)
    eye = ca.MX.eye(n)
    top = ca.horzcat(eye, h * eye)
    bot = ca.horzcat(ca.MX.zeros(n, n), eye)
    for i in range(stages):
        ai = acc[i * n:(i + 1) * n, :]
        top = top + h**2 * bA[i] * ai
        bot = bot + h * b[i] * ai
    return ca.vertcat(top, bot)


def gauss_step_function(coefficients: ca.Function, stages: int) -> ca.Function:
    """CasADi Function ``gauss_step(t, h, p) -> Phi`` (2n x 2n): one ``stages``-stage
    Gauss-Legendre step of ``M q'' + D q' + K q = 0`` in second-order form (module
    docstring of :mod:`enginemount.monodromy.integrators.gauss`)."""
    _, _, c = gauss_tableau(stages)
    np_ = coefficients.size1_in(1)
    t, h = ca.MX.sym("t"), ca.MX.sym("h")
    p = ca.MX.sym("p", np_)
    Ms, Ds, Ks = [], [], []
    for ci in c:
        M, D, K, _ = coefficients(t + ci * h, p)
        Ms.append(M)
        Ds.append(D)
        Ks.append(K)
    return ca.Function("gauss_step", [t, h, p], [_gauss_step(h, Ms, Ds, Ks, stages)])


def averaged_matrices(coefficients: ca.Function, p: ca.MX, f, samples: int = AVERAGE_SAMPLES):
    """``(M_bar, D_bar, K_bar)``: the coefficients averaged over ``samples`` uniform
    points of one revolution at speed ``f`` (the CasADi graph of
    :func:`~enginemount.models.averaged.mean_coefficients`, with its sample count): the
    constant (LTI) model."""
    n = coefficients.size1_out(0)
    t = ca.DM(np.arange(samples) / samples).T / f
    Mv, Dv, Kv, _ = coefficients.map(samples)(t, ca.repmat(p, 1, samples))
    return tuple(sum(V[:, k * n:(k + 1) * n] for k in range(samples)) / samples
                 for V in (Mv, Dv, Kv))


def monodromy_graph(coefficients: ca.Function, p: ca.MX, f: ca.MX, steps: int,
                    method: str = "rk4", stages: int = 4, constant: bool = False) -> ca.MX:
    """``X(1 / f)`` (MX, 2n x 2n) at parameters ``p`` and speed ``f`` (symbols).

    ``method`` is ``"rk4"`` (``steps`` RK4 steps) or ``"gauss"`` (``steps`` steps of
    ``stages``-stage Gauss-Legendre, order ``2 stages``). With ``constant`` the
    coefficients are those of :func:`averaged_matrices` (the LTI model), every step is
    the same Gauss-Legendre matrix and ``X`` its power.
    """
    m = 2 * coefficients.size1_out(0)
    h = 1.0 / (f * steps)
    Xs, Ps = ca.MX.sym("X", m, m), ca.MX.sym("P", m, m)
    if constant:
        Mb, Db, Kb = averaged_matrices(coefficients, p, f)
        Phi = _gauss_step(h, [Mb] * stages, [Db] * stages, [Kb] * stages, stages)
        X, power, k = None, Phi, int(steps)          # Phi^steps by repeated squaring
        while k:
            if k & 1:
                X = power if X is None else ca.mtimes(power, X)
            k >>= 1
            if k:
                power = ca.mtimes(power, power)
        return X
    if method == "rk4":
        step = rk4_step_function(coefficients)
    elif method == "gauss":
        step = gauss_step_function(coefficients, stages)
    else:
        raise ValueError(f"`method` must be 'rk4' or 'gauss', got {method!r}")
    t = ca.DM(np.arange(steps)).T * h
    Phi = step.map(steps)(t, h, ca.repmat(p, 1, steps))
    Phi = Phi[0] if isinstance(Phi, (list, tuple)) else Phi
    acc = ca.Function("acc", [Xs, Ps], [ca.mtimes(Ps, Xs)]).mapaccum(steps)
    return acc(ca.MX.eye(m), Phi)[:, -m:]


def collocation_graph(coefficients: ca.Function, p: ca.MX, f: ca.MX, intervals: int,
                      degree: int, scheme: str = "legendre", constant: bool = False,
                      revolutions: int = 1):
    """Periodic response over one revolution at the collocation nodes, by one sparse
    linear solve, differentiable in ``p`` and ``f``. With ``constant`` the M, D, K of
    :func:`averaged_matrices` (the LTI model) replace the periodic ones; the forcing
    stays periodic. The period is ``revolutions / f`` (2 for a four-stroke cycle).

    Returns
    -------
    q, v : MX, shape (n, intervals * degree)
        Displacements and velocities at the collocation points (interval-major).
    fractions : ndarray, shape (intervals * degree,)
        The points as fractions of the period (of ``revolutions`` revolutions).
    weights : ndarray, shape (intervals * degree,)
        Quadrature weights divided by the period (they sum to 1).
    """
    tau, C, _B = collocation_weights(degree, scheme)
    N, d1 = intervals, degree + 1
    n = coefficients.size1_out(0)
    frac = ((np.arange(N)[:, None] + tau[None, 1:]) / N).ravel()
    nd = frac.size
    h = revolutions / (f * N)
    Mv, Dv, Kv, Fv = coefficients.map(nd)(ca.DM(frac).T * revolutions / f,
                                          ca.repmat(p, 1, nd))
    if constant:
        Mv, Dv, Kv = (ca.repmat(A, 1, nd) for A in averaged_matrices(coefficients, p, f))
    W = ca.MX.sym("w", 2 * n * N * d1)
    X = ca.reshape(W, 2 * n, N * d1)
    end = [float(np.polyval(lagrange_basis(tau, r), 1.0)) for r in range(d1)]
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
        res.append(sum(e * X[:, k * d1 + r] for r, e in enumerate(end))
                   - X[:, ((k + 1) % N) * d1])
    G = ca.vertcat(*res)
    Amat = ca.jacobian(G, W)
    rhs = -ca.substitute(G, W, ca.DM.zeros(W.shape[0]))
    Wsol = ca.solve(Amat, rhs, "csparse")
    Xs = ca.reshape(Wsol, 2 * n, N * d1)
    cols = [k * d1 + j for k in range(N) for j in range(1, d1)]
    q = ca.horzcat(*[Xs[:n, c] for c in cols])
    v = ca.horzcat(*[Xs[n:, c] for c in cols])
    weights = np.tile(_B[1:], N) / N
    return q, v, frac, weights
