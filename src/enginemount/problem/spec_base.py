"""What every analysis spec shares: the base class :class:`AnalysisSpec` with its hooks,
the speed grids, the integrator name and the load cases.

A spec says what the user may write under ``analysis:`` for one kind; its
``check_against`` (run by a pydantic ``model_validator`` when the spec is validated with
a :class:`~enginemount.problem.context.SpecContext`) checks what involves the rest of the
problem. The kinds' own specs are in :mod:`~enginemount.problem.spec_floquet`,
:mod:`~enginemount.problem.spec_forced`, :mod:`~enginemount.problem.spec_design` and
:mod:`~enginemount.problem.spec_static`; :mod:`enginemount.problem.analysis` registers
them.
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, Field, ValidationInfo, model_validator

from enginemount.errors import ProblemError
from enginemount.monodromy.integrators import check_method
from enginemount.problem.context import SpecContext, check_paper_layout, context_of
from enginemount.problem.schema import Positive, Spec, three

__all__ = ["AnalysisSpec", "Integrator", "RangeSpec", "Speeds", "SpeedGrid", "SpeedOrGrid",
           "SeriesSpec", "LoadCaseSpec"]


def _integrator(v):
    try:
        check_method(v)
    except ValueError as exc:        # the Python argument's name is not the file's key
        raise ValueError(str(exc).replace("`method` must be", "must be", 1)) from None
    return v


#: Floquet integrator name: ``rk4``, ``gauss<even order>`` or ``hill`` (see
#: :data:`enginemount.monodromy.integrators.INTEGRATORS`).
Integrator = Annotated[str, AfterValidator(_integrator)]


class RangeSpec(Spec):
    start: Positive
    stop: Positive
    step: Positive

    def count(self) -> int:
        """Number of grid values (the grid itself is not made)."""
        if self.stop < self.start:
            raise ValueError("`stop` must be >= `start`")
        return int(np.floor((self.stop - self.start) / self.step + 1e-9)) + 1

    def values(self) -> np.ndarray:
        return np.round(self.start + self.step * np.arange(self.count()), 12)

    def bounds(self) -> list[float]:
        """First and last grid value, without making the grid."""
        n = self.count()
        return [float(np.round(self.start, 12)), float(np.round(self.start + self.step * (n - 1),
                                                                 12))]


def _distinct(speeds):
    seen = set()
    for f in speeds:
        if f in seen:
            raise ValueError(f"lists {f:g} Hz twice")
        seen.add(f)
    return speeds


#: A list of speeds, Hz: at least one, each once.
Speeds = Annotated[list[Positive], Field(min_length=1), AfterValidator(_distinct)]


def _bounds(speeds) -> list[float]:
    if isinstance(speeds, RangeSpec):
        return speeds.bounds()
    return [float(min(speeds)), float(max(speeds))]


def _count(speeds) -> int:
    return speeds.count() if isinstance(speeds, RangeSpec) else len(speeds)


class SpeedGrid:
    """The speed grid ``speeds_hz`` of a spec: a range or a list, in Hz (the grid is
    checked against the problem by :meth:`AnalysisSpec.check_against`)."""

    def speeds(self) -> np.ndarray:
        """The grid, Hz."""
        if isinstance(self.speeds_hz, RangeSpec):
            return self.speeds_hz.values()
        return np.array(self.speeds_hz, dtype=float)

    def speed_bounds(self) -> list[float]:
        """Lowest and highest speed, Hz, without making the grid."""
        return _bounds(self.speeds_hz)

    def speed_count(self) -> int:
        """Number of speeds, without making the grid."""
        return _count(self.speeds_hz)


class SpeedOrGrid:
    """``speeds_hz`` (a range or a list, Hz) when given, else the one ``speed_hz``."""

    def speeds(self) -> np.ndarray:
        """The speeds, Hz."""
        if isinstance(self.speeds_hz, RangeSpec):
            return self.speeds_hz.values()
        if self.speeds_hz is not None:
            return np.array(self.speeds_hz, dtype=float)
        return np.array([self.speed_hz], dtype=float)

    def speed_bounds(self) -> list[float]:
        """Lowest and highest speed, Hz, without making the grid."""
        return _bounds(self.speeds_hz if self.speeds_hz is not None else [self.speed_hz])

    def speed_count(self) -> int:
        """Number of speeds, without making the grid."""
        return _count(self.speeds_hz) if self.speeds_hz is not None else 1


class SeriesSpec(Spec):
    label: str
    set: dict[str, float] = {}


def _gear_ratio(v):
    if v == 0:
        raise ValueError("must not be 0 (the output torque is the drive torque times the "
                         "ratio; a case without drive torque leaves drive_torque_Nm out)")
    return v


class LoadCaseSpec(Spec):
    name: str
    gravity: bool = True
    #: N m, or ``mean_gas``: the mean (indicated) gas torque. Left out: 0, whatever the
    #: engine (a load case holds what it names; until issue 23 it defaulted to the mean
    #: gas torque on an engine with gas forces).
    drive_torque_Nm: float | Literal["mean_gas"] = 0.0
    #: Output torque over the drive torque of the powertrain the mounts hold (gearbox and
    #: final drive), its output shaft parallel to e1; negative where the output turns
    #: against the crank. The frame receives ``-gear_ratio * drive_torque_Nm`` about e1.
    gear_ratio: Annotated[float, AfterValidator(_gear_ratio)] = 1.0
    acceleration_g: Annotated[list[float], AfterValidator(three)] = [0.0, 0.0, 0.0]



class AnalysisSpec(Spec):
    """Base of every kind's spec: what the user may write under ``analysis:``.

    A subclass (one per kind, registered in :data:`enginemount.problem.analysis.
    ANALYSIS_KINDS`) declares its keys as fields, with ``kind`` a ``Literal`` of its
    name, and may override:

    1. :attr:`implementation`: ``"module:Class"`` of the kind that runs it (a subclass of
       :class:`enginemount.analyses.base.Kind`), imported on first use.
    2. :attr:`needs_engine`: False where the kind also runs on the SDOF equation.
    3. :meth:`check_against`: the checks that involve the rest of the problem (a
       :class:`~enginemount.problem.context.SpecContext`), raising
       :class:`~enginemount.errors.ProblemError` naming the key; call ``super()``.
    4. :meth:`nominal_speed`: the speed (Hz) the plant is built at, where the kind
       has one.
    5. :meth:`points`: how many Floquet points it asks for, and the key that sets it
       (for ``limits.max_points``).
    """

    implementation: ClassVar[str] = ""
    needs_engine: ClassVar[bool] = True

    @model_validator(mode="after")
    def _against_problem(self, info: ValidationInfo):
        ctx = context_of(info)
        if ctx is not None:
            self.check_against(ctx)
        return self

    def check_against(self, ctx: SpecContext) -> None:
        """The checks that need the rest of the problem. The base checks the speed grid,
        that the kind runs on the SDOF equation where that is given, and the
        ``formulations`` an analysis may list."""
        if isinstance(self, SpeedGrid | SpeedOrGrid) and getattr(self, "speeds_hz", None) \
                is not None:
            try:
                self.speed_count()
            except ValueError as exc:
                raise ProblemError(ctx.key("speeds_hz"), str(exc).replace("`", "")) from None
        if ctx.engine is None and self.needs_engine:
            raise ProblemError(ctx.key("kind"), f"analysis {self.kind!r} needs an engine (the "
                                                f"sdof system has no speed and no forcing)")
        names = getattr(self, "formulations", None) or []
        known = _formulation_names()
        for i, name in enumerate(names):
            if name not in known:
                raise ProblemError(ctx.key(f"formulations[{i}]"),
                                   f"unknown formulation {name!r}; expected one of "
                                   f"{', '.join(known)}")
            if name == "paper" and ctx.engine is not None:
                check_paper_layout(ctx.engine)

    def nominal_speed(self) -> float | None:
        """The speed (Hz) the plant is built at: ``speed_hz`` where the kind has it."""
        return getattr(self, "speed_hz", None)

    def points(self, n_formulations: int) -> tuple[int, str]:
        """Floquet points the spec asks for, and the key (relative to the analysis)
        that sets them: one per formulation by default."""
        return n_formulations, ""

    def require_speed(self, ctx: SpecContext, why: str = "") -> None:
        """ProblemError unless an engine problem gives ``speed_hz``."""
        if ctx.engine is not None and self.nominal_speed() is None:
            raise ProblemError(ctx.key("speed_hz"), f"missing required key{why}")


def _formulation_names() -> tuple[str, ...]:
    # the formulation registry names strings only: no numerics imported
    from enginemount.models import FORMULATIONS

    return tuple(FORMULATIONS)
