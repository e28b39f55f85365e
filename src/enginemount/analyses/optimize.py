"""``kind: optimize``: the mount design with the least transmitted force that keeps every
multiplier inside ``rho_max`` over the operating speeds, verified independently of the
NLP, and an ``optimized.yaml`` to run again."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, header
from enginemount.analyses.forced import gas_fields, gas_lines
from enginemount.design.checks import (
    check_design,
    parameter_values,
    start_values,
    stiffest_static_warnings,
)
from enginemount.design.optimizer import optimize_mounts
from enginemount.design.problem import DesignProblem, objective_unit
from enginemount.design.relinearise import relinearised
from enginemount.design.spec import design_problem_of
from enginemount.design.stability_test import StabilityTest
from enginemount.design.starts import nlp_threads, starts_for
from enginemount.errors import EXIT_NOT_CONVERGED, EXIT_OK
from enginemount.execution.points import executor_for
from enginemount.preparation.model import check_mass_at, model_for
from enginemount.problem.build import Problem, parse_problem
from enginemount.problem.dump import dump_problem, parameter_unit, set_parameter, typed_like
from enginemount.problem.tolerances import expand_tolerances
from enginemount.problem.units import unit_of_parameter
from enginemount.report.tables import Table
from enginemount.uncertainty.robust_design import RobustSettings, robust_optimum

__all__ = ["OptimizeKind", "OptimizeAnalysis", "optimized_data", "run"]


@dataclass(frozen=True)
class OptimizeAnalysis(AnalysisResult):
    """Result of ``kind: optimize``.

    Attributes
    ----------
    result : OptimizationResult
    design : tuple of DesignVariable
    units : tuple of str
        Unit of each design variable.
    speeds_hz : tuple of float
        The operating speeds of the NLP.
    j_before : ndarray
        Instability factor of the initial design on the verification grid.
    rms_before, rms_after : ndarray, shape (speeds, 3)
        RMS total force [x, y, z] at each operating speed, N.
    objective : str
    rho_max : float
    optimized_yaml : str
    model : EngineModel or None
        The model the optimum was found and verified on, where it is not the run's (the
        optimum re-linearised, :mod:`enginemount.design.relinearise`).
    gas : dict
        ``{"mean_gas_torque_Nm": T}`` when the engine has gas forces.
    dynamic : dict
        With ``include_static``, the objective's dynamic part (orders > 0) at the start
        and at the optimum by the analysis path (``{"initial": ., "final": .}``); empty
        when the objective is the dynamic part itself (the default).
    """

    result: object
    design: tuple
    units: tuple
    speeds_hz: tuple
    j_before: np.ndarray
    rms_before: np.ndarray
    rms_after: np.ndarray
    objective: str
    rho_max: float
    optimized_yaml: str
    model: object = field(default=None, repr=False, compare=False)
    gas: dict = field(default_factory=dict)
    dynamic: dict = field(default_factory=dict)
    robust: object = None

    def dynamic_objective(self) -> tuple[float, float]:
        """The objective's dynamic part (orders > 0), which the design changes, at the
        start and at the optimum: the objective itself unless it includes the static
        part."""
        res = self.result
        if not self.dynamic:
            return res.objective_initial, res.objective_final
        return self.dynamic["initial"], self.dynamic["final"]

    def design_model(self, model):
        return model if self.model is None else self.model

    def result_warnings(self) -> list[str]:
        """The final design's forced responses' own warnings (a truncation short of the
        accuracy, a dynamic table exceeded): the summary's objective is theirs; and a
        robust check whose refinement between speeds ran out of points."""
        robust = [] if self.robust is None else self.robust.warnings()
        return list(self.result.response_warnings) + robust

    def design_values(self, model):
        """The model's parameter values with the optimum design set."""
        return parameter_values(model, ((v.parameters, v.weights, x) for v, x in
                                        zip(self.design, self.result.optimum, strict=True)))

    def design_rows(self) -> list[dict]:
        res = self.result
        return [{"parameter": n, "unit": u, "lower": d.lower, "upper": d.upper,
                 "initial": float(a), "final": float(b)}
                for n, u, d, a, b in zip(res.names, self.units, self.design, res.start,
                                         res.optimum, strict=True)]

    def summary(self) -> dict:
        res = self.result
        start, end = self.dynamic_objective()
        static = {"objective_dynamic_initial": start, "objective_dynamic_final": end,
                  "objective_reduction_with_static":
                      1 - res.objective_final / res.objective_initial} if self.dynamic else {}
        return self.head | self.gas | {
            "success": res.success,
            "verdict": res.verdict,
            "message": res.message,
            "solver_status": res.solver_status,
            "iterations": res.iterations,
            "solver_wall_time_s": res.wall_time_s,
            "objective": self.objective,
            "objective_includes_static": bool(self.dynamic),
            "objective_initial": res.objective_initial,
            "objective_final": res.objective_final,
            "objective_reduction": 1 - end / start,      # of the dynamic part, orders > 0
            **static,
            "rho_max": self.rho_max,
            "speeds_hz": list(self.speeds_hz),
            "design": self.design_rows(),
            "stability_margin_initial": float(self.rho_max - res.j_initial.max()),
            "stability_margin_final": float(self.rho_max - res.j_final.max()),
            "instability_factor_initial": res.j_initial,
            "instability_factor_final": res.j_final,
            "history": list(res.history),
            "history_solves": [{"solve": label, "entries": n}      # iteration 0 included
                               for label, n in res.history_solves],
            "verification": {} if res.verification is None else res.verification.summary(),
            "objective_by_speed_initial": res.objective_by_speed_initial,
            "objective_by_speed_final": res.objective_by_speed_final,
            "total_force_rms_N_initial": self.rms_before,
            "total_force_rms_N_final": self.rms_after,
            "rounds": res.rounds,
            "added_speeds_hz": list(res.added_speeds_hz),
            "integrator": res.integrator,
            "monodromy_steps_per_revolution": res.steps,
            "harmonic_balance_harmonics": res.harmonics,
            "term_evaluations": res.evaluations.summary(),
            "lti_presolve": None if res.lti is None else res.lti.summary(res.names),
            "local_optima": [o.summary(res.names) for o in res.local_optima],
            "search": None if res.search is None else res.search.summary(),
            "better_known_designs": [k.summary() for k in res.better_known],
            "robust": None if self.robust is None else self.robust.summary(),
            "units": {"objective": objective_unit(self.objective),
                      "objective_part": "orders >= 0 (the static part included)"
                      if self.dynamic else "the dynamic part, orders > 0",
                      "objective_reduction": "of the dynamic part (orders > 0), which the "
                                             "design changes",
                      "total_force_rms_N": "N, of the dynamic part (orders > 0)",
                      "objective_by_speed": objective_unit(self.objective) + " per design "
                                            "speed, unweighted (kind: response's)",
                      "speeds_hz": "Hz", "rho_max": "dimensionless"},
        }

    def tables(self) -> dict[str, Table]:
        ver = self.result.verification
        rows = [(d["parameter"], d["unit"], d["lower"], d["upper"], d["initial"], d["final"])
                for d in self.design_rows()]
        return {"design": Table(("parameter", "unit", "lower", "upper", "initial", "final"),
                                rows),
                "verification": Table(("speed_hz", "instability_factor_initial_dimless",
                                       "instability_factor_final_dimless",
                                       "error_estimate_dimless"),
                                      list(zip(np.asarray(ver.speeds_hz), self.j_before,
                                               ver.instability_factor,
                                               ver.error_estimate, strict=True)))}

    def figures(self) -> dict:
        from enginemount.report.plotting import (  # matplotlib on demand
            plot_convergence,
            plot_design_forces,
            plot_design_stability,
        )

        res, ver = self.result, self.result.verification
        unit = objective_unit(self.objective)
        return {"convergence": plot_convergence(res.history, self.title("Ipopt convergence"),
                                                unit, res.history_solves),
                "stability": plot_design_stability(
                    np.asarray(ver.speeds_hz), self.j_before, ver.instability_factor,
                    self.rho_max, self.title("stability on the verification grid")),
                "forces": plot_design_forces(self.speeds_hz, self.rms_before,
                                             self.rms_after,
                                             self.title("transmitted force before and after"))}

    def lines(self) -> list[str]:
        res, ver = self.result, self.result.verification
        unit = objective_unit(self.objective)
        start, end = self.dynamic_objective()
        change = 100 * (1 - end / start)
        verified = (f"; on the {len(ver.speeds_hz)} verification speeds: "
                    + ("" if res.j_initial_verified is None
                       else f"{np.max(res.j_initial_verified):.6f} -> ")
                    + f"{ver.max_instability_factor:.6f}") if ver is not None else ""
        lower = f"{abs(change):.1f} % {'lower' if change >= 0 else 'higher'}"
        if self.dynamic:
            what = (f"(with the static part, order 0); its dynamic part (orders > 0), "
                    f"which the design changes, {start:.6g} -> {end:.6g} {unit} ({lower})")
        else:
            what = f"(dynamic part, orders > 0; {lower})"
        head = {"success": "optimisation succeeded",
                "not_best_known": "optimisation verified, but NOT the best design known",
                "failed": "optimisation FAILED"}[res.verdict]
        out = [f"{head}: {res.message}",
               f"  objective {res.objective_initial:.6g} -> {res.objective_final:.6g} "
               f"{unit} {what}, "
               f"{res.iterations} Ipopt iterations in {res.rounds} round(s), "
               f"{res.wall_time_s:.1f} s",
               f"  max |multiplier| on the {len(res.j_initial)} design speeds: "
               f"{res.j_initial.max():.6f} -> {res.j_final.max():.6f} "
               f"(rho_max {self.rho_max}){verified}"]
        if res.lti is not None:
            lti = res.lti
            j = (float(np.max(lti.j_nlp)) if lti.max_instability_factor is None
                 else lti.max_instability_factor)
            out.append(f"  LTI pre-solve ({lti.solver_status}): objective "
                       f"{lti.objective_lti:.6g} {unit} under the LTI model, "
                       f"{lti.objective:.6g} {unit} and max |multiplier| {j:.6f} "
                       f"under the time-varying one")
        out += search_lines(res, objective_unit(self.objective))
        if self.robust is not None:
            out += self.robust.lines(unit)
        for d in self.design_rows():
            out.append(f"  {d['parameter']}: {d['initial']:.6g} -> {d['final']:.6g} "
                       f"{d['unit']}")
        return out + gas_lines(self.gas)

    def files(self) -> dict[str, str]:
        return {"optimized.yaml": self.optimized_yaml}

    @property
    def exit_code(self) -> int:
        return EXIT_OK if self.result.success else EXIT_NOT_CONVERGED


