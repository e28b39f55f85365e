"""The one loop every run goes through: build the model once, check, run the kind."""

from __future__ import annotations

from enginemount.analyses import analysis
from enginemount.analyses.base import AnalysisResult, RunContext, model_for
from enginemount.problem.build import Problem

__all__ = ["check_problem", "run_problem"]


def check_problem(problem: Problem, model=None) -> tuple[object, list[str]]:
    """Build the model (unless given) and run the kind's checks without running the
    analysis; raises on the first problem found. Returns the model and the lines that
    ``enginemount check`` prints."""
    model = model_for(problem) if model is None else model
    extra = analysis(problem.kind).check(problem, model)
    lines = [f"ok: {problem.name} ({problem.kind}, formulation {problem.formulation}, "
             f"{len(model.parameters)} parameters, {len(model.dof_names)} DOF)"]
    return model, lines + list(extra)


def run_problem(problem: Problem, context: RunContext | None = None,
                model=None) -> AnalysisResult:
    """Check and run the analysis a problem asks for; the model is built once."""
    model, _ = check_problem(problem, model)
    return analysis(problem.kind).run(problem, model, context or RunContext())
