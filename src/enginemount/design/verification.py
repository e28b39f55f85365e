"""The verification's records: a design's stability check (:class:`StabilityCheck`),
the rows of its mode windows, static limits and ratios, and the whole independent check
of an optimum (:class:`Verification`), each a frozen dataclass with typed fields whose
:meth:`summary` is its part of ``kind: optimize``'s ``summary.json`` (the keys that file
has always had)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["StabilityCheck", "ModeRow", "StaticRow", "RatioRow", "Verification"]


@dataclass(frozen=True)
class StabilityCheck:
    """The stability test of one design (:class:`~enginemount.design.stability_test.
    StabilityTest`): the largest multiplier modulus and its error estimate per speed.

    Attributes
    ----------
    speeds_hz : ndarray, shape (k,)
        Sorted, Hz.
    instability_factor, error_estimate : ndarray, shape (k,)
    """

    speeds_hz: np.ndarray
    instability_factor: np.ndarray
    error_estimate: np.ndarray

    def passes(self, rho_max: float) -> bool:
        """Whether every factor is within ``rho_max`` (beyond its error estimate and a
        round-off floor of 1e-9)."""
        return bool(np.all(np.asarray(self.instability_factor)
                           <= rho_max + np.asarray(self.error_estimate) + 1e-9))


@dataclass(frozen=True)
class ModeRow:
    """The dominant mode of a mode window's DOF in the verification."""

    mode: str
    frequency_hz: float
    energy_fraction: float
    ok: bool

    def summary(self) -> dict:
        return {"mode": self.mode, "frequency_hz": self.frequency_hz,
                "energy_fraction": self.energy_fraction, "ok": self.ok}


@dataclass(frozen=True)
class StaticRow:
    """One bounded static deflection of the verification (mount numbered from 1), or a
    load case without an equilibrium (``error``: why; ``mount``, ``axis``,
    ``deflection_m`` and ``max_m`` None)."""

    load_case: str
    ok: bool
    mount: int | None = None
    axis: str | None = None
    deflection_m: float | None = None
    max_m: float | None = None
    error: str | None = None

    def summary(self) -> dict:
        if self.error is not None:
            return {"load_case": self.load_case, "ok": self.ok, "error": self.error}
        return {"load_case": self.load_case, "mount": self.mount, "axis": self.axis,
                "deflection_m": self.deflection_m, "max_m": self.max_m, "ok": self.ok}


@dataclass(frozen=True)
class RatioRow:
    """One bounded parameter ratio of the verification (``min``, ``max`` None where
    free)."""

    numerator: str
    denominator: str
    ratio: float
    min: float | None
    max: float | None
    ok: bool

    def summary(self) -> dict:
        return {"numerator": self.numerator, "denominator": self.denominator,
                "ratio": self.ratio, "min": self.min, "max": self.max, "ok": self.ok}


@dataclass(frozen=True)
class Verification:
    """The independent check of an optimum (:func:`~enginemount.design.verdict.
    verify_optimum`).

    Attributes
    ----------
    speeds_hz, instability_factor, error_estimate : ndarray
        The final design's stability check (:class:`StabilityCheck`): the 4x denser grid
        and the refinement's speeds.
    max_instability_factor : float
    rho_max_satisfied : bool
    natural_frequencies_hz : ndarray or None
        Of the time-averaged system, where they are bounded.
    natural_frequencies_satisfied : bool
    objective_optimizer, objective_optimizer_initial : float
        The NLP's objective of the final and the start design.
    objective_method : str
        ``kind: response``'s method.
    objective_by_shooting : float or None
        Viscous mounts; None with hysteretic ones.
    objective_reference : float
        Shooting's, or the response's harmonic balance.
    objective_reference_label : str
    objective_relative_difference : float
        Of the optimiser's objective from the reference.
    instability_factor_initial_design : ndarray
        The start design on the same speeds.
    mode_windows, static_limits, ratios : tuple of ModeRow, StaticRow, RatioRow
    objective_agrees : bool
    objective_dynamic_initial, objective_dynamic_final : float or None
        With ``include_static``: the objective's dynamic part (orders > 0) by the same
        responses.
    """

    speeds_hz: np.ndarray
    instability_factor: np.ndarray
    error_estimate: np.ndarray
    max_instability_factor: float
    rho_max_satisfied: bool
    natural_frequencies_hz: np.ndarray | None
    natural_frequencies_satisfied: bool
    objective_optimizer: float
    objective_optimizer_initial: float
    objective_method: str
    objective_by_shooting: float | None
    objective_reference: float
    objective_reference_label: str
    objective_relative_difference: float
    instability_factor_initial_design: np.ndarray
    mode_windows: tuple = ()
    static_limits: tuple = ()
    ratios: tuple = ()
    objective_agrees: bool = True
    objective_dynamic_initial: float | None = None
    objective_dynamic_final: float | None = None

    @property
    def modes_satisfied(self) -> bool:
        return all(r.ok for r in self.mode_windows)

    @property
    def static_limits_satisfied(self) -> bool:
        return all(r.ok for r in self.static_limits)

    @property
    def ratios_satisfied(self) -> bool:
        return all(r.ok for r in self.ratios)

    @property
    def passed(self) -> bool:
        """Every check holds."""
        return (self.rho_max_satisfied and self.objective_agrees
                and self.natural_frequencies_satisfied and self.modes_satisfied
                and self.static_limits_satisfied and self.ratios_satisfied)

    def summary(self) -> dict:
        """The summary's ``verification`` (its keys, in its order)."""
        dynamic = {} if self.objective_dynamic_initial is None else {
            "objective_dynamic_initial": self.objective_dynamic_initial,
            "objective_dynamic_final": self.objective_dynamic_final}
        return {"speeds_hz": self.speeds_hz, "instability_factor": self.instability_factor,
                "error_estimate": self.error_estimate,
                "max_instability_factor": self.max_instability_factor,
                "rho_max_satisfied": self.rho_max_satisfied,
                "natural_frequencies_hz": self.natural_frequencies_hz,
                "natural_frequencies_satisfied": self.natural_frequencies_satisfied,
                "objective_optimizer": self.objective_optimizer,
                "objective_optimizer_initial": self.objective_optimizer_initial,
                "objective_method": self.objective_method,
                "objective_by_shooting": self.objective_by_shooting,
                "objective_reference": self.objective_reference,
                "objective_reference_label": self.objective_reference_label, **dynamic,
                "objective_relative_difference": self.objective_relative_difference,
                "instability_factor_initial_design": self.instability_factor_initial_design,
                "mode_windows": [r.summary() for r in self.mode_windows],
                "static_limits": [r.summary() for r in self.static_limits],
                "ratios": [r.summary() for r in self.ratios],
                "objective_agrees": self.objective_agrees}