def search_lines(res, unit: str) -> list[str]:
    """What the first round searched (``starts`` other than 1), one line."""
    rec = res.search
    if rec is None:
        return []
    optima = f"{len(res.local_optima)} distinct local optima"
    if rec.starts != "auto":
        return [f"  multi-start: {rec.local_solves} local solves, {optima}"]
    parts = []
    sub = rec.subspace
    if sub is not None:          # its local optima are ranked: feasible first, best first
        best = sub.local_optima[0].objective if sub.local_optima else float("nan")
        parts.append(f"the tied sub-space first ({sub.variables} variables, every mount "
                     f"equal: {sub.sample} points screened, {sub.polished} local solves, "
                     f"best {best:.6g} {unit})")
    parts.append(f"{rec.variables} variables: {rec.sample} points screened "
                 f"({rec.feasible_in_sample} feasible), {rec.polished} local solves")
    return ["  global search (starts: auto): " + "; ".join(parts) + f"; {optima}"]


def optimized_data(problem: Problem, optimum, design) -> dict:
    """The problem's mapping with the optimum written in and each design variable
    starting there (what ``optimized.yaml`` holds)."""
    data = copy.deepcopy(problem.source)
    for var, value, d in zip(design, optimum, data["analysis"]["design"], strict=True):
        for name, w in zip(var.parameters, var.weights, strict=True):
            set_parameter(data, name, float(w * value))
        unit = unit_of_parameter(var.parameters[0])      # the start as the user typed it
        d["start"] = typed_like(d.get("start"), float(value), unit and unit[0])
    return data


