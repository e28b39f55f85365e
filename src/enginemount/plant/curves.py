"""Mount test data: a nonlinear force-deflection curve per axis, and tables of dynamic
stiffness and loss factor over frequency.

Both are data, not model parameters (fields declared with
:func:`~enginemount.plant.parameters.fixed`): they are numbers only, never CasADi
symbols.

* :class:`MountCurve`: ``force(deflection)`` through the measured points, interpolated
  by a monotone piecewise cubic (PCHIP, :class:`scipy.interpolate.PchipInterpolator`).
  PCHIP keeps the data's monotonicity (a cubic spline overshoots between points and can
  give a negative tangent stiffness), is C1 (the tangent stiffness is continuous, which
  Newton's method needs) and local (a point changes only its neighbouring intervals), and
  it reproduces a straight branch exactly away from its ends (a bilinear curve has the
  stiffness of its branch). Outside the table the curve goes on straight with its end
  slope; an equilibrium there is refused by the callers (the data do not cover it).
* :class:`DynamicTable`: storage stiffness ``k'(f)`` and loss factor ``eta(f)`` per axis,
  linear in frequency between the measured points and flat beyond them (the callers warn
  when a frequency they use lies outside).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MountCurve", "DynamicTable"]


@dataclass(frozen=True)
class MountCurve:
    """Force (N) that a mount transmits along one axis against its deflection (m).

    ``deflection`` is strictly increasing and contains 0, where ``force`` is 0; ``force``
    is strictly increasing (the schema checks both).

    Examples
    --------
    >>> c = MountCurve((-0.02, -0.01, 0.0, 0.01), (-4000.0, -1000.0, 0.0, 1000.0))
    >>> float(c.tangent(0.005))          # the straight upper branch: 1e5 N/m
    100000.0
    """

    deflection: tuple
    force: tuple

    def _pchip(self):
        from scipy.interpolate import PchipInterpolator  # scipy only where curves are used

        return PchipInterpolator(np.asarray(self.deflection, float),
                                 np.asarray(self.force, float), extrapolate=False)

    @property
    def span(self) -> tuple[float, float]:
        """Lowest and highest tabulated deflection, m."""
        return float(self.deflection[0]), float(self.deflection[-1])

    def contains(self, d: float, slack: float = 1e-12) -> bool:
        """Whether the deflection ``d`` lies within the table."""
        lo, hi = self.span
        tol = slack * max(hi - lo, 1e-300)
        return lo - tol <= d <= hi + tol

    def _ends(self, p):
        lo, hi = self.span
        dp = p.derivative()
        return (lo, float(self.force[0]), float(dp(lo))), (hi, float(self.force[-1]),
                                                          float(dp(hi)))

    def __call__(self, d):
        """Force, N, at deflection(s) ``d`` (straight with the end slope outside)."""
        d = np.asarray(d, dtype=float)
        p = self._pchip()
        (lo, flo, slo), (hi, fhi, shi) = self._ends(p)
        inside = np.clip(d, lo, hi)
        out = p(inside)
        return np.where(d < lo, flo + slo * (d - lo), np.where(d > hi, fhi + shi * (d - hi),
                                                               out))

    def tangent(self, d):
        """Tangent stiffness ``dF/dd``, N/m, at deflection(s) ``d``."""
        d = np.asarray(d, dtype=float)
        p = self._pchip()
        lo, hi = self.span
        return p.derivative()(np.clip(d, lo, hi))


@dataclass(frozen=True)
class DynamicTable:
    """Dynamic stiffness and loss factor of a mount over frequency, per axis.

    Attributes
    ----------
    frequency_hz : tuple of float
        Strictly increasing, Hz.
    stiffness : tuple of 3 (tuple of float or None)
        Storage stiffness ``k'`` at each frequency, N/m, for x, y, z; None: the axis
        keeps its static stiffness at every frequency.
    loss_factor : tuple of 3 (tuple of float or None)
        Loss factor ``eta`` at each frequency (dimensionless); None: the axis takes the
        mount's constant ``loss_factor`` (0 if none).
    """

    frequency_hz: tuple
    stiffness: tuple = (None, None, None)
    loss_factor: tuple = (None, None, None)

    def storage(self, axis: int, f_hz):
        """``k'(|f|)``, N/m, or None for an axis without a stiffness table."""
        table = self.stiffness[axis]
        if table is None:
            return None
        return np.interp(np.abs(f_hz), self.frequency_hz, table)

    def loss(self, axis: int, f_hz):
        """``eta(|f|)``, or None for an axis without a loss-factor table."""
        table = self.loss_factor[axis]
        if table is None:
            return None
        return np.interp(np.abs(f_hz), self.frequency_hz, table)

    def outside(self, f_hz) -> np.ndarray:
        """The frequencies (Hz, > 0) of ``f_hz`` outside the table's range."""
        f = np.abs(np.atleast_1d(np.asarray(f_hz, dtype=float)))
        f = f[f > 0]
        return f[(f < self.frequency_hz[0] * (1 - 1e-12))
                 | (f > self.frequency_hz[-1] * (1 + 1e-12))]
