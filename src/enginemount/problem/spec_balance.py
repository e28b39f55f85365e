"""The spec of ``kind: balance``: the engine's free forces and moments on rigid supports,
by engine order, at one speed or over a grid."""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

from pydantic import Field

from enginemount.errors import ProblemError
from enginemount.problem.context import SpecContext
from enginemount.problem.schema import Positive
from enginemount.problem.spec_base import AnalysisSpec, RangeSpec, SpeedOrGrid, Speeds

__all__ = ["BalanceSpec"]


class BalanceSpec(SpeedOrGrid, AnalysisSpec):
    """``kind: balance``: free forces and moments by order (``docs/problem-format.md``).

    ``orders`` is the highest engine order reported (the orders are ``1/r, 2/r, ...,
    orders`` with ``r`` the revolutions of the cycle); ``samples`` the samples of the
    forcing per revolution (the error estimate repeats with half as many).
    """

    implementation: ClassVar[str] = "enginemount.analyses.balance:BalanceKind"
    kind: Literal["balance"]
    speed_hz: Positive | None = None
    speeds_hz: RangeSpec | Speeds | None = None
    orders: Annotated[int, Field(ge=1, le=100)] = 12
    samples: Annotated[int, Field(ge=64, le=65536)] = 1024

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if self.speed_hz is None and self.speeds_hz is None:
            raise ProblemError(ctx.key("speed_hz"), "missing required key (or give speeds_hz "
                                                    "for the free forces over a speed range)")
        if self.speed_hz is not None and self.speeds_hz is not None:
            raise ProblemError(ctx.key("speeds_hz"), "give either speed_hz (one speed) or "
                                                     "speeds_hz (a grid), not both")
        if self.samples <= 4 * self.orders:
            raise ProblemError(ctx.key("samples"), f"must be more than 4 times the highest "
                                                   f"order ({self.orders}): the error "
                                                   f"estimate samples half as many per "
                                                   f"revolution, got {self.samples}")

    def nominal_speed(self) -> float | None:
        if self.speed_hz is None and self.speeds_hz is None:
            return None
        return self.speed_bounds()[0]

    def points(self, n_formulations: int) -> tuple[int, str]:
        return 0, ""        # no Floquet point: the forcing alone
