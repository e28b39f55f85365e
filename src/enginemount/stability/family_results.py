"""The results of a sweep and a chart of a user's family (:mod:`.family`): frozen, typed,
a repr of one line and ``.plot()``."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FamilySweep", "FamilyChart"]


def _span(x: np.ndarray) -> str:
    return f"{x[0]:g}" if x.size == 1 else f"[{x[0]:g}, {x[-1]:g}]"


@dataclass(frozen=True, repr=False)
class FamilySweep:
    """The instability factor of a family over the values of one parameter.

    Attributes
    ----------
    parameter : str
        The name swept.
    values : ndarray, shape (m,)
        Its values, ascending (in the unit the family takes them in).
    fixed : dict
        The values of the parameters not swept that were given.
    instability_factor, error_estimate : ndarray, shape (m,)
        ``j = max |b|`` and the error estimate of the multipliers at each value.
    multipliers : ndarray, shape (m, states), complex
        The multipliers at each value (by decreasing modulus).
    converged, unstable : ndarray of bool, shape (m,)
        ``unstable``: ``j > 1 + max(error estimate, 1e-10)``.
    intervals : tuple of (lo, hi, peak_j)
        The unstable intervals, refined tongue by tongue
        (:mod:`~enginemount.stability.refine`): edges to ``tolerance``, the stable gaps
        between neighbouring tongues kept, tongues between grid values found; an edge
        at the end of the grid is that value.
    refinement : RefinedIntervals
        Its counts: extra points, candidates checked and left unchecked, the resonances
        ``(p, q, k)`` of each interval, rounds.
    tolerance : float
        The edge tolerance, in the parameter's unit.
    """

    parameter: str
    values: np.ndarray
    fixed: dict
    instability_factor: np.ndarray
    error_estimate: np.ndarray
    multipliers: np.ndarray
    converged: np.ndarray
    unstable: np.ndarray
    intervals: tuple
    refinement: object
    tolerance: float

    @property
    def stable(self) -> bool:
        """No unstable value and no unstable interval."""
        return not self.unstable.any() and not self.intervals

    def __repr__(self) -> str:
        n = len(self.intervals)
        top = max([float(self.instability_factor.max())] + [c for *_, c in self.intervals])
        state = "stable at every value" if self.stable else \
            f"unstable on {n} interval{'s' * (n != 1)}, " + (
                f"j up to {top:.6g}" if top - 1 > 1e-4 else f"j - 1 up to {top - 1:.3g}")
        return (f"FamilySweep({self.parameter} = {_span(self.values)}, {self.values.size} "
                f"values: {state}; edges to {self.tolerance:.3g}, "
                f"{self.refinement.points} refinement points)")

    def plot(self, ax=None, title: str | None = None):
        """j over the parameter, the refined unstable intervals shaded
        (:func:`~enginemount.report.family_plots.plot_family_sweep`); a matplotlib Figure."""
        from enginemount.report.family_plots import plot_family_sweep

        return plot_family_sweep(self, ax=ax, title=title)


@dataclass(frozen=True, repr=False)
class FamilyChart:
    """The instability factor of a family over the plane of two parameters.

    Attributes
    ----------
    x_name, y_name : str
    x : ndarray, shape (nx,)
    y : ndarray, shape (ny,)
        The axes' values, ascending.
    fixed : dict
        The values of the other parameters that were given.
    instability_factor, error_estimate : ndarray, shape (ny, nx)
    multipliers : ndarray, shape (ny, nx, states), complex
    converged, unstable : ndarray of bool, shape (ny, nx)
    intervals : tuple of tuple of (lo, hi, peak_j), length ny
        For each ``y``, the unstable intervals in ``x``, refined as a sweep's: their
        edges are points of the transition curves.
    refinement : tuple of RefinedIntervals, length ny
    tolerance : float
        The edge tolerance, in the unit of ``x``.
    x_unit, y_unit : None
        Unknown (for :func:`~enginemount.report.plotting.plot_chart`'s labels).
    """

    x_name: str
    x: np.ndarray
    y_name: str
    y: np.ndarray
    fixed: dict
    instability_factor: np.ndarray
    error_estimate: np.ndarray
    multipliers: np.ndarray
    converged: np.ndarray
    unstable: np.ndarray
    intervals: tuple
    refinement: tuple
    tolerance: float
    x_unit: None = None
    y_unit: None = None

    def edges(self) -> list[tuple[float, float]]:
        """The refined edges that are not an end of the x grid, as ``(x, y)``: points of
        the transition curves."""
        lo, hi = self.x[0], self.x[-1]
        return [(e, float(yv)) for yv, row in zip(self.y, self.intervals, strict=True)
                for a, b, _ in row for e in (a, b) if lo < e < hi]

    def __repr__(self) -> str:
        share = float(self.unstable.mean())
        extra = sum(r.points for r in self.refinement)
        return (f"FamilyChart({self.x_name} = {_span(self.x)} x {self.y_name} = "
                f"{_span(self.y)}, {self.x.size} x {self.y.size} points: "
                f"{100 * share:.3g} % unstable, j up to "
                f"{float(self.instability_factor.max()):.6g}; {len(self.edges())} refined "
                f"edges to {self.tolerance:.3g}, {extra} refinement points)")

    def plot(self, ax=None, title: str | None = None):
        """j over the plane, the unstable region outlined, the refined edges marked
        (:func:`~enginemount.report.family_plots.plot_family_chart`); a matplotlib
        Figure."""
        from enginemount.report.family_plots import plot_family_chart

        return plot_family_chart(self, ax=ax, title=title)
