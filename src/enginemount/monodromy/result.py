"""The result of a Floquet analysis (:class:`FloquetResult`) and the one ordering of
multipliers used everywhere (:func:`sort_multipliers`)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["FloquetResult", "sort_multipliers", "multiplier_order", "multiplier_orders",
           "eigenvectors", "TIE_TOLERANCE"]


@dataclass(frozen=True)
class FloquetResult:
    """Floquet analysis of one periodic system.

    Attributes
    ----------
    multipliers : ndarray, shape (states,), complex
        Eigenvalues ``b_i`` of the monodromy matrix, in the canonical order of
        :func:`multiplier_order` (by decreasing modulus).
    monodromy : ndarray, shape (states, states), or None
        ``X(T)`` from ``X(0) = I``, state ``[q; q']`` (``x`` for a first-order system,
        ``states = n``). None where the caller asked for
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
    message : str
        Empty, or what the caller should know: a round-off floor above the accuracy,
        the step limit, rough coefficients, or the breakpoints the step control found.
    breakpoints : tuple of float
        The times (s) the steps were aligned to: the system's own and those found where
        its coefficients jump or kink.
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
    message: str = ""
    breakpoints: tuple = ()

    @property
    def instability_factor(self) -> float:
        """``j = max |b_i|``, dimensionless."""
        return float(np.abs(self.multipliers).max())

    @property
    def exponents(self) -> np.ndarray:
        """Characteristic (Floquet) exponents ``a_i = log(b_i) / T``, 1/s, in the order of
        :attr:`multipliers`.

        The principal branch of the logarithm: ``Im a_i`` in ``(-pi/T, pi/T]``, so an
        exponent is defined up to multiples of ``2 pi i / T`` (the frequency of the
        coefficients), and a solution ``x_i(t) = exp(a_i t) p_i(t)`` has a
        ``T``-periodic ``p_i``. A real negative multiplier (its imaginary part within
        :data:`TIE_TOLERANCE` of zero, relative) gives ``Im a_i = +pi/T``: ``p_i`` is then
        ``2T``-periodic up to sign (``T``-antiperiodic). ``Re a_i = log|b_i| / T`` does not
        depend on the branch.
        """
        b = np.asarray(self.multipliers, dtype=complex)
        real = np.abs(b.imag) <= TIE_TOLERANCE * np.maximum(1.0, np.abs(b))
        b = np.where(real, b.real + 0j, b)
        return np.log(b) / self.period

    @cached_property
    def _modes(self) -> tuple[np.ndarray, np.ndarray]:
        if self.monodromy is None:
            raise ValueError(f"this result keeps no monodromy (method {self.method!r}, or "
                             f"keep_monodromy=False): its eigenvectors are not known; run "
                             f"floquet with a time-stepping method (gauss16, rk4)")
        return eigenvectors(self.monodromy, self.multipliers)

    @property
    def right_eigenvectors(self) -> np.ndarray:
        """Right eigenvectors ``x_i`` of :attr:`monodromy` (``X x_i = b_i x_i``), column
        ``i`` for ``multipliers[i]``: unit 2-norm, the largest entry real and positive
        (so a conjugate pair of multipliers has conjugate vectors). The initial states of
        the Floquet solutions ``X(t) x_i = exp(a_i t) p_i(t)``."""
        return self._modes[0]

    @property
    def left_eigenvectors(self) -> np.ndarray:
        """Left eigenvectors ``y_i`` (``y_i^H X = b_i y_i^H``), column ``i`` for
        ``multipliers[i]``, scaled so that ``y_i^H x_j = delta_ij`` with
        :attr:`right_eigenvectors`: ``y_i^H x0`` is the weight of mode ``i`` in an
        initial state ``x0``."""
        return self._modes[1]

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

    def __repr__(self) -> str:
        note = "" if not self.message else ", message=..."
        return (f"FloquetResult(j={self.instability_factor:.9g}, {self.stability}, "
                f"{self.multipliers.size} multipliers, method={self.method!r}, "
                f"steps={self.steps}, error_estimate={self.error_estimate:.2g}, "
                f"converged={self.converged}{note})")


