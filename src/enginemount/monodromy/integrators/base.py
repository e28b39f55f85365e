"""The contract of a Floquet integrator (:class:`Integrator`)."""

from __future__ import annotations

import numpy as np

from enginemount.monodromy.spectra import (
    block_spectra,
    conditioning_error,
    periodic_trace_integrals,
)

__all__ = ["Integrator"]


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
    4. How a level is computed: :meth:`levels` (monodromies, multipliers, and where
       asked the round-off floor :func:`~enginemount.monodromy.spectra.conditioning_error`,
       for several systems at once) and :meth:`trace_integrals` (of ``tr P`` over the
       period, for Liouville's formula).
    5. Fixed steps: :meth:`single`, the second level :meth:`check_steps` and
       :meth:`fixed_error` (the error estimate from their difference).

    ``richardson``: whether ``floquet(..., extrapolate=True)`` applies (RK4 only).
    Subclasses are immutable (frozen dataclasses), so one instance per name is shared.
    """

    name: str = ""
    order: float = 0
    richardson = False

    # ------------------------------------------------------------- step control
    def spectral_samples(self, samples: int) -> int:
        """Samples of ``P(t)`` over the period for the first guess: 3 by default (an odd
        number: coefficients of period ``T/2`` are not seen twice at the same phase)."""
        return min(samples, 3)

    def initial_steps(self, rho_t: float, accuracy: float) -> int:
        """First guess of the steps from ``rho T`` for an accuracy on the multipliers."""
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
    def monodromies(self, systems, steps, check: bool = True) -> list:
        """``(X, trace integral or None)`` of each system at its number of steps."""
        raise NotImplementedError

    def levels(self, systems, steps, want, check: bool = True):
        """One level of several systems: ``(X, b, cond, traces)``.

        ``X`` (G, 2n, 2n) the monodromies, ``b`` (G, 2n) their multipliers, ``cond``
        (G,) :func:`~enginemount.monodromy.spectra.conditioning_error` where ``want``
        is True (NaN elsewhere), ``traces`` whatever :meth:`trace_integrals` takes.
        Default: :meth:`monodromies`, then the spectra block by block
        (:func:`~enginemount.monodromy.spectra.block_spectra`), batched.
        """
        out = self.monodromies(systems, steps, check)
        Xs = np.stack([X for X, _ in out])
        want = np.asarray(want, dtype=bool)
        steps = np.asarray(steps)
        b = np.empty((len(Xs), Xs.shape[1]), dtype=complex)
        cond = np.full(len(Xs), np.nan)
        if (~want).any():
            b[~want] = block_spectra(Xs[~want])[0]
        if want.any():
            b[want], cond[want] = block_spectra(Xs[want], steps[want])
        return Xs, b, cond, [tr for _, tr in out]

    def trace_integrals(self, systems, traces) -> np.ndarray:
        """Integrals of ``tr P`` over the period, given the last level's ``traces``:
        by default the converged periodic trapezoidal rule
        (:func:`~enginemount.monodromy.spectra.periodic_trace_integrals`)."""
        return periodic_trace_integrals(systems)

    # -------------------------------------------------------------- fixed steps
    def single(self, system, steps: int):
        """``(X, trace or None, multipliers)`` of one system at ``steps`` (all
        eigenvalues of the whole matrix at once)."""
        X, tr = self.monodromies([system], [steps])[0]
        return X, tr, np.linalg.eigvals(X)

    def check_steps(self, steps: int) -> int:
        """The second level of a fixed-steps run: ``2 * steps``."""
        return 2 * steps

    def fixed_error(self, difference: float) -> float:
        """Error of the multipliers at ``steps`` from their ``difference`` to
        :meth:`check_steps`: Richardson with the theoretical ratio ``2^order``."""
        r = 2.0 ** self.order
        return difference * r / (r - 1)

    def conditioning(self, system, X, steps: int) -> float:
        """The round-off floor of the multipliers of ``X`` (the monodromy of ``system``)
        (:func:`~enginemount.monodromy.spectra.conditioning_error`)."""
        return conditioning_error(X, steps)

