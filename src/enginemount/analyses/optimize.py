"""``kind: optimize``: the mount design with the least transmitted force that keeps every
multiplier inside ``rho_max`` over the operating speeds, verified independently of the
NLP, and an ``optimized.yaml`` to run again."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from enginemount.analyses.base import (
    AnalysisResult,
    RunContext,
    header,
)
from enginemount.analyses.design_spec import design_problem, design_problem_of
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

__all__ = ["OptimizeAnalysis", "design_problem", "check", "start_values", "start_warnings",
           "run"]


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

    def design_model(self, model):
        return model if self.model is None else self.model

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
        return self.head | {
            "success": res.success,
            "verdict": res.verdict,
            "message": res.message,
            "solver_status": res.solver_status,
            "iterations": res.iterations,
            "solver_wall_time_s": res.wall_time_s,
            "objective": self.objective,
            "objective_initial": res.objective_initial,
            "objective_final": res.objective_final,
            "objective_reduction": 1 - res.objective_final / res.objective_initial,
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
            "total_force_rms_N_initial": self.rms_before,
            "total_force_rms_N_final": self.rms_after,
            "rounds": res.rounds,
            "added_speeds_hz": list(res.added_speeds_hz),
            "integrator": res.integrator,
            "monodromy_steps_per_revolution": res.steps,
            "term_evaluations": res.evaluations,
            "lti_presolve": None if res.lti is None else _lti_fields(res),
            "local_optima": [{"design": dict(zip(res.names, map(float, d), strict=True)),
                              "objective": float(f), "solver_status": st}
                             for d, f, st in res.local_optima],
            "search": res.search,
            "better_known_designs": list(res.better_known),
            "units": {"objective": objective_unit(self.objective),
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
        change = 100 * (1 - res.objective_final / res.objective_initial)
        verified = (f"; on the {len(ver['speeds_hz'])} verification speeds: "
                    + ("" if res.j_initial_verified is None
                       else f"{np.max(res.j_initial_verified):.6f} -> ")
                    + f"{ver['max_instability_factor']:.6f}") if ver else ""
        head = {"success": "optimisation succeeded",
                "not_best_known": "optimisation verified, but NOT the best design known",
                "failed": "optimisation FAILED"}[res.verdict]
        out = [f"{head}: {res.message}",
               f"  objective {res.objective_initial:.6g} -> {res.objective_final:.6g} "
               f"{objective_unit(self.objective)} "
               f"({abs(change):.1f} % {'lower' if change >= 0 else 'higher'}), "
               f"{res.iterations} Ipopt iterations in {res.rounds} round(s), "
               f"{res.wall_time_s:.1f} s",
               f"  max |multiplier| on the {len(res.j_initial)} design speeds: "
               f"{res.j_initial.max():.6f} -> {res.j_final.max():.6f} "
               f"(rho_max {self.rho_max}){verified}"]
        if res.lti is not None:
            unit = objective_unit(self.objective)
            j = res.lti.get("max_instability_factor", float(np.max(res.lti["j_nlp"])))
            out.append(f"  LTI pre-solve ({res.lti['solver_status']}): objective "
                       f"{res.lti['objective_lti']:.6g} {unit} under the LTI model, "
                       f"{res.lti['objective']:.6g} {unit} and max |multiplier| {j:.6f} "
                       f"under the time-varying one")
        out += search_lines(res, objective_unit(self.objective))
        for d in self.design_rows():
            out.append(f"  {d['parameter']}: {d['initial']:.6g} -> {d['final']:.6g} "
                       f"{d['unit']}")
        return out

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
    speeds (:mod:`enginemount.analyses.refine`: edges, and the parametric resonances a
    grid steps over) with "unstable" meaning ``j > rho_max``; the midpoint of every
    interval found between grid speeds joins the returned speeds with its own ``j``.

    Returns a callable ``values -> (speeds_hz, j, error_estimate)`` (sorted speeds).
    """
    from enginemount.analyses.plausibility import mean_matrices, rigid_body_frequencies
    from enginemount.analyses.refine import refine_intervals
    from enginemount.design.verify import verification_speeds
    from enginemount.monodromy.driver import floquet

    dense = verification_speeds(dp)
    i_speed = model.parameters.index("speed_hz")

    def check(values):
        def at(f):
            v = np.asarray(values, dtype=float).copy()
            v[i_speed] = f
            r = floquet(model.system(v), accuracy=accuracy)
            return r.instability_factor, r.error_estimate, r.multipliers

        res = [at(f) for f in dense]
        j = np.array([r[0] for r in res])
        err = np.array([r[1] for r in res])
        if dense.size < 2:
            return dense, j, err
        v0 = np.asarray(values, dtype=float).copy()
        v0[i_speed] = float(dense[0])
        M, K = mean_matrices(model, v0)
        modes = [float(f) for f in rigid_body_frequencies(M, K) if f > 0]

        def evaluate(f):
            jf, ef, b = at(f)
            return jf, jf > dp.rho_max + ef, b

        refined = refine_intervals(evaluate, dense, j, j > dp.rho_max + err,
                                   np.array([r[2] for r in res]), modes, budget=budget,
                                   min_growth=0.0)
        extra = [0.5 * (lo + hi) for lo, hi, _ in refined.intervals
                 if not np.any((dense >= lo) & (dense <= hi))]
        if not extra:
            return dense, j, err
        more = [at(f) for f in extra]
        sp = np.r_[dense, extra]
        order = np.argsort(sp)
        return (sp[order], np.r_[j, [m[0] for m in more]][order],
                np.r_[err, [m[1] for m in more]][order])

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
                            model=final if count else None)
