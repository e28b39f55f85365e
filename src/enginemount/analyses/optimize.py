"""``kind: optimize``: the mount design with the least transmitted force that keeps every
multiplier inside ``rho_max`` over the operating speeds, verified independently of the
NLP, and an ``optimized.yaml`` to run again."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from enginemount.analyses.base import (
    AnalysisResult,
    Kind,
    RunContext,
    header,
)
from enginemount.analyses.design_spec import design_problem, design_problem_of
from enginemount.analyses.forced import gas_fields, gas_lines
from enginemount.analyses.optimize_check import (
    check,
    parameter_values,
    start_values,
)
from enginemount.analyses.optimize_check import stiffest_static_warnings as start_warnings
from enginemount.analyses.relinearise import optimized_data, relinearised
from enginemount.analyses.starts import nlp_threads, starts_for
from enginemount.design.optimizer import optimize_mounts
from enginemount.design.problem import DesignProblem, objective_unit
from enginemount.errors import EXIT_NOT_CONVERGED, EXIT_OK
from enginemount.problem.build import Problem
from enginemount.problem.dump import dump_problem
from enginemount.report.tables import Table

__all__ = ["OptimizeKind", "OptimizeAnalysis", "design_problem", "check", "start_values",
           "start_warnings", "run"]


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
        optimum re-linearised, :mod:`enginemount.analyses.relinearise`).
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
        accuracy, a dynamic table exceeded): the summary's objective is theirs."""
        return list(self.result.response_warnings)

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
            "verification": res.verification,
            "objective_by_speed_initial": res.objective_by_speed_initial,
            "objective_by_speed_final": res.objective_by_speed_final,
            "total_force_rms_N_initial": self.rms_before,
            "total_force_rms_N_final": self.rms_after,
            "rounds": res.rounds,
            "added_speeds_hz": list(res.added_speeds_hz),
            "integrator": res.integrator,
            "monodromy_steps_per_revolution": res.steps,
            "harmonic_balance_harmonics": res.harmonics,
            "term_evaluations": res.evaluations,
            "lti_presolve": None if res.lti is None else _lti_fields(res),
            "local_optima": [{"design": dict(zip(res.names, map(float, d), strict=True)),
                              "objective": float(f), "solver_status": st}
                             for d, f, st in res.local_optima],
            "search": res.search,
            "better_known_designs": list(res.better_known),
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
                                      list(zip(np.asarray(ver["speeds_hz"]), self.j_before,
                                               ver["instability_factor"],
                                               ver["error_estimate"], strict=True)))}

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
                    np.asarray(ver["speeds_hz"]), self.j_before, ver["instability_factor"],
                    self.rho_max, self.title("stability on the verification grid")),
                "forces": plot_design_forces(self.speeds_hz, self.rms_before,
                                             self.rms_after,
                                             self.title("transmitted force before and after"))}

    def lines(self) -> list[str]:
        res, ver = self.result, self.result.verification
        unit = objective_unit(self.objective)
        start, end = self.dynamic_objective()
        change = 100 * (1 - end / start)
        verified = (f"; on the {len(ver['speeds_hz'])} verification speeds: "
                    + ("" if res.j_initial_verified is None
                       else f"{np.max(res.j_initial_verified):.6f} -> ")
                    + f"{ver['max_instability_factor']:.6f}") if ver else ""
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
            j = res.lti.get("max_instability_factor", float(np.max(res.lti["j_nlp"])))
            out.append(f"  LTI pre-solve ({res.lti['solver_status']}): objective "
                       f"{res.lti['objective_lti']:.6g} {unit} under the LTI model, "
                       f"{res.lti['objective']:.6g} {unit} and max |multiplier| {j:.6f} "
                       f"under the time-varying one")
        out += search_lines(res, objective_unit(self.objective))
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
    if not rec:
        return []
    optima = f"{len(res.local_optima)} distinct local optima"
    if rec["starts"] != "auto":
        return [f"  multi-start: {rec['local_solves']} local solves, {optima}"]
    parts = []
    sub = rec.get("subspace")
    if sub:                  # its local optima are ranked: feasible first, best first
        best = sub["local_optima"][0]["objective"] if sub["local_optima"] else float("nan")
        parts.append(f"the tied sub-space first ({sub['variables']} variables, every mount "
                     f"equal: {sub['sample']} points screened, {sub['polished']} local solves, "
                     f"best {best:.6g} {unit})")
    parts.append(f"{rec['variables']} variables: {rec['sample']} points screened "
                 f"({rec['feasible_in_sample']} feasible), {rec['polished']} local solves")
    return ["  global search (starts: auto): " + "; ".join(parts) + f"; {optima}"]


def _lti_fields(res) -> dict:
    lti = res.lti
    out = {"design": dict(zip(res.names, map(float, lti["design"]), strict=True)),
           "solver_status": lti["solver_status"], "iterations": lti["iterations"],
           "objective_lti_model": float(lti["objective_lti"]),
           "objective_time_varying_model": float(lti["objective"]),
           "instability_factor_time_varying_nlp": lti["j_nlp"]}
    if "max_instability_factor" in lti:
        out["max_instability_factor_time_varying_verified"] = lti["max_instability_factor"]
    return out


