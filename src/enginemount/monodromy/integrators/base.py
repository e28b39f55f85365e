"""The contract of a Floquet integrator (:class:`Integrator`) and one level of its step
ladder (:class:`Level`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from enginemount.monodromy.spectra import (
    block_spectra,
    trace_integrals_of,
)

__all__ = ["Integrator", "Level", "Product"]

#: Unit round-off of float64.
_U = np.finfo(float).eps / 2


@dataclass(frozen=True)
class Product:
    """A monodromy matrix and what its computation saw.

    Attributes
    ----------
    X : ndarray, shape (2n, 2n)
        ``X(T)`` from ``X(0) = I``.
    peak : float
        Largest Frobenius norm of the running product ``X(t_k)`` over the steps (an
        upper bound where DOF groups are stepped apart), at least ``||I|| = sqrt(2n)``.
    roughness : float
        :meth:`~enginemount.monodromy.smoothness.RoughnessMeter.roughness` of the step
        grid; NaN where it was not measured.
    trace : float or None
        Integral of ``tr P`` over the period by the same nodes, where asked for.
    """

    X: np.ndarray
    peak: float
    roughness: float = math.nan
    trace: float | None = None


@dataclass(frozen=True)
class Level:
    """One system at one step count of the ladder.

    Attributes
    ----------
    steps : int
        Steps taken (over all pieces between breakpoints).
    X : ndarray or None
        The monodromy (None for Hill's method).
    multipliers : ndarray, complex
    floor : float
        Round-off floor of the multipliers
        (:func:`~enginemount.monodromy.spectra.block_spectra`); NaN where not asked.
    matrix_floor : float
        Round-off floor of ``X`` itself, ``4 u sqrt(steps) max_t ||X(t)||_F``; NaN where
        unknown.
    roughness : float
        Roughness of the coefficients on the step grid
        (:mod:`~enginemount.monodromy.smoothness`); NaN where not measured.
    trace : float or None
        Whatever :meth:`Integrator.trace_integrals` takes (RK4: its Simpson sum).
    kappa : float
        Largest eigenvalue condition number of ``X``; NaN where not computed.
    """

    steps: int
    X: np.ndarray | None
    multipliers: np.ndarray
    floor: float = math.nan
    matrix_floor: float = math.nan
    roughness: float = math.nan
    trace: float | None = None
    kappa: float = math.nan


class Integrator:
    """Base class of the integrators behind :data:`~enginemount.monodromy.integrators.INTEGRATORS`.

    The driver (:mod:`enginemount.monodromy.driver`) runs every integrator through the
    same step ladder (:func:`~enginemount.monodromy.ladder.step_ladder`); a subclass says

    1. ``name`` (as in :class:`~enginemount.monodromy.result.FloquetResult.method`) and
       ``order`` (of the truncation error in the step; ``math.inf`` for spectral
       convergence).
    2. Its first guess: :meth:`spectral_samples` (samples of ``P(t)`` for the largest
       eigenvalue modulus ``rho``) and :meth:`initial_steps` (steps from ``rho T``).
    3. Its ladder: :meth:`first_levels` (the coarse and middle levels and whether the
       coarse one is skipped), :meth:`grow` (the next level), :meth:`trusts` (whether an
       observed convergence ratio may be used for Richardson's estimate) and
       :meth:`max_level`.
    4. How a level is computed: :meth:`levels` (one :class:`Level` per system:
       monodromies, multipliers, and where asked the round-off floors, for several systems
       at once; by default from :meth:`products`) and :meth:`trace_integrals` (of
       ``tr P`` over the period, for Liouville's formula).
    5. Fixed steps: :meth:`single`, the second level :meth:`check_steps` and
       :meth:`fixed_error` (the error estimate from their difference).
    6. Whether it can tell rough coefficients: ``nodes`` (the step's sample points as
       fractions of a step, for :mod:`~enginemount.monodromy.smoothness`; None: it
       cannot) and ``stages`` (the smooth rate of the roughness is ``h^stages``).

    ``richardson``: whether ``floquet(..., extrapolate=True)`` applies (RK4 only).
    Subclasses are immutable (frozen dataclasses), so one instance per name is shared.
    """

    name: str = ""
    order: float = 0
    richardson = False
    nodes = None
    stages = 0

    # ------------------------------------------------------------- step control
    def spectral_samples(self, samples: int) -> int:
        """Samples of ``P(t)`` over the period for the first guess: 3 by default (an odd
        number: coefficients of period ``T/2`` are not seen twice at the same phase)."""
        return min(samples, 3)

    def initial_steps(self, rho_t: float, accuracy: float) -> int:
        """First guess of the steps from ``rho T`` for an accuracy on the multipliers;
        it must not decrease as ``rho_t`` grows (the first guess skips the eigenvalues
        where a bound of ``rho`` gives the count of its floor:
        :func:`~enginemount.monodromy.ladder.initial_steps_many`)."""
        raise NotImplementedError

    def first_levels(self, fine: int) -> tuple[int, int, bool]:
        """``(coarse, middle, skip_coarse)`` of the ladder from the guess ``fine``."""
        raise NotImplementedError

    def grow(self, k: int) -> int:
        """The level after ``k``."""
        raise NotImplementedError

    def trusts(self, ratio: float, d_prev: float, expected: float, b: np.ndarray,
               coarse_steps: int) -> bool:
        """Use the observed convergence ratio (else the plain difference bounds the
        error)."""
        return True

    def max_level(self, max_steps: int) -> int:
        """The highest level the automatic selection may reach."""
        return max_steps

    def with_kernel(self, kernel: str) -> Integrator:
        """This integrator with another step-matrix kernel (RK4 only)."""
        if kernel != "numpy":
            raise ValueError(f"`kernel` {kernel!r} applies to method 'rk4' only")
        return self

    # ------------------------------------------------------------------ levels
    def products(self, systems, steps, check: bool = True) -> list:
        """One :class:`Product` per system at its number of steps."""
        raise NotImplementedError

    def levels(self, systems, steps, want, check: bool = True) -> list[Level]:
        """One :class:`Level` per system at ``steps[g]``.

        The round-off floors are computed where ``want`` is True. Default:
        :meth:`products`, then the spectra block by block
        (:func:`~enginemount.monodromy.spectra.block_spectra`), batched.
        """
        Xs, peaks, rough, traces = self.product_arrays(systems, steps, check)
        want = np.asarray(want, dtype=bool)
        counts = np.array([sum(r.count for r in sy.runs(N)) if sy.breakpoints else int(N)
                           for sy, N in zip(systems, steps, strict=True)])
        b = np.empty((len(Xs), Xs.shape[1]), dtype=complex)
        cond = np.full(len(Xs), np.nan)
        kappa = np.full(len(Xs), np.nan)
        if (~want).any():
            b[~want] = block_spectra(Xs[~want])[0]
        if want.any():
            b[want], cond[want], kappa[want] = block_spectra(
                Xs[want], counts[want], peaks[want], with_kappa=True)
        mfloor = 4 * _U * np.sqrt(counts) * peaks
        return [Level(N, X, bg, c, f, r, tr, k)      # (Python numbers)
                for N, X, bg, c, f, r, tr, k in zip(counts.tolist(), Xs, b, cond.tolist(),
                                                    mfloor.tolist(), rough, traces,
                                                    kappa.tolist(), strict=True)]

    def product_arrays(self, systems, steps, check: bool = True) -> tuple:
        """:meth:`products` as ``(X (G, m, m), peak (G,), roughness, trace)`` (the last
        two lists), for :meth:`levels`."""
        prods = self.products(systems, steps, check)
        return (np.array([p.X for p in prods]), np.array([p.peak for p in prods]),
                [p.roughness for p in prods], [p.trace for p in prods])

    def trace_integrals(self, systems, traces) -> np.ndarray:
        """Integrals of ``tr P`` over the period, given the last level's ``traces``:
        by default converged quadrature on the coefficients
        (:func:`~enginemount.monodromy.spectra.trace_integrals_of`)."""
        return trace_integrals_of(systems)

    # -------------------------------------------------------------- fixed steps
    def single(self, system, steps: int):
        """``(X, trace or None, multipliers)`` of one system at ``steps`` (all
        eigenvalues of the whole matrix at once)."""
        p = self.products([system], [steps])[0]
        return p.X, p.trace, np.linalg.eigvals(p.X)

    def check_steps(self, steps: int) -> int:
        """The second level of a fixed-steps run: ``2 * steps``."""
        return 2 * steps

    def fixed_error(self, difference: float) -> float:
        """Error of the multipliers at ``steps`` from their ``difference`` to
        :meth:`check_steps`: Richardson with the theoretical ratio ``2^order``."""
        r = 2.0 ** self.order
        return difference * r / (r - 1)
