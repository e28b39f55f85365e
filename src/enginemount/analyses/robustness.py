"""``kind: robustness``: a Monte Carlo over the problem's tolerances.

The samples are scrambled Sobol' points (:mod:`enginemount.uncertainty.sampling`), each
a parameter vector analysed at every speed (the instability factor), and for its modes,
its static deflections and its transmitted forces (:mod:`enginemount.uncertainty.
outputs`), on the run's executor with a progress bar and checkpoints
(:mod:`enginemount.uncertainty.montecarlo`). The summary gives the probability that some
speed is unstable with its confidence interval, where (per speed), the quantiles of every
output, and the first-order and total Sobol' indices that rank the inputs (SALib). The
result class is :class:`~enginemount.analyses.robust_result.RobustnessResult`.
"""

from __future__ import annotations

from enginemount.analyses.base import Kind, RunContext, header
from enginemount.analyses.robust_result import RobustnessResult
from enginemount.errors import ProblemError
from enginemount.models.gas import mean_gas_torque
from enginemount.preparation.model import check_mass_at
from enginemount.problem.build import Problem
from enginemount.problem.dump import parameter_unit
from enginemount.response.forced import default_method
from enginemount.response.static import load_case
from enginemount.uncertainty.montecarlo import monte_carlo
from enginemount.uncertainty.outputs import (
    SampleTask,
    compute_samples,
    mode_names,
    mode_reference,
)
from enginemount.uncertainty.sampling import sample_design, sobol_base
from enginemount.uncertainty.scalars import Layout, ranked
from enginemount.uncertainty.statistics import sobol_indices

__all__ = ["RobustnessKind", "sample_task", "layout_of", "check_tolerances", "run"]


def check_tolerances(problem: Problem, model) -> None:
    """Every tolerance names a parameter of the model (the plant's names, checked when
    the problem was read, are the model's)."""
    for t in problem.tolerances:
        try:
            model.parameters.index(t.parameter)
        except ProblemError as exc:
            raise ProblemError(f"{t.where}.parameter", exc.message) from None


def check_work(problem: Problem, model) -> None:
    """The whole run within ``limits.max_points``: the Monte Carlo's samples and the
    Saltelli rows of its Sobol' indices (``N_s (D + 1)`` for ``D`` independent draws),
    each at every speed. The problem's own check counts the samples alone, before the
    tolerances are expanded into ``D``."""
    spec = problem.analysis
    D = sample_design(model, problem.tolerances).dimension
    n_s = sobol_base(spec.samples, D, spec.sobol_samples)
    rows = spec.samples + n_s * (D + 1)
    n = rows * spec.speed_count()
    if n > problem.limits.max_points:
        key = "samples" if spec.sobol_samples is None else "sobol_samples"
        raise ProblemError(f"{problem.where}.{key}",
                           f"asks for {n} points ({spec.samples} samples and "
                           f"{n_s * (D + 1)} rows of the Sobol' indices, each at "
                           f"{spec.speed_count()} speeds), over the limit of "
                           f"{problem.limits.max_points} (limits.max_points); use fewer "
                           f"samples or speeds, sobol_samples: 0, or raise "
                           f"limits.max_points")


def sample_task(problem: Problem, model) -> SampleTask:
    """What every sample computes: the spec's outputs (all that the problem defines by
    default), the modes tracked to the nominal ones, the problem-level load cases, the
    forced response of ``kind: response`` (its method for the mounts)."""
    spec = problem.analysis
    outputs = spec.chosen_outputs(bool(problem.load_cases))
    values = model.values()
    _, shapes, dominant = mode_reference(model, values)
    cases = ()
    if "static_deflection" in outputs:
        torque = mean_gas_torque(problem.plant)
        cases = tuple(load_case(c, torque) for c in problem.load_cases)
    mounts = model.parameters.describe(values).mount_list()
    method = default_method(mounts)
    options = {"intervals": spec.intervals, "degree": spec.degree} \
        if method == "collocation" else {}
    response = (("method", method), ("orders", spec.orders),
                ("revolutions", problem.revolutions), *options.items())
    return SampleTask(outputs, tuple(float(f) for f in spec.speeds()), spec.accuracy,
                      spec.integrator, cases, shapes, dominant,
                      tuple(spec.response_speeds_hz or ()), response)


def layout_of(model, task: SampleTask) -> Layout:
    """The names of the arrays' axes (modes by their nominal dominant DOF)."""
    mounts = len(model.parameters.template.mount_list())
    return Layout(task.speeds_hz, mode_names(model.dof_names, task.dominant),
                  tuple(c.name for c in task.load_cases), mounts, task.response_speeds_hz)


def run(problem: Problem, model, context: RunContext) -> RobustnessResult:
    """The Monte Carlo of ``analysis.samples`` draws and its statistics."""
    spec = problem.analysis
    context = context.defaulted(spec)
    design = sample_design(model, problem.tolerances)
    task = sample_task(problem, model)
    layout = layout_of(model, task)
    nominal = compute_samples(model, model.values()[None, :], task)
    mc = monte_carlo(model, design, spec.samples, spec.seed, spec.sobol_samples, task,
                     context)
    sobol = []
    if mc.sobol_samples:
        a = {s.label: v for s, v in ranked({k: v[:mc.sobol_samples]
                                            for k, v in mc.outputs.items()}, layout)}
        for scalar, extra in ranked(mc.extra, layout):
            found = sobol_indices(scalar.label, design.inputs, a[scalar.label], extra,
                                  spec.seed, spec.confidence)
            if found is not None:
                sobol.append(found)
    head = header(problem, model) | {"accuracy_requested": spec.accuracy,
                                     "integrator": spec.integrator}
    units = tuple(parameter_unit(problem.source, t.parameter) for t in design.tolerances)
    return RobustnessResult(head, layout, design.tolerances, design.inputs,
                            mc.values[:, design.index], mc.outputs, nominal, tuple(sobol),
                            spec.samples, spec.seed, mc.sobol_samples, spec.confidence, units)


class RobustnessKind(Kind):
    """``kind: robustness``."""

    def check(self, problem: Problem, model) -> list[str]:
        check_tolerances(problem, model)
        check_work(problem, model)
        check_mass_at(model, problem.analysis.speed_bounds())
        return []

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)

