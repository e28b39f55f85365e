"""The stability aggregate: one smooth, conservative bound on the multipliers of a
monodromy matrix, the Kreisselmeier-Steinhauser aggregate of the log-moduli,
``KS = l_max + log(sum exp(r (l_i - l_max))) / r >= max_i log|b_i|``, with its exact
gradient from left and right eigenvectors (:class:`StabilityAggregate`: one row; no
per-multiplier constraint). Its row in the NLP is
:class:`~enginemount.design.constraints.StabilityMargin`."""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.design.symbolic import VEC, DenseCallback, eig_sorted

__all__ = ["StabilityAggregate", "aggregate_gradient", "ks_value", "ks_overestimate"]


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
