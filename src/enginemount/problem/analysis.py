"""The problem file's ``analysis`` part: one pydantic spec per analysis kind, chosen by
``analysis.kind`` (:data:`ANALYSIS_KINDS`). The numerics that run a kind live in
:mod:`enginemount.analyses`; a spec only says what the user may write.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, Field, PlainValidator

from enginemount.monodromy.integrators import check_method
from enginemount.problem.schema import Positive, Spec, three

__all__ = ["Integrator", "RangeSpec", "SeriesSpec", "MultipliersSpec", "SweepSpec", "AxisSpec",
           "ChartSpec", "InitialSpec", "TimeHistorySpec", "ResponseOptions", "SpeedOrGrid",
           "ResponseSpec", "CompareSpec", "DesignSpec", "AxesLimitSpec", "StaticLimitSpec",
           "RatioSpec", "ModeWindowSpec", "FrequencyBoundsSpec", "OptimizeSpec", "ModesSpec",
           "LoadCaseSpec", "StaticSpec", "Starts", "ANALYSIS_KINDS"]


def _integrator(v):
    check_method(v)
    return v


#: Floquet integrator name: ``rk4``, ``gauss<even order>`` or ``hill`` (see
#: :data:`enginemount.monodromy.integrators.INTEGRATORS`).
Integrator = Annotated[str, AfterValidator(_integrator)]


def _starts(v):
    if isinstance(v, str) and v == "auto":
        return v
    if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= 200:
        raise ValueError("must be 'auto' (the global search) or a number of local solves, "
                         f"an integer from 1 to 200, got {v!r}")
    return v


#: ``starts``: ``auto`` or a number of local solves (1: the local solve), see
#: :mod:`enginemount.design.rounds`.
Starts = Annotated[str | int, PlainValidator(_starts)]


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
    """The speed grid ``speeds_hz`` of a spec: a range or a list, in Hz."""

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


class SeriesSpec(Spec):
    label: str
    set: dict[str, float] = {}


class MultipliersSpec(Spec):
    kind: Literal["multipliers"]
    formulations: list[str] | None = None
    speed_hz: Positive | None = None
    accuracy: Positive = 1e-8
    steps: Annotated[int, Field(ge=1)] | None = None
    integrator: Integrator = "gauss16"


class SweepSpec(SpeedGrid, Spec):
    kind: Literal["sweep"]
    formulations: list[str] | None = None
    speeds_hz: RangeSpec | Speeds
    series: list[SeriesSpec] = []
    refine: bool = True
    edge_tolerance_hz: Positive = 1e-3
    refine_budget: Annotated[int, Field(ge=0)] = 500
    min_growth: Positive = 1e-3
    accuracy: Positive = 1e-6
    steps: Annotated[int, Field(ge=1)] | None = None
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None
    integrator: Integrator = "gauss16"


class AxisSpec(Spec):
    parameter: str
    start: float
    stop: float
    num: Annotated[int, Field(ge=2, le=2000)]

    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.num)


class ChartSpec(Spec):
    kind: Literal["chart"]
    x: AxisSpec
    y: AxisSpec
    speed_hz: Positive | None = None
    accuracy: Positive = 1e-6
    steps: Annotated[int, Field(ge=1)] | None = None
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None
    integrator: Integrator = "gauss16"


class InitialSpec(Spec):
    q: list[float] | None = None
    qdot: list[float] | None = None


class TimeHistorySpec(Spec):
    kind: Literal["time_history"]
    speed_hz: Positive | None = None
    initial: InitialSpec = InitialSpec()
    duration_s: Positive | None = None
    periods: Annotated[int, Field(ge=1, le=100000)] | None = None
    dofs: Annotated[list[str], Field(min_length=1)] | None = None
    accuracy: Positive = 1e-8
    steps: Annotated[int, Field(ge=1)] | None = None


class ResponseOptions(Spec):
    speed_hz: Positive | None = None
    method: Literal["collocation", "shooting", "harmonic_balance"] = "collocation"
    harmonics: Annotated[int, Field(ge=1, le=128)] | None = None
    intervals: Annotated[int, Field(ge=2, le=4096)] = 64
    degree: Annotated[int, Field(ge=1, le=9)] = 4
    scheme: Literal["legendre", "radau"] = "legendre"
    steps: Annotated[int, Field(ge=4)] | None = None
    samples: Annotated[int, Field(ge=16, le=65536)] = 256
    orders: Annotated[int, Field(ge=1, le=100)] = 12
    accuracy: Positive = 1e-8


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


class ResponseSpec(SpeedOrGrid, ResponseOptions):
    kind: Literal["response"]
    speeds_hz: RangeSpec | Speeds | None = None


class CompareSpec(SpeedOrGrid, ResponseOptions):
    kind: Literal["compare"]
    speeds_hz: RangeSpec | Speeds | None = None


class LoadCaseSpec(Spec):
    name: str
    gravity: bool = True
    #: None: the mean gas torque when the engine has gas forces, else 0.
    drive_torque_Nm: float | None = None
    acceleration_g: Annotated[list[float], AfterValidator(three)] = [0.0, 0.0, 0.0]


class DesignSpec(Spec):
    parameter: str | Annotated[list[str], Field(min_length=1)]
    lower: float
    upper: float
    start: float
    factors: Annotated[list[float], Field(min_length=1)] | None = None


class AxesLimitSpec(Spec):
    x: Positive | None = None
    y: Positive | None = None
    z: Positive | None = None


class StaticLimitSpec(Spec):
    load_case: str
    max_deflection: AxesLimitSpec
    mounts: Annotated[list[Annotated[int, Field(ge=1)]], Field(min_length=1)] | None = None


class RatioSpec(Spec):
    numerator: str
    denominator: str
    min: Positive | None = None
    max: Positive | None = None


class ModeWindowSpec(Spec):
    mode: Literal["fore_aft", "lateral", "bounce", "roll", "pitch", "yaw"]
    min_hz: Positive | None = None
    max_hz: Positive | None = None
    min_energy_fraction: Annotated[float, Field(gt=0, le=1)] | None = None


class FrequencyBoundsSpec(Spec):
    min: Positive | None = None
    max: Positive | None = None


class OptimizeSpec(SpeedGrid, Spec):
    kind: Literal["optimize"]
    design: Annotated[list[DesignSpec], Field(min_length=1)]
    speeds_hz: RangeSpec | Speeds
    weights: list[Positive] | None = None
    objective: Literal["total_mean_square", "mount_rms_sum",
                       "order_mean_square"] = "total_mean_square"
    orders: list[Annotated[float, Field(gt=0, le=200)]] | None = None  # build: per cycle
    moment_length: Positive = 1.0
    rho_max: Positive = 0.999
    max_static_deflection: Positive | None = None
    load_cases: list[LoadCaseSpec] | None = None
    static_limits: list[StaticLimitSpec] = []
    ratios: list[RatioSpec] = []
    modes: list[ModeWindowSpec] = []
    natural_frequencies_hz: FrequencyBoundsSpec | None = None
    intervals: Annotated[int, Field(ge=2, le=512)] = 16
    degree: Annotated[int, Field(ge=1, le=9)] = 4
    integrator: Literal["gauss", "rk4"] = "gauss"
    steps: list[Annotated[int, Field(ge=2)]] | None = None
    max_iter: Annotated[int, Field(ge=1, le=10000)] = 100
    rounds: Annotated[int, Field(ge=1, le=20)] = 4
    lti_presolve: bool = False
    starts: Starts = "auto"
    accuracy: Positive = 1e-9
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None



class ModesSpec(Spec):
    kind: Literal["modes"]
    speed_hz: Positive | None = None
    gyroscopic: bool = False


class StaticSpec(Spec):
    kind: Literal["static"]
    load_cases: Annotated[list[LoadCaseSpec], Field(min_length=1)] | None = None


ANALYSIS_KINDS = {"multipliers": MultipliersSpec, "sweep": SweepSpec, "chart": ChartSpec,
                  "time_history": TimeHistorySpec, "response": ResponseSpec,
                  "compare": CompareSpec, "optimize": OptimizeSpec, "modes": ModesSpec,
                  "static": StaticSpec}

