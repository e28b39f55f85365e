"""Sampled coefficients ``M(t), D(t), K(t), F(t)`` and the first-order form ``P(t)``.

Pure numpy: the containers and array helpers that the sampler, the checks and the
integrators share (:class:`Coefficients`, :func:`split_flat`, :func:`state_matrices`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Coefficients", "split_flat", "state_matrices", "forcing_terms"]


@dataclass(frozen=True)
class Coefficients:
    """Coefficients sampled at a set of times.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Times, s.
    M, D, K : ndarray, shape (m, n, n)
        Mass, velocity and stiffness matrices at each time.
    F : ndarray, shape (m, n)
        Forcing at each time.
    flat : ndarray, shape (m, 3 n^2 + n), optional
        The buffer that ``M, D, K, F`` are views of (rows ``[M, D, K, F]`` flattened),
        when the sampler made one (CasADi backend).
    """

    t: np.ndarray
    M: np.ndarray
    D: np.ndarray
    K: np.ndarray
    F: np.ndarray
    flat: np.ndarray | None = field(default=None, repr=False, compare=False)


def split_flat(flat: np.ndarray, n: int, t: np.ndarray) -> Coefficients:
    """:class:`Coefficients` viewing a buffer from :func:`sample_many`."""
    m, nn = flat.shape[0], n * n
    return Coefficients(t, flat[:, :nn].reshape(m, n, n), flat[:, nn:2 * nn].reshape(m, n, n),
                        flat[:, 2 * nn:3 * nn].reshape(m, n, n), flat[:, 3 * nn:], flat=flat)


def state_matrices(c: Coefficients, order: int = 2) -> np.ndarray:
    """``P(t)`` stacks from sampled coefficients (see :meth:`PeriodicSystem.state_matrix`):
    ``[[0, I], [-M^-1 K, -M^-1 D]]``, or for a first-order system (``M = I``, ``D = -A``)
    ``A = -D``."""
    if order == 1:
        return -c.D
    m, n = c.M.shape[0], c.M.shape[1]
    rhs = np.concatenate([c.K, c.D], axis=2)
    sol = np.linalg.solve(c.M, rhs)
    P = np.zeros((m, 2 * n, 2 * n))
    P[:, :n, n:] = np.eye(n)
    P[:, n:, :] = -sol
    return P


def forcing_terms(c: Coefficients, order: int = 2) -> np.ndarray:
    """The forcing of the first-order form ``x' = P x + g`` at each sample, shape
    (m, states): ``g = [0; M^-1 F]``, or ``f`` itself for a first-order system."""
    if order == 1:
        return np.array(c.F, dtype=float)
    n = c.M.shape[1]
    g = np.zeros((c.M.shape[0], 2 * n))
    g[:, n:] = np.linalg.solve(c.M, c.F[..., None])[..., 0]
    return g