def _optimized_yaml(problem: Problem, res, design) -> str:
    data = optimized_data(problem, res.optimum, design)
    head = (f"# Optimised by enginemount from problem {problem.view_name!r}: {res.message}\n"
            f"# Re-run with: enginemount run optimized.yaml\n")
    data["name"] = f"{problem.view_name}-optimized"     # one per analysis of a study
    return dump_problem(data, head)


def run(problem: Problem, model, context: RunContext) -> OptimizeAnalysis:
    """Ipopt on the design problem, then the independent verification, with the
    stability test refined between the dense speeds
    (:class:`~enginemount.design.stability_test.StabilityTest`), the optimum
    re-linearised where the model depends on it (:mod:`enginemount.design.relinearise`:
    the model of ``optimized.yaml``). With ``starts`` other than 1 the first round's
    local solves run on the run's executor (:mod:`enginemount.design.starts`):
    ``context.executor``, else local processes (``workers``, default all cores) or the
    Dask ``scheduler``, made for this run. With ``robust`` the verified optimum is taken
    on by the exchange loop over the tolerances (:mod:`enginemount.uncertainty.
    robust_design`), its Monte Carlos on the same kind of executor."""
    spec = problem.analysis
    dp = design_problem_of(problem, model)
    threads = nlp_threads(context, spec, dp.starts)
    with starts_for(context, spec, model, dp.starts) as solve_starts:
        def solve(m, p):
            return optimize_mounts(m, p, accuracy=spec.accuracy,
                                   stability=StabilityTest(m, p, spec.accuracy),
                                   solve_starts=solve_starts, threads=threads)

        def model_at(optimum):
            return model_for(parse_problem(optimized_data(problem, optimum, dp.design)))

        res, final, count = relinearised(problem, model, solve(model, dp), dp, solve,
                                         model_at)
    record = None
    if spec.robust is not None:          # after the first round's workers are shut down
        res, record = _robust(problem, final, dp, res, context, threads)
    pv = model.parameters
    return OptimizeAnalysis(header(problem, final), res, dp.design,
                            tuple(pv.unit(d.parameters[0]) for d in dp.design), dp.speeds_hz,
                            res.j_initial_verified, res.total_force_rms_initial,
                            res.total_force_rms_final, spec.objective, spec.rho_max,
                            _optimized_yaml(problem, res, dp.design),
                            model=final if count else None, gas=gas_fields(model),
                            dynamic=_dynamic_part(res, dp), robust=record)


