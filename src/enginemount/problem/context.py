"""What an analysis spec is checked against: the rest of the problem file.

An analysis spec (:mod:`enginemount.problem.analysis`) is validated twice: on its own
keys first (types, ranges, unknown keys), then, once the engine and the mounts are
valid, with a :class:`SpecContext` as pydantic's validation context, so that each kind's
own ``model_validator`` checks what involves the plant (a design parameter's mount, an
order against the engine cycle, a speed the kind needs). :func:`~enginemount.problem.
build.parse_problem` has no branch on the kind. The checks shared by several kinds are
here.
"""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import ValidationInfo

from enginemount.errors import ProblemError

__all__ = ["SpecContext", "context_of", "REVOLUTIONS", "check_order", "check_paper_layout"]

#: Crank revolutions of an engine cycle.
REVOLUTIONS = {"two_stroke": 1, "four_stroke": 2}


@dataclass(frozen=True)
class SpecContext:
    """The parts of a problem an analysis spec is checked against.

    Attributes
    ----------
    engine : EngineSpec or None
        The validated engine; None for the SDOF equation (``sdof:``).
    mounts : SymmetricMountsSpec or list of MountSpec, or None
    load_cases : tuple of LoadCaseSpec
        The problem-level ``load_cases``.
    formulation : str
        The problem's formulation.
    where : str
        Key path of the analysis in the file (``analysis``), for the messages.
    source : dict or None
        The problem mapping as read (before the units were converted), so that a
        message can give a number in the unit the user typed.
    tolerances : tuple of ToleranceSpec
        The problem-level ``tolerances`` (their rows as written, not yet expanded).
    """

    engine: object | None
    mounts: object | None
    load_cases: tuple = ()
    formulation: str = "consistent"
    where: str = "analysis"
    source: dict | None = None
    tolerances: tuple = ()

    @property
    def cycle(self) -> str:
        """The engine cycle (``two_stroke`` for the SDOF equation)."""
        return "two_stroke" if self.engine is None else self.engine.cycle

    def key(self, name: str) -> str:
        """The path of the analysis key ``name`` (``analysis.speeds_hz``)."""
        return f"{self.where}.{name}" if name else self.where


def context_of(info: ValidationInfo) -> SpecContext | None:
    """The :class:`SpecContext` of a validation, or None (the spec validated alone)."""
    ctx = info.context
    return ctx if isinstance(ctx, SpecContext) else None


def check_order(order: float, cycle: str, where: str) -> None:
    """An engine order must repeat over the cycle: a multiple of 1 per revolution for a
    two-stroke cycle, of 0.5 for a four-stroke one (two revolutions)."""
    per = REVOLUTIONS[cycle]
    if abs(order * per - round(order * per)) > 1e-9 * max(1.0, order):
        step = "a whole number" if per == 1 else "a multiple of 0.5"
        hint = "" if per == 2 else " (half orders need engine.cycle: four_stroke)"
        raise ProblemError(where, f"must be {step} for a {cycle.replace('_', '-')} cycle, "
                                  f"got {order:g}{hint}")


def check_paper_layout(engine) -> None:
    """The paper's closed forms cover vertical cylinders with lumped con-rods only."""
    for i, c in enumerate(engine.cylinders):
        if c.bank_deg != 0:
            raise ProblemError(f"engine.cylinders[{i}].bank_deg", "formulation paper has "
                                                                  "vertical cylinders only; "
                                                                  "use formulation: "
                                                                  "consistent")
        if c.counterweight is not None:
            raise ProblemError(f"engine.cylinders[{i}].counterweight", "formulation paper has "
                                                                       "no counterweights; "
                                                                       "use formulation: "
                                                                       "consistent")
        if c.conrod_mass != 0:
            raise ProblemError(f"engine.cylinders[{i}].conrod_mass", "formulation paper lumps "
                               "the con-rod into piston_mass and the crankshaft (set 0), or "
                               "use formulation: consistent")
    if engine.rotors:
        raise ProblemError("engine.rotors", "formulation paper has no further rotors; use "
                                            "formulation: consistent")
