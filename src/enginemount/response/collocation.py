"""Orthogonal-collocation basics shared by the periodic solver and the optimiser.

The nodes of one interval are ``tau = [0, tau_1, ..., tau_d]`` on ``[0, 1]`` (the
interval start and the Gauss-Legendre or Radau IIA points of ``casadi.
collocation_points``). The state on the interval is the Lagrange interpolant through
the ``d + 1`` nodes; :func:`collocation_weights` gives its derivative at the nodes and
the quadrature weights of the collocation points.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

__all__ = ["collocation_weights", "lagrange_basis", "lagrange_coefficients"]


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def lagrange_basis(tau, r):
    """Coefficients of the Lagrange polynomial that is 1 at ``tau[r]``, 0 at the others.

    Parameters
    ----------
    tau : ndarray, shape (d + 1,)
        Distinct nodes.
    r : int
        Index of the node where the polynomial is 1.

    Returns
    -------
    ndarray, shape (d + 1,)
        Coefficients, highest power first (``numpy.poly1d`` order).

    Examples
    --------
    >>> import numpy as np
    >>> np.poly1d(lagrange_basis(np.array([0.0, 0.5, 1.0]), 1))(np.array([0.0, 0.5, 1.0]))
    array([0., 1., 0.])
    """
    p = np.poly1d([1.0])
    for s in range(tau.size):
        if s != r:
            p *= np.poly1d([1.0, -tau[s]]) / (tau[r] - tau[s])
    return p.coeffs


@lru_cache(maxsize=32)
def collocation_weights(degree: int, scheme: str):
    """Nodes, derivative matrix and quadrature weights of one collocation interval.

    They depend on ``degree`` and ``scheme`` alone: computed once per pair (cached),
    returned as read-only arrays.

    Parameters
    ----------
    degree : int
        Number ``d`` of collocation points.
    scheme : {"legendre", "radau"}

    Returns
    -------
    tau : ndarray, shape (d + 1,)
        ``0`` and the collocation points on ``[0, 1]``.
    C : ndarray, shape (d + 1, d + 1)
        ``C[r, j]``: derivative of the ``r``-th Lagrange polynomial at ``tau[j]``.
    B : ndarray, shape (d + 1,)
        Quadrature weights of the collocation points (``B[0] = 0``); they sum to 1.
    """
    tau = np.array([0.0] + list(ca.collocation_points(degree, scheme)))
    d1 = tau.size
    C = np.zeros((d1, d1))
    for r in range(d1):
        C[r] = np.polyder(np.poly1d(lagrange_basis(tau, r)))(tau)
    # Gauss (or Radau) quadrature: the interpolant on the collocation points alone.
    B = np.zeros(d1)
    for j in range(1, d1):
        B[j] = np.polyint(np.poly1d(lagrange_basis(tau[1:], j - 1)))(1.0)
    return _frozen(tau), _frozen(C), _frozen(B)


@lru_cache(maxsize=32)
def lagrange_coefficients(degree: int, scheme: str) -> np.ndarray:
    """The Lagrange polynomials of the nodes ``tau`` of :func:`collocation_weights`.

    Parameters
    ----------
    degree : int
    scheme : {"legendre", "radau"}

    Returns
    -------
    ndarray, shape (d + 1, d + 1), read-only
        Row ``r``: :func:`lagrange_basis` ``(tau, r)`` (highest power first, for
        ``numpy.polyval``), computed once per ``(degree, scheme)`` (cached).
    """
    tau = collocation_weights(degree, scheme)[0]
    return _frozen(np.array([lagrange_basis(tau, r) for r in range(tau.size)]))
