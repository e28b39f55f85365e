"""The mean matrices of a model over one period and the undamped rigid-body
frequencies: the linearisation about q = 0 in the documented Cardan chart, shared by the
plausibility warnings, the mount checks and ``kind: modes``."""

from __future__ import annotations

import numpy as np

__all__ = ["mean_matrices", "rigid_body_frequencies"]


def mean_matrices(model, values, samples: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """``M`` and ``K`` averaged over one period at the parameter ``values``."""
    system = model.system(values)
    c = system.evaluate(np.arange(samples) * (system.period / samples))
    return c.M.mean(axis=0), c.K.mean(axis=0)


def rigid_body_frequencies(M: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Undamped natural frequencies (Hz, ascending) of ``K phi = w^2 M phi``; a negative
    eigenvalue (an unstable static equilibrium) gives a negative frequency."""
    L = np.linalg.cholesky(0.5 * (M + M.T))
    Li = np.linalg.inv(L)
    lam = np.linalg.eigvalsh(Li @ (0.5 * (K + K.T)) @ Li.T)
    return np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)