def eigenvectors(X: np.ndarray, multipliers: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Right and left eigenvectors of ``X`` (columns), column ``i`` for ``multipliers[i]``
    (the eigenvalues of ``X`` as reported: each is paired with the nearest eigenvalue of
    this decomposition, one to one); normalised as :attr:`FloquetResult.
    right_eigenvectors` and :attr:`FloquetResult.left_eigenvectors` say."""
    from scipy.linalg import eig  # scipy only where modes are asked
    from scipy.optimize import linear_sum_assignment  # (0.5 s of start-up otherwise)

    w, vl, vr = eig(np.asarray(X, dtype=float), left=True, right=True)
    b = np.asarray(multipliers, dtype=complex)
    _, cols = linear_sum_assignment(np.abs(b[:, None] - w[None, :]))
    vr, vl = vr[:, cols], vl[:, cols]
    vr = vr / np.linalg.norm(vr, axis=0)
    big = vr[np.argmax(np.abs(vr), axis=0), np.arange(vr.shape[1])]
    vr = vr * (np.abs(big) / big)[None, :]             # largest entry real, positive
    dots = np.einsum("ij,ij->j", vl.conj(), vr)         # y_i^H x_i
    with np.errstate(divide="ignore", invalid="ignore"):
        vl = vl / dots.conj()[None, :]
    return vr, vl


#: Relative tolerance (of ``max(1, max |b|)``) within which two moduli, real parts or
#: imaginary parts of multipliers tie in :func:`multiplier_order`: far above the round-off
#: that separates BLAS kernels (1e-14 to 1e-12), far below any accuracy asked of a
#: multiplier.
TIE_TOLERANCE = 1e-9


def _clusters(keys: np.ndarray, groups: np.ndarray, tol) -> tuple[np.ndarray, np.ndarray]:
    """Order by ``(groups, keys)`` and the cluster of each item in that order: a new
    cluster where the group changes or the key steps by more than ``tol`` (a number, or
    one per item: the same within a group)."""
    order = np.lexsort((keys, groups))
    tol = tol if np.ndim(tol) == 0 else np.asarray(tol)[order][1:]
    step = (np.diff(groups[order]) != 0) | (np.diff(keys[order]) > tol)
    return order, np.concatenate([[0], np.cumsum(step)])


def multiplier_order(b: np.ndarray) -> np.ndarray:
    """Indices that sort multipliers canonically: by decreasing modulus, then decreasing
    real part, then decreasing imaginary part, values within :data:`TIE_TOLERANCE`
    (relative to ``max(1, max |b|)``) of their neighbour tying at the modulus and the real
    part. So a conjugate pair comes with its positive imaginary part first whatever
    round-off separates the two real parts, and the order (of multipliers, of their
    eigenvectors, of ``multipliers.csv``) does not depend on the BLAS kernel. The one
    ordering of multipliers (:func:`multiplier_orders` for many rows at once)."""
    b = np.asarray(b, dtype=complex).ravel()
    return multiplier_orders(b[None, :])[0]


def multiplier_orders(B: np.ndarray) -> np.ndarray:
    """:func:`multiplier_order` of each row of ``B`` (G, m), in one pass: the row is the
    outermost key of every sort, so each row is ordered exactly as alone."""
    B = np.asarray(B, dtype=complex)
    G, m = B.shape
    if B.size == 0:
        return np.zeros((G, m), dtype=np.int64)
    b = B.ravel()
    modulus = np.abs(b)
    tol = np.repeat(TIE_TOLERANCE * np.maximum(1.0, np.abs(B).max(axis=1)), m)
    rows = np.repeat(np.arange(G, dtype=np.int64), m)
    order, cluster = _clusters(-modulus, rows, tol)
    by_modulus = np.empty(b.size, dtype=np.int64)
    by_modulus[order] = cluster
    order, cluster = _clusters(-b.real, by_modulus, tol)
    by_real = np.empty(b.size, dtype=np.int64)
    by_real[order] = cluster
    flat = np.lexsort((-b.imag, by_real))    # rows stay apart: the outermost key
    return flat.reshape(G, m) - (np.arange(G, dtype=np.int64) * m)[:, None]


def sort_multipliers(b: np.ndarray) -> np.ndarray:
    """Multipliers in the order of :func:`multiplier_order`.

    >>> sort_multipliers([0.5, -1.0, 1j, 1.0])
    array([ 1. +0.j,  0. +1.j, -1. +0.j,  0.5+0.j])

    A conjugate pair whose real parts differ by round-off keeps ``+`` first:

    >>> sort_multipliers([0.1 - 0.9j, 0.1 + 1e-15 + 0.9j])
    array([0.1+0.9j, 0.1-0.9j])
    """
    b = np.asarray(b, dtype=complex)
    return b[multiplier_order(b)]
