"""The result of a Floquet analysis (:class:`FloquetResult`) and the one ordering of
multipliers used everywhere (:func:`sort_multipliers`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FloquetResult", "sort_multipliers", "multiplier_order"]


@dataclass(frozen=True)
class FloquetResult:
    """Floquet analysis of one periodic system.

    Attributes
    ----------
    multipliers : ndarray, shape (2n,), complex
        Eigenvalues ``b_i`` of the monodromy matrix, by decreasing modulus.
    monodromy : ndarray, shape (2n, 2n), or None
        ``X(T)`` from ``X(0) = I``, state ``[q; q']``. None where the caller asked for
        the multipliers only (``keep_monodromy=False``: sweeps and charts, which would
        otherwise hold and ship a 2n x 2n matrix per point for nothing).
    period : float
        ``T``, s.
    steps : int
        Integrator steps over one period used for ``monodromy``.
    error_estimate : float
        Estimated absolute error of the multipliers: the larger of the step-doubling
        (truncation) estimate and :func:`conditioning_error` (round-off amplified by
        the eigenvalue condition, which dominates next to a double multiplier).
    liouville_residual : float
        ``|det X(T) - exp(integral of tr P dt)|``.
    trace_integral : float
        Integral of ``tr P`` over one period: Simpson's rule on the RK4 nodes, or for
        Gauss-Legendre the converged periodic trapezoidal rule
        (:func:`periodic_trace_integral`).
    accuracy : float or None
        Requested accuracy, None when the steps were fixed.
    converged : bool
        False when the automatic selection stopped at :data:`MAX_STEPS` before its
        truncation estimate reached ``accuracy``. Also True when the differences
        between step counts fell to the round-off floor (:func:`conditioning_error`),
        where more steps cannot help: ``error_estimate`` then exceeds ``accuracy`` and
        says what is reachable.
    method : str
        Integrator: ``"rk4"`` or ``"gauss<order>"``.
    """

    multipliers: np.ndarray
    monodromy: np.ndarray | None
    period: float
    steps: int
    error_estimate: float
    liouville_residual: float
    trace_integral: float
    accuracy: float | None
    converged: bool
    method: str = "rk4"

    @property
    def instability_factor(self) -> float:
        """``j = max |b_i|``, dimensionless."""
        return float(np.abs(self.multipliers).max())

    @property
    def exponents(self) -> np.ndarray:
        """Characteristic exponents ``a_i = log(b_i) / T`` (principal log), 1/s."""
        return np.log(self.multipliers.astype(complex)) / self.period

    @property
    def tolerance(self) -> float:
        """Margin on ``j - 1`` below which the verdict is 'marginal'."""
        return max(self.error_estimate, 1e-10)

    @property
    def stability(self) -> str:
        """``"unstable"`` if ``j > 1 + tolerance``, ``"asymptotically stable"`` if
        ``j < 1 - tolerance``, else ``"marginally stable"`` (on the unit circle within the
        error estimate)."""
        j = self.instability_factor
        if j > 1 + self.tolerance:
            return "unstable"
        if j < 1 - self.tolerance:
            return "asymptotically stable"
        return "marginally stable"

    @property
    def stable(self) -> bool:
        """True unless a multiplier lies outside the unit circle by more than the error."""
        return self.stability != "unstable"

    def plot(self, ax=None):
        """Multipliers on the unit circle; see
        :func:`enginemount.report.plotting.plot_multipliers`."""
        # imported here: analysis code never imports matplotlib (0.3 s) unless it plots
        from enginemount.report.plotting import plot_multipliers

        return plot_multipliers(self, ax=ax)


def multiplier_order(b: np.ndarray) -> np.ndarray:
    """Indices that sort multipliers by decreasing modulus (rounded to 12 digits, so that
    moduli equal up to round-off tie), then by decreasing real part, then decreasing
    imaginary part: the one ordering of multipliers (and of their eigenvectors)."""
    b = np.asarray(b, dtype=complex)
    return np.lexsort((-b.imag, -b.real, -np.round(np.abs(b), 12)))


def sort_multipliers(b: np.ndarray) -> np.ndarray:
    """Multipliers in the order of :func:`multiplier_order`.

    >>> sort_multipliers([0.5, -1.0, 1j, 1.0])
    array([ 1. +0.j,  0. +1.j, -1. +0.j,  0.5+0.j])
    """
    b = np.asarray(b, dtype=complex)
    return b[multiplier_order(b)]
