"""The specs of the forced-response kinds: ``response`` and ``compare``."""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

from pydantic import Field, ValidationInfo, model_validator

from enginemount.errors import ProblemError
from enginemount.problem.context import SpecContext, context_of
from enginemount.problem.mount_rules import is_hysteretic
from enginemount.problem.schema import Positive, SymmetricMountsSpec
from enginemount.problem.spec_base import AnalysisSpec, RangeSpec, SpeedOrGrid, Speeds

__all__ = ["ResponseOptions", "ResponseSpec", "CompareSpec"]


class ResponseOptions(AnalysisSpec):
    """The keys of a forced response (``response``, ``compare``).

    With hysteretic mounts (a loss factor or dynamic tables) the method is harmonic
    balance: it is set when left out, and any other is refused naming the mount.
    """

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

    @model_validator(mode="before")
    @classmethod
    def _method_for_the_mounts(cls, data, info: ValidationInfo):
        ctx = context_of(info)
        if ctx is None or not isinstance(data, dict) or ctx.mounts is None:
            return data
        specs = [ctx.mounts.symmetric] if isinstance(ctx.mounts, SymmetricMountsSpec) \
            else list(ctx.mounts)
        where = ["mounts.symmetric"] if isinstance(ctx.mounts, SymmetricMountsSpec) else \
            [f"mounts[{i}]" for i in range(len(specs))]
        hyst = [w for w, m in zip(where, specs, strict=True) if is_hysteretic(m)]
        method = data.get("method", "collocation")
        if not hyst:
            if data.get("harmonics") is not None and method != "harmonic_balance":
                raise ProblemError(ctx.key("harmonics"), f"is the truncation of method: "
                                                         f"harmonic_balance, not of {method}")
            return data
        if "method" in data and method != "harmonic_balance":
            raise ProblemError(ctx.key("method"), f"{method} cannot represent the hysteretic "
                                                  f"mount {hyst[0]} (loss factor or dynamic "
                                                  f"tables); use harmonic_balance or leave "
                                                  f"method out")
        return {**data, "method": "harmonic_balance"}

    def nominal_speed(self) -> float | None:
        if self.speed_hz is None and self.speeds_hz is None:
            return None
        return self.speed_bounds()[0]

    def points(self, n_formulations: int) -> tuple[int, str]:
        return self.speed_count(), "speeds_hz"


class ResponseSpec(SpeedOrGrid, ResponseOptions):
    """``kind: response``: the forced periodic response at a speed or over a grid."""

    implementation: ClassVar[str] = "enginemount.analyses.response:ResponseKind"
    kind: Literal["response"]
    speeds_hz: RangeSpec | Speeds | None = None

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if self.speed_hz is None and self.speeds_hz is None:
            raise ProblemError(ctx.key("speed_hz"), "missing required key (or give speeds_hz "
                                                    "for a swept response)")
        if self.speed_hz is not None and self.speeds_hz is not None:
            raise ProblemError(ctx.key("speeds_hz"), "give either speed_hz (one speed) or "
                                                     "speeds_hz (a sweep), not both")


class CompareSpec(SpeedOrGrid, ResponseOptions):
    """``kind: compare``: the response of the constant-M model against the time-varying
    one."""

    implementation: ClassVar[str] = "enginemount.analyses.compare:CompareKind"
    kind: Literal["compare"]
    speeds_hz: RangeSpec | Speeds | None = None

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if self.speed_hz is None and self.speeds_hz is None:
            raise ProblemError(ctx.key("speeds_hz"), "missing required key (or give speed_hz)")
