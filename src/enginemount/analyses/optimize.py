"""``kind: optimize``: the mount design with the least transmitted force that keeps every
multiplier inside ``rho_max`` over the operating speeds, verified independently of the
NLP, and an ``optimized.yaml`` to run again."""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import (
    AnalysisResult,
    RunContext,
    check_mass_at,
    header,
)
from enginemount.analyses.points import check_overrides
from enginemount.design.optimizer import DesignProblem, DesignVariable, optimize_mounts
from enginemount.errors import EXIT_NOT_CONVERGED, EXIT_OK, ProblemError
from enginemount.problem.build import Problem
from enginemount.problem.dump import dump_problem, set_parameter
from enginemount.report.tables import Table

__all__ = ["OptimizeAnalysis", "design_problem", "check", "run"]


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
            "verification": res.verification,
            "total_force_rms_N_initial": self.rms_before,
            "total_force_rms_N_final": self.rms_after,
            "units": {"objective": "N^2" if self.objective == "total_mean_square" else "N",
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
        unit = "N^2" if self.objective == "total_mean_square" else "N"
        return {"convergence": plot_convergence(res.history, self.title("Ipopt convergence"),
                                                unit),
                "stability": plot_design_stability(
                    np.asarray(ver["speeds_hz"]), self.j_before, ver["instability_factor"],
                    self.rho_max, self.title("stability on the verification grid")),
                "forces": plot_design_forces(self.speeds_hz, self.rms_before,
                                             self.rms_after,
                                             self.title("transmitted force before and after"))}

    def lines(self) -> list[str]:
        res, ver = self.result, self.result.verification
        out = [f"optimisation {'succeeded' if res.success else 'FAILED'}: {res.message}",
               f"  objective {res.objective_initial:.6g} -> {res.objective_final:.6g} "
               f"({100 * (1 - res.objective_final / res.objective_initial):.1f} % lower), "
               f"{res.iterations} Ipopt iterations, {res.wall_time_s:.1f} s",
               f"  max |multiplier|: {res.j_initial.max():.6f} -> {res.j_final.max():.6f} "
               f"(rho_max {self.rho_max}); verified on {len(ver['speeds_hz'])} speeds: "
               f"{ver['max_instability_factor']:.6f}"]
        for d in self.design_rows():
            out.append(f"  {d['parameter']}: {d['initial']:.6g} -> {d['final']:.6g} "
                       f"{d['unit']}")
        return out

    def files(self) -> dict[str, str]:
        return {"optimized.yaml": self.optimized_yaml}

    @property
    def exit_code(self) -> int:
        return EXIT_OK if self.result.success else EXIT_NOT_CONVERGED


def design_problem(spec) -> DesignProblem:
    """The :class:`DesignProblem` an ``analysis: {kind: optimize}`` spec describes."""
    design = tuple(DesignVariable(d.parameter, d.lower, d.upper, d.start) for d in spec.design)
    return DesignProblem(design, tuple(float(f) for f in spec.speeds()),
                         None if spec.weights is None else tuple(spec.weights), spec.objective,
                         spec.moment_length, spec.rho_max, spec.max_static_deflection,
                         None if spec.natural_frequencies_hz is None else
                         (spec.natural_frequencies_hz.min, spec.natural_frequencies_hz.max),
                         spec.intervals, spec.degree,
                         None if spec.steps is None else tuple(spec.steps), spec.max_iter)


def _optimized_yaml(problem: Problem, res) -> str:
    data = copy.deepcopy(problem.source)
    for n, value, d in zip(res.names, res.optimum, data["analysis"]["design"], strict=True):
        set_parameter(data, n, float(value))
        d["start"] = float(value)
    head = (f"# Optimised by enginemount from problem {problem.name!r}: {res.message}\n"
            f"# Re-run with: enginemount run optimized.yaml\n")
    data["name"] = f"{problem.name}-optimized"
    return dump_problem(data, head)


def check(problem: Problem, model) -> list[str]:
    """Design variables name parameters, their bounds are physical; the mass matrix at
    the lowest and highest operating speed."""
    spec = problem.analysis
    for i, d in enumerate(spec.design):
        try:
            model.parameters.index(d.parameter)
        except ProblemError as exc:
            raise ProblemError(f"analysis.design[{i}].parameter",
                               f"{d.parameter!r}: {exc.message}") from None
        for key in ("lower", "upper"):
            check_overrides(model, {d.parameter: getattr(d, key)},
                            f"analysis.design[{i}].{key}", problem.allow_nonphysical)
    check_mass_at(model, spec.speed_bounds())
    return []


def run(problem: Problem, model, context: RunContext) -> OptimizeAnalysis:
    """Ipopt on the design problem, then the independent verification."""
    spec = problem.analysis
    dp = design_problem(spec)
    res = optimize_mounts(model, dp, accuracy=spec.accuracy)
    pv = model.parameters
    return OptimizeAnalysis(header(problem, model), res, dp.design,
                            tuple(pv.unit(n) for n in res.names), dp.speeds_hz,
                            res.j_initial_verified, res.total_force_rms_initial,
                            res.total_force_rms_final, spec.objective, spec.rho_max,
                            _optimized_yaml(problem, res))
