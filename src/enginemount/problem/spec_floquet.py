"""The specs of the Floquet kinds: ``multipliers``, ``sweep``, ``chart`` and
``time_history``."""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field

from enginemount.problem.context import SpecContext
from enginemount.problem.schema import Positive, Spec
from enginemount.problem.spec_base import (
    AnalysisSpec,
    Integrator,
    RangeSpec,
    SeriesSpec,
    SpeedGrid,
    Speeds,
)

__all__ = ["MultipliersSpec", "SweepSpec", "AxisSpec", "ChartSpec", "InitialSpec",
           "TimeHistorySpec"]


class MultipliersSpec(AnalysisSpec):
    """``kind: multipliers``: the Floquet multipliers at one speed."""

    implementation: ClassVar[str] = "enginemount.analyses.multipliers:MultipliersKind"
    needs_engine: ClassVar[bool] = False
    kind: Literal["multipliers"]
    formulations: list[str] | None = None
    speed_hz: Positive | None = None
    accuracy: Positive = 1e-8
    steps: Annotated[int, Field(ge=1)] | None = None
    integrator: Integrator = "gauss16"

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        self.require_speed(ctx)


class SweepSpec(SpeedGrid, AnalysisSpec):
    """``kind: sweep``: the instability factor over a speed grid, its tongues refined."""

    implementation: ClassVar[str] = "enginemount.analyses.sweep:SweepKind"
    kind: Literal["sweep"]
    formulations: list[str] | None = None
    speeds_hz: RangeSpec | Speeds
    series: list[SeriesSpec] = []
    refine: bool = True
    edge_tolerance_hz: Positive = 1e-3
    refine_budget: Annotated[int, Field(ge=0)] = 2000
    min_growth: Positive = 1e-3
    max_order: Annotated[int, Field(ge=1, le=1000)] = 6
    accuracy: Positive = 1e-6
    steps: Annotated[int, Field(ge=1)] | None = None
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None
    integrator: Integrator = "gauss16"

    def points(self, n_formulations: int) -> tuple[int, str]:
        return self.speed_count() * max(1, len(self.series)) * n_formulations, "speeds_hz"


class AxisSpec(Spec):
    parameter: str
    start: float
    stop: float
    num: Annotated[int, Field(ge=2, le=2000)]

    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.num)


class ChartSpec(AnalysisSpec):
    """``kind: chart``: the instability factor over two parameters."""

    implementation: ClassVar[str] = "enginemount.analyses.chart:ChartKind"
    needs_engine: ClassVar[bool] = False
    kind: Literal["chart"]
    x: AxisSpec
    y: AxisSpec
    speed_hz: Positive | None = None
    accuracy: Positive = 1e-6
    steps: Annotated[int, Field(ge=1)] | None = None
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None
    integrator: Integrator = "gauss16"

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if "speed_hz" not in (self.x.parameter, self.y.parameter):
            self.require_speed(ctx, " (neither chart axis is speed_hz)")

    def points(self, n_formulations: int) -> tuple[int, str]:
        return self.x.num * self.y.num, "x.num"


class InitialSpec(Spec):
    q: list[float] | None = None
    qdot: list[float] | None = None


class TimeHistorySpec(AnalysisSpec):
    """``kind: time_history``: the free response from an initial state."""

    implementation: ClassVar[str] = "enginemount.analyses.time_history:TimeHistoryKind"
    needs_engine: ClassVar[bool] = False
    kind: Literal["time_history"]
    speed_hz: Positive | None = None
    initial: InitialSpec = InitialSpec()
    duration_s: Positive | None = None
    periods: Annotated[int, Field(ge=1, le=100000)] | None = None
    dofs: Annotated[list[str], Field(min_length=1)] | None = None
    accuracy: Positive = 1e-8
    steps: Annotated[int, Field(ge=1)] | None = None

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        self.require_speed(ctx)
