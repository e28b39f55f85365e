"""Tolerances (the problem-level ``tolerances:``) and the specs of the kinds that use
them: ``robustness`` (a Monte Carlo over the tolerances) and ``sensitivity`` (exact
derivatives of the outputs with respect to the parameters).

A tolerance row names parameters as design variables name them, with wildcards
(``mounts[*].stiffness.*``); the rows are expanded against the plant's parameters by
:mod:`enginemount.problem.tolerances` once the plant is built. Here only the shape of a
row is checked (no numerics imported).
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

from pydantic import Field, model_validator

from enginemount.errors import ProblemError
from enginemount.problem.context import SpecContext
from enginemount.problem.mount_rules import is_hysteretic
from enginemount.problem.schema import Positive, Spec, SymmetricMountsSpec
from enginemount.problem.spec_base import AnalysisSpec, Integrator, RangeSpec, SpeedGrid, Speeds

__all__ = ["ToleranceSpec", "RobustnessSpec", "SensitivitySpec", "OUTPUTS", "DISTRIBUTIONS"]

#: The outputs of ``robustness`` and ``sensitivity`` (``analysis.outputs``):
#: ``instability_factor`` (j per speed), ``transmitted_forces`` (the RMS of the dynamic
#: total force and moment per ``response_speeds_hz``), ``modes`` (each rigid-body mode's
#: frequency and its energy fraction in its dominant DOF: the decoupling) and
#: ``static_deflection`` (every mount's deflection per load case and axis).
OUTPUTS = ("instability_factor", "transmitted_forces", "modes", "static_deflection")

#: ``uniform``: the value +- the tolerance; ``normal``: the tolerance is 3 sigma;
#: ``lognormal``: ``log`` of the value normal, ``value (1 + r)`` its 3-sigma quantile.
DISTRIBUTIONS = ("uniform", "normal", "lognormal")


class ToleranceSpec(Spec):
    """One row of ``tolerances:``."""

    parameter: str | Annotated[list[str], Field(min_length=1)]
    #: a fraction of the value (0.1 or "10 %")
    relative: Positive | None = None
    #: in the parameter's unit ("20 N/mm")
    absolute: Positive | None = None
    distribution: Literal["uniform", "normal", "lognormal"] = "uniform"
    #: rows of one group share one draw (a batch of mounts)
    group: Annotated[str, Field(min_length=1)] | None = None

    @model_validator(mode="after")
    def _one_amount(self):
        if (self.relative is None) == (self.absolute is None):
            raise ValueError("give either relative (a fraction of the value) or absolute "
                             "(in the parameter's unit), not both or neither")
        return self

    def patterns(self) -> list[str]:
        """The parameter names or patterns of the row."""
        return [self.parameter] if isinstance(self.parameter, str) else list(self.parameter)


Outputs = Annotated[list[Literal["instability_factor", "transmitted_forces", "modes",
                                 "static_deflection"]], Field(min_length=1)]


class _UncertaintySpec(SpeedGrid, AnalysisSpec):
    """What ``robustness`` and ``sensitivity`` share: the speeds, the outputs, the
    Floquet accuracy and the forced response's speeds."""

    speeds_hz: RangeSpec | Speeds
    outputs: Outputs | None = None
    response_speeds_hz: Speeds | None = None
    accuracy: Positive = 1e-6
    integrator: Integrator = "gauss16"
    orders: Annotated[int, Field(ge=1, le=100)] = 12
    intervals: Annotated[int, Field(ge=2, le=512)] = 32
    degree: Annotated[int, Field(ge=1, le=9)] = 4
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        names = self.outputs or []
        for i, name in enumerate(names):
            if name in names[:i]:
                raise ProblemError(ctx.key(f"outputs[{i}]"), f"lists {name} twice")
        if "transmitted_forces" in names and self.response_speeds_hz is None:
            raise ProblemError(ctx.key("response_speeds_hz"), "missing required key (the "
                                                              "speeds of transmitted_forces)")
        if "static_deflection" in names and not ctx.load_cases:
            raise ProblemError(ctx.key("outputs"), "static_deflection needs load_cases at "
                                                   "the top level")

    def nominal_speed(self) -> float | None:
        return self.speed_bounds()[0]

    def chosen_outputs(self, has_load_cases: bool) -> tuple[str, ...]:
        """``outputs``, or all that the problem defines: j and the modes always, the
        forces where ``response_speeds_hz`` is given, the static deflections where the
        problem has load cases."""
        if self.outputs is not None:
            return tuple(o for o in OUTPUTS if o in self.outputs)
        return tuple(o for o in OUTPUTS if o in ("instability_factor", "modes")
                     or (o == "transmitted_forces" and self.response_speeds_hz is not None)
                     or (o == "static_deflection" and has_load_cases))


class RobustnessSpec(_UncertaintySpec):
    """``kind: robustness``: a Monte Carlo over the tolerances on scrambled Sobol'
    points (:mod:`enginemount.uncertainty`)."""

    implementation: ClassVar[str] = "enginemount.analyses.robustness:RobustnessKind"
    kind: Literal["robustness"]
    samples: Annotated[int, Field(ge=2, le=10_000_000)] = 1024
    seed: Annotated[int, Field(ge=0)] = 0
    #: base samples of the Saltelli design of the Sobol' indices (0: none; default: the
    #: largest power of 2 that costs no more than the Monte Carlo itself)
    sobol_samples: Annotated[int, Field(ge=0)] | None = None
    confidence: Annotated[float, Field(gt=0, lt=1)] = 0.95

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if not ctx.tolerances:
            raise ProblemError("tolerances", "missing required key (kind: robustness draws "
                                             "the parameters from them)")
        if self.sobol_samples is not None and self.sobol_samples > self.samples:
            raise ProblemError(ctx.key("sobol_samples"), f"must be <= samples "
                                                         f"({self.samples}), got "
                                                         f"{self.sobol_samples}")

    def points(self, n_formulations: int) -> tuple[int, str]:
        return self.samples * self.speed_count(), "samples"


class SensitivitySpec(_UncertaintySpec):
    """``kind: sensitivity``: exact derivatives of the outputs at the nominal design."""

    implementation: ClassVar[str] = "enginemount.analyses.sensitivity:SensitivityKind"
    kind: Literal["sensitivity"]
    #: names or patterns (``mounts[*].stiffness.*``); default: every parameter
    parameters: Annotated[list[str], Field(min_length=1)] | None = None

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        if "transmitted_forces" not in self.chosen_outputs(bool(ctx.load_cases)):
            return
        specs = [ctx.mounts.symmetric] if isinstance(ctx.mounts, SymmetricMountsSpec) \
            else list(ctx.mounts or [])
        for i, m in enumerate(specs):
            if is_hysteretic(m):
                raise ProblemError(ctx.key("outputs"), f"the derivatives of "
                                                       f"transmitted_forces are of the "
                                                       f"collocated response of viscous "
                                                       f"mounts; mounts[{i}] is hysteretic "
                                                       f"(loss factor or dynamic tables): "
                                                       f"list the other outputs")

    def points(self, n_formulations: int) -> tuple[int, str]:
        return self.speed_count(), "speeds_hz"
