"""The specs of the kinds without a speed grid of their own: ``modes`` and ``static``."""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

from pydantic import Field

from enginemount.errors import ProblemError
from enginemount.problem.context import SpecContext
from enginemount.problem.schema import Positive
from enginemount.problem.spec_base import AnalysisSpec, LoadCaseSpec

__all__ = ["ModesSpec", "StaticSpec"]


class ModesSpec(AnalysisSpec):
    """``kind: modes``: the rigid-body modes of the time-averaged system."""

    implementation: ClassVar[str] = "enginemount.analyses.modes:ModesKind"
    kind: Literal["modes"]
    speed_hz: Positive | None = None
    gyroscopic: bool = False

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if self.gyroscopic:
            self.require_speed(ctx, " (gyroscopic modes are at a speed)")


class StaticSpec(AnalysisSpec):
    """``kind: static``: the static equilibrium of load cases."""

    implementation: ClassVar[str] = "enginemount.analyses.static:StaticKind"
    kind: Literal["static"]
    load_cases: Annotated[list[LoadCaseSpec], Field(min_length=1)] | None = None

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if self.load_cases is None:
            if not ctx.load_cases:
                raise ProblemError(ctx.key("load_cases"), "missing required key (or give "
                                                          "load_cases at the top level)")
            return
        names = [c.name for c in self.load_cases]
        for i, name in enumerate(names):
            if name in names[:i]:
                raise ProblemError(ctx.key(f"load_cases[{i}].name"), f"{name!r} is given "
                                                                     f"twice")
