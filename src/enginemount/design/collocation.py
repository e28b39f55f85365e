"""The periodic forced response inside the NLP by collocation, and the objective of its
mount forces (viscous mounts).

:func:`collocation_graph` gives the periodic response at the collocation nodes as one
sparse linear solve ``A(p) w = b(p)`` of the (linear) collocation equations, whose
reverse-mode derivative is one solve with ``A^T``; :func:`mean_square_objective` the
objective of its ground loads by the same quadrature. :class:`Collocation` is the block
that the NLP's speed terms are built from (hysteretic mounts:
:class:`~enginemount.design.hill.HarmonicBalance`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.design.averaged import averaged_matrices
from enginemount.plant.mounts import mount_element
from enginemount.response.collocation import collocation_weights, lagrange_basis

__all__ = ["Collocation", "collocation_graph", "ground_loads_function",
           "mean_square_objective"]


class Collocation:
    """The response of one speed by collocation (``intervals`` x ``degree``
    Gauss-Legendre points over ``revolutions`` revolutions) and its objective.

    Parameters
    ----------
    intervals, degree : int
    revolutions : int
        Of the forced period (2 for a four-stroke cycle).
    """

    def __init__(self, intervals: int, degree: int, revolutions: int = 1):
        self.intervals, self.degree, self.revolutions = intervals, degree, revolutions

    def objective(self, problem, model, p: ca.MX, f: ca.MX, constant: bool = False) -> ca.MX:
        """The objective of ``problem`` at parameters ``p`` and speed ``f`` (symbols);
        ``constant``: of the LTI model (:func:`collocation_graph`)."""
        q, v, frac, w = collocation_graph(model.coefficients, p, f, self.intervals,
                                          self.degree, constant=constant,
                                          revolutions=self.revolutions)
        return mean_square_objective(problem, ground_loads_function(model), q, v, p, frac, w)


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


def ground_loads_function(model) -> ca.Function:
    """SX Function ``(q, v, p) -> (F_total (3), M_total (3), f_mounts (3 x n_m))``."""
    pv = model.parameters
    q, v = ca.SX.sym("q", 6), ca.SX.sym("v", 6)
    mounts = [mount_element(m) for m in pv.symbolic.mount_list()]
    f = [m.force(q, v) for m in mounts]
    F = sum(f[1:], f[0])
    Mo = sum((m.moment(fm) for m, fm in zip(mounts, f, strict=True)), ca.SX.zeros(3))
    return ca.Function("ground_loads", [q, v, pv.symbols], [F, Mo, ca.horzcat(*f)])


def mean_square_objective(problem, loads, q, v, p, frac, w):
    """One speed's objective (:data:`~enginemount.design.problem.OBJECTIVES`) from the
    response ``q, v`` at the collocation points (period fractions ``frac``, quadrature
    weights ``w``): the mean squares, by the same quadrature, of the ground loads that
    ``loads`` (:func:`ground_loads_function`) gives."""
    n = q.shape[1]
    F, Mo, fm = loads.map(n)(q, v, ca.repmat(p, 1, n))
    wr = ca.DM(w).T
    wr3 = ca.repmat(wr, 3, 1)
    L = problem.moment_length

    def part(X):
        # the dynamic part (orders > 0): X minus its mean over the period, unless the
        # objective includes the static part (order 0)
        return X if problem.include_static else X - ca.repmat(ca.sum2(wr3 * X), 1, n)

    if problem.objective == "total_mean_square":
        return ca.sum2(wr * ca.sum1(part(F)**2)) + ca.sum2(wr * ca.sum1(part(Mo)**2)) / L**2
    if problem.objective == "mount_rms_sum":
        # fm is 3 x (n_mounts * n), node-major (the map's outputs side by side): the
        # columns of mount k are k, k + n_mounts, ...
        n_m = fm.shape[1] // n
        return sum(ca.sum1(ca.sqrt(ca.sum2(wr3 * part(fm[:, k::n_m]) ** 2) + 1e-12))
                   for k in range(n_m))
    total = 0
    R = problem.revolutions        # order k: c_k = mean(x e^{-2 pi i k R tau}), ms = 2 |c_k|^2
    for k in (0, *problem.orders) if problem.include_static else problem.orders:
        c = ca.DM(w * np.cos(2 * np.pi * k * R * frac)).T
        s = ca.DM(w * np.sin(2 * np.pi * k * R * frac)).T
        for X, scale in ((F, 1.0), (Mo, 1.0 / L**2)):
            re, im = ca.sum2(ca.repmat(c, 3, 1) * X), ca.sum2(ca.repmat(s, 3, 1) * X)
            # order 0 (the mean, static part) has the mean square c_0^2
            total = total + (2 if k else 1) * scale * ca.sum1(re**2 + im**2)
    return total