def _optimized_yaml(problem: Problem, res, design) -> str:
    data = optimized_data(problem, res.optimum, design)
    head = (f"# Optimised by enginemount from problem {problem.name!r}: {res.message}\n"
            f"# Re-run with: enginemount run optimized.yaml\n")
    data["name"] = f"{problem.name}-optimized"
    return dump_problem(data, head)


def stability_check(model, dp: DesignProblem, accuracy: float, budget: int = 200):
    """The outer loop's and the verification's stability test of a design: the adaptive
    Floquet engine on the 4x denser grid, then the sweep's refinement between those
    speeds (:mod:`enginemount.stability.refine`: edges, and the parametric resonances a
    grid steps over) with "unstable" meaning ``j > rho_max``; the midpoint of every
    interval found between grid speeds joins the returned speeds with its own ``j``.

    Returns a callable ``values -> (speeds_hz, j, error_estimate)`` (sorted speeds).
    """
    from enginemount.design.verify import verification_speeds
    from enginemount.models.averaged import mean_matrices, natural_frequencies
    from enginemount.monodromy.driver import floquet_many
    from enginemount.stability.refine import refine_intervals

    dense = verification_speeds(dp)

    def check(values):
        def at(speeds):
            vs = []
            for f in speeds:
                v = model.parameters.at(values, "speed_hz", f)
                vs.append(v)
            return floquet_many([model.system(v) for v in vs], accuracy,
                                keep_monodromy=False)

        res = at(dense)
        j = np.array([r.instability_factor for r in res])
        err = np.array([r.error_estimate for r in res])
        if dense.size < 2:
            return dense, j, err
        v0 = model.parameters.at(values, "speed_hz", float(dense[0]))
        M, K = mean_matrices(model, v0)
        modes = [float(f) for f in natural_frequencies(M, K) if f > 0]
        refined = refine_intervals(at, dense, [r.multipliers for r in res], err, modes,
                                   threshold=dp.rho_max, budget=budget, min_growth=0.0)
        extra = [0.5 * (lo + hi) for lo, hi, _ in refined.intervals
                 if not np.any((dense >= lo) & (dense <= hi))]
        if not extra:
            return dense, j, err
        more = at(extra)
        sp = np.r_[dense, extra]
        order = np.argsort(sp)
        return (sp[order], np.r_[j, [m.instability_factor for m in more]][order],
                np.r_[err, [m.error_estimate for m in more]][order])

    return check


def run(problem: Problem, model, context: RunContext) -> OptimizeAnalysis:
    """Ipopt on the design problem, then the independent verification. With
    ``starts > 1`` the first round's local solves run on the run's executor
    (:mod:`enginemount.analyses.starts`): ``context.executor``, else local processes
    (``workers``, default all cores) or the Dask ``scheduler``, made for this run."""
    spec = problem.analysis
    dp = design_problem_of(problem, model)
    threads = nlp_threads(context, spec, dp.starts)
    with starts_for(context, spec, model, dp.starts) as solve_starts:
        def solve(m, p):
            return optimize_mounts(m, p, accuracy=spec.accuracy,
                                   stability_check=stability_check(m, p, spec.accuracy),
                                   solve_starts=solve_starts, threads=threads)

        res, final, count = relinearised(problem, model, solve(model, dp), dp, solve)
    pv = model.parameters
    return OptimizeAnalysis(header(problem, final), res, dp.design,
                            tuple(pv.unit(d.parameters[0]) for d in dp.design), dp.speeds_hz,
                            res.j_initial_verified, res.total_force_rms_initial,
                            res.total_force_rms_final, spec.objective, spec.rho_max,
                            _optimized_yaml(problem, res, dp.design),
                            model=final if count else None, gas=gas_fields(model),
                            dynamic=_dynamic_part(res, dp))


def _dynamic_part(res, dp: DesignProblem) -> dict:
    """With ``include_static``, the objective's dynamic part (orders > 0) at the start
    design and at the optimum, from the same ``kind: response`` responses as
    ``objective_initial`` and ``objective_final`` (so that their difference is the static
    part; :mod:`enginemount.design.verdict`); ``{}`` otherwise, or without a
    verification."""
    ver = res.verification or {}
    if not dp.include_static or "objective_dynamic_initial" not in ver:
        return {}
    return {"initial": ver["objective_dynamic_initial"],
            "final": ver["objective_dynamic_final"]}


class OptimizeKind(Kind):
    """``kind: optimize``: the checks, start design and start warnings of
    :mod:`enginemount.analyses.optimize_check`, and :func:`run`."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)

    def start_values(self, problem: Problem, model):
        return start_values(problem, model)

    def start_warnings(self, problem: Problem, model) -> list[str]:
        return start_warnings(problem, model)
