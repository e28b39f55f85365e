"""The spec of ``kind: optimize`` and its parts (design variables, limits, ratios, mode
windows)."""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

from pydantic import Field, PlainValidator

from enginemount.errors import ProblemError
from enginemount.problem.context import SpecContext, check_order
from enginemount.problem.mount_rules import check_design_bounds, check_design_parameter
from enginemount.problem.schema import Positive, Spec
from enginemount.problem.spec_base import AnalysisSpec, LoadCaseSpec, RangeSpec, SpeedGrid, Speeds
from enginemount.problem.spec_robust import ToleranceSpec

__all__ = ["DesignSpec", "AxesLimitSpec", "StaticLimitSpec", "RatioSpec", "ModeWindowSpec",
           "FrequencyBoundsSpec", "RobustSpec", "OptimizeSpec", "Starts"]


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


class RobustSpec(Spec):
    """``analysis.robust`` of ``kind: optimize``: the constraints hold across the
    tolerances (scenarios and an exchange loop, :mod:`enginemount.uncertainty.
    robust_design`; docs/robustness.md)."""

    #: the rows as the top-level ``tolerances:`` (default: those)
    tolerances: Annotated[list[ToleranceSpec], Field(min_length=1)] | None = None
    #: the largest probability of a violation allowed (0.01: 1 %)
    probability: Annotated[float, Field(gt=0, lt=0.5)]
    objective: Literal["nominal", "mean"] = "nominal"
    #: samples of the verification's Monte Carlo on the optimum
    samples: Annotated[int, Field(ge=16, le=1_000_000)] = 1024
    #: samples of the exchange loop's check of each robust optimum
    exchange_samples: Annotated[int, Field(ge=8, le=100_000)] = 256
    #: realisations added as scenarios per exchange round
    scenarios_per_round: Annotated[int, Field(ge=1, le=20)] = 2
    #: exchange rounds (robust NLP solves)
    rounds: Annotated[int, Field(ge=1, le=20)] = 4
    #: scenarios of the mean objective (objective: mean)
    mean_samples: Annotated[int, Field(ge=2, le=256)] = 8
    seed: Annotated[int, Field(ge=0)] = 0
    confidence: Annotated[float, Field(gt=0, lt=1)] = 0.95
    #: requested multiplier accuracy of the Monte Carlos' Floquet points
    accuracy: Positive = 1e-6


class OptimizeSpec(SpeedGrid, AnalysisSpec):
    """``kind: optimize``: the mount design of least transmitted force (Ipopt)."""

    implementation: ClassVar[str] = "enginemount.analyses.optimize:OptimizeKind"
    kind: Literal["optimize"]
    design: Annotated[list[DesignSpec], Field(min_length=1)]
    speeds_hz: RangeSpec | Speeds
    weights: list[Positive] | None = None
    objective: Literal["total_mean_square", "mount_rms_sum",
                       "order_mean_square"] = "total_mean_square"
    orders: list[Annotated[float, Field(gt=0, le=200)]] | None = None  # build: per cycle
    include_static: bool = False       # the objective of orders >= 0 (default: > 0)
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
    #: hysteretic mounts: the NLP's harmonic balance of 2 N harmonics, as response's N
    #: (at most 126 harmonics: below half the response's 256 samples, see hill.py)
    harmonics: Annotated[int, Field(ge=1, le=63)] | None = None
    integrator: Literal["gauss", "rk4"] = "gauss"
    steps: list[Annotated[int, Field(ge=2)]] | None = None
    max_iter: Annotated[int, Field(ge=1, le=10000)] = 100
    rounds: Annotated[int, Field(ge=1, le=20)] = 4
    lti_presolve: bool = False
    starts: Starts = "auto"
    accuracy: Positive = 1e-9
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None
    robust: RobustSpec | None = None

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if self.robust is not None and self.robust.tolerances is None and not ctx.tolerances:
            raise ProblemError(ctx.key("robust.tolerances"), "missing required key (or give "
                                                             "the top-level tolerances)")
        count = self.speed_count()
        if self.weights is not None and len(self.weights) != count:
            raise ProblemError(ctx.key("weights"), f"must have one weight per speed "
                                                   f"({count}), got {len(self.weights)}")
        if self.steps is not None and len(self.steps) != count:
            raise ProblemError(ctx.key("steps"), f"must have one step count per speed "
                                                 f"({count}), got {len(self.steps)}")
        for i, d in enumerate(self.design):
            _check_design(d, ctx, ctx.key(f"design[{i}]"))
        for i, order in enumerate(self.orders or []):
            check_order(order, ctx.cycle, ctx.key(f"orders[{i}]"))

    def nominal_speed(self) -> float | None:
        return self.speed_bounds()[0]

    def points(self, n_formulations: int) -> tuple[int, str]:
        return self.speed_count(), "speeds_hz"


def _check_design(d: DesignSpec, ctx: SpecContext, where: str) -> None:
    """A design variable's bounds and start (in the unit the user typed,
    :func:`~enginemount.problem.mount_rules.check_design_bounds`), and that each of its
    parameters may be designed (:func:`~enginemount.problem.mount_rules.
    check_design_parameter`)."""
    check_design_bounds(d, where, ctx.source or {})
    for param in [d.parameter] if isinstance(d.parameter, str) else d.parameter:
        if param == "speed_hz":
            raise ProblemError(f"{where}.parameter", "speed_hz is the operating grid, not a "
                                                     "design variable")
        check_design_parameter(param, ctx.mounts, f"{where}.parameter")
