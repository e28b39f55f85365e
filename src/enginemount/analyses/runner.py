"""The one loop every run goes through: build the model once, check, warn, run the kind."""

from __future__ import annotations

from dataclasses import replace

from enginemount.analyses import analysis
from enginemount.analyses.base import AnalysisResult, RunContext
from enginemount.preparation.model import model_for
from enginemount.preparation.mount_checks import mount_result_warnings, mount_summary
from enginemount.preparation.plausibility import warnings_for
from enginemount.problem.build import Problem

__all__ = ["checked_model", "check_problem", "run_problem"]


def _start_values(problem: Problem, model):
    """The parameter values the run starts from where its kind has its own (the start
    design of an optimisation), else None (the problem's own values)."""
    return analysis(problem.kind).start_values(problem, model)


def _start_warnings(problem: Problem, model) -> list[str]:
    """The plausibility warnings of the start (its own values or its kind's start
    design)."""
    return warnings_for(problem, model, _start_values(problem, model))


def _kind_warnings(problem: Problem, model) -> list[str]:
    """The kind's own warnings about the problem before it runs, where it has some
    (``start_warnings``: an optimisation's infeasible-looking static limits)."""
    return analysis(problem.kind).start_warnings(problem, model)


def checked_model(problem: Problem, model=None) -> tuple[object, list[str]]:
    """Build the model (unless given) and run the kind's checks; raises on the first
    mistake found. Returns the model and the kind's own lines for ``enginemount check``.
    (The plausibility warnings are not made here: a run makes them once, with its
    result.)"""
    model = model_for(problem) if model is None else model
    return model, list(analysis(problem.kind).check(problem, model))


def check_problem(problem: Problem, model=None) -> tuple[object, list[str]]:
    """:func:`checked_model` and the plausibility warnings, without running the
    analysis. Returns the model and the lines that ``enginemount check`` prints."""
    model, extra = checked_model(problem, model)
    label = problem.name if problem.analysis_name is None else \
        f"{problem.name}/{problem.analysis_name}"
    lines = [f"ok: {label} ({problem.kind}, formulation {problem.formulation}, "
             f"{len(model.parameters)} parameters, {len(model.dof_names)} DOF)"]
    lines += [f"warning: {w}" for w in _start_warnings(problem, model)
              + _kind_warnings(problem, model)]
    return model, lines + extra


def run_problem(problem: Problem, context: RunContext | None = None,
                model=None) -> AnalysisResult:
    """Run the analysis a problem asks for; the model is built once.

    With ``model`` given, the problem is taken as checked (:func:`checked_model`);
    otherwise it is checked first. The plausibility warnings are in the result's
    summary (``warnings``); where the result is about another design than the file's
    (an optimum, :meth:`AnalysisResult.design_values`), of that design, with the
    start's that differ marked ``at the start design``.
    """
    if model is None:
        model, _ = checked_model(problem)
    found = _start_warnings(problem, model)
    ahead = _kind_warnings(problem, model)
    result = analysis(problem.kind).run(problem, model, context or RunContext())
    at = result.design_model(model)
    values = result.design_values(at)
    if values is not None:
        # the result's design (an optimum, on its own model where the run made one):
        # its warnings, and the start's that differ named as such
        at_result = warnings_for(problem, at, values, found=True)
        found = at_result + [f"at the start design: {w}" for w in found
                             if w not in at_result]
    # the kind's warnings about the problem stand as they are, unless the run proved
    # them wrong (limits that looked infeasible and were met)
    found += [w for w in ahead if result.exit_code != 0]
    found += [w for w in result.result_warnings() if w not in found]
    found += [w for w in mount_result_warnings(problem, at, result) if w not in found]
    return replace(result, head=result.head | {"warnings": found}
                   | mount_summary(problem, at, values))
