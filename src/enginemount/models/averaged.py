"""The time-averaged system: the one place where ``M``, ``D`` and ``K`` are averaged over
a period, and where the natural frequencies of ``K phi = w^2 M phi`` are taken.

Every check and analysis that needs the constant-coefficient model (the plausibility
warnings, the rigid-body modes, the static load cases, the stand-in dashpots, the
optimiser's verification, the compare kind's constant model, the sweeps' branch
predictions) calls these functions, with the one sample count :data:`AVERAGE_SAMPLES`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["AVERAGE_SAMPLES", "mean_coefficients", "mean_matrices", "mean_state_matrix",
           "natural_frequencies"]

#: Samples of one period for the means. The engine's coefficients are trigonometric
#: polynomials in the crank angle (orders up to 2 from the crank and the rotors, the
#: piston and con-rod terms a series in powers of r/l <= 0.4); the periodic trapezoidal
#: rule on N points is exact for every harmonic below N, so with 64 points the first one
#: it misses has an amplitude of order 0.4^64 = 3e-26: the means are exact to round-off.
AVERAGE_SAMPLES = 64


def mean_coefficients(system, samples: int = AVERAGE_SAMPLES):
    """``(M_bar, D_bar, K_bar)``: the coefficients of ``system`` averaged over ``samples``
    equispaced points of its period."""
    c = system.evaluate(np.arange(samples) * (system.period / samples))
    return c.M.mean(axis=0), c.D.mean(axis=0), c.K.mean(axis=0)


def mean_state_matrix(system, samples: int = AVERAGE_SAMPLES) -> np.ndarray:
    """The state matrix of the averaged system: ``[[0, I], [-M_bar^-1 K_bar,
    -M_bar^-1 D_bar]]`` of a second-order system, ``A_bar`` (``-D_bar``) of a first-order
    one (:attr:`~enginemount.periodic.system.PeriodicSystem.order`)."""
    M, D, K = mean_coefficients(system, samples)
    if getattr(system, "order", 2) == 1:
        return -D
    n = M.shape[0]
    return np.block([[np.zeros((n, n)), np.eye(n)],
                     [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])


def mean_matrices(model, values, samples: int = AVERAGE_SAMPLES) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    """``(M_bar, K_bar)`` of ``model``'s system at the parameter ``values``."""
    M, _, K = mean_coefficients(model.system(values), samples)
    return M, K


def natural_frequencies(M: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Undamped natural frequencies, Hz, ascending, of ``K phi = w^2 M phi`` (symmetric
    parts; ``M`` positive definite); a negative eigenvalue (an unstable static
    equilibrium) gives a negative frequency."""
    L = np.linalg.cholesky(0.5 * (M + M.T))
    Li = np.linalg.inv(L)
    lam = np.linalg.eigvalsh(Li @ (0.5 * (K + K.T)) @ Li.T)
    return np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)
