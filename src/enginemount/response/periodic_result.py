"""The result of a forced periodic steady state (:func:`~enginemount.response.periodic.
periodic_response`, :func:`~enginemount.response.harmonic.harmonic_balance`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PeriodicResponse"]


@dataclass(frozen=True)
class PeriodicResponse:
    """A periodic solution over one period, on a uniform grid.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Times ``k T / m``, s (the model's time unit).
    q, qdot : ndarray, shape (n, m)
        Displacements and velocities; for a first-order system the states ``x`` and
        their derivatives ``x'``.
    method : str
    error_estimate : float
        Estimated error, relative to ``max |x|`` (mesh refinement or step doubling).
    period : float
    resolution : dict
        ``{"intervals", "degree", "scheme"}`` or ``{"steps"}`` of the reported solution.
    multipliers : ndarray
        Floquet multipliers of the homogeneous system (for the verdicts below).
    stable : bool
        False if the homogeneous system is unstable: the periodic solution exists but
        is not what the system settles to.
    condition : float
        ``min_i |1 - b_i|``; near 0 means not unique or ill-conditioned.
    warnings : tuple of str
    harmonics : ndarray, shape (n, 2 N + 1), complex, or None
        Harmonic balance only: the displacement harmonics ``Q_l``, ``l = -N..N``, of
        ``q(t) = sum_l Q_l exp(2 pi i l t / period)`` (the transmitted forces of
        hysteretic mounts are computed from them).
    order : int
        2, or 1 for a first-order system (``q`` holds ``x``).
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    method: str
    error_estimate: float
    period: float
    resolution: dict
    multipliers: np.ndarray
    stable: bool
    condition: float
    warnings: tuple
    harmonics: np.ndarray | None = None
    order: int = 2

    def plot(self, which=None, ax=None, title: str | None = None):
        """``q`` and ``q'`` over the period (:func:`enginemount.report.systems.
        plot_states`); ``which``: indices of the entries drawn."""
        from enginemount.report.systems import plot_states  # matplotlib on demand

        return plot_states(self, which=which, ax=ax, title=title or
                           f"Periodic response ({self.method})")

    def __repr__(self) -> str:
        return (f"PeriodicResponse(n={self.q.shape[0]}, method={self.method!r}, "
                f"period={self.period:.6g} s, {self.t.size} samples, "
                f"error_estimate={self.error_estimate:.2g}, stable={self.stable}, "
                f"warnings={len(self.warnings)})")