def _robust(problem: Problem, model, dp, res, context: RunContext, threads: int):
    """:func:`~enginemount.uncertainty.robust_design.robust_optimum` from the verified
    optimum ``res``, its Monte Carlos on the run's executor (``context.executor``, else
    the spec's or the command line's workers or Dask scheduler, made for them)."""
    spec = problem.analysis
    ctx = context.defaulted(spec)
    own = ctx.executor is None
    ex = executor_for(ctx.workers, ctx.scheduler) if own else ctx.executor
    tolerances = robust_tolerances(problem)
    try:
        res, record = robust_optimum(model, dp, RobustSettings.of(spec.robust), tolerances,
                                     res, StabilityTest(model, dp, spec.accuracy),
                                     threads=threads, executor=ex, context=ctx)
        # the tolerances as typed (the one rule of kind: robustness and sensitivity)
        return res, replace(record, units=tuple(parameter_unit(problem.source, t.parameter)
                                                for t in tolerances))
    finally:
        if own:
            ex.shutdown()


def robust_tolerances(problem: Problem) -> tuple:
    """The tolerances of ``analysis.robust``: its own rows (expanded against the plant,
    errors naming ``analysis.robust.tolerances``), else the top-level ones."""
    rows = problem.analysis.robust.tolerances
    if rows is None:
        return problem.tolerances
    return expand_tolerances(rows, problem.plant, problem.source,
                             prefix="analysis.robust.tolerances")


def _dynamic_part(res, dp: DesignProblem) -> dict:
    """With ``include_static``, the objective's dynamic part (orders > 0) at the start
    design and at the optimum, from the same ``kind: response`` responses as
    ``objective_initial`` and ``objective_final`` (so that their difference is the static
    part; :mod:`enginemount.design.verdict`); ``{}`` otherwise, or without a
    verification."""
    ver = res.verification
    if not dp.include_static or ver is None or ver.objective_dynamic_initial is None:
        return {}
    return {"initial": ver.objective_dynamic_initial, "final": ver.objective_dynamic_final}


class OptimizeKind(Kind):
    """``kind: optimize``: the checks of :mod:`enginemount.design.checks` and the mass
    matrix at the lowest and highest operating speed, the start design and its warnings
    (:func:`~enginemount.design.checks.start_values`,
    :func:`~enginemount.design.checks.stiffest_static_warnings`), and :func:`run`."""

    def check(self, problem: Problem, model) -> list[str]:
        check_design(problem, model)
        if problem.analysis.robust is not None:
            robust_tolerances(problem)            # exit 2 naming the key, before any solve
        check_mass_at(model, problem.analysis.speed_bounds())
        return []

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)

    def start_values(self, problem: Problem, model):
        return start_values(problem, model)

    def start_warnings(self, problem: Problem, model) -> list[str]:
        return stiffest_static_warnings(problem, model)
