"""``kind: sweep``: the instability factor j over a speed grid, for one or more series
of parameter changes, in one or more formulations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, header
from enginemount.errors import ProblemError
from enginemount.execution.evaluate import check_overrides
from enginemount.models.averaged import mean_matrices, natural_frequencies
from enginemount.preparation.model import check_mass_at, formulations_of, model_for
from enginemount.problem.build import Problem
from enginemount.report.tables import Table
from enginemount.stability.refine import RefineOptions
from enginemount.stability.sweeps import SweepOptions, SweepResult, join_sweeps, sweep

__all__ = ["SweepKind", "SweepResult", "SweepAnalysis", "sweep", "join_sweeps", "check", "run"]


@dataclass(frozen=True)
class SweepAnalysis(AnalysisResult):
    """Result of ``kind: sweep``.

    Attributes
    ----------
    sweep : SweepResult
        All series of all formulations (formulation-major).
    formulations : tuple of str
        The formulation of each block of ``len(series)`` series.
    series : tuple of (label, overrides)
    accuracy : float
    integrator : str
    modes_hz : tuple of tuple of float
        The undamped rigid-body modes (Hz, of the revolution-averaged M and K) of each
        series, in the order of ``sweep.labels``.
    max_order : int
        Highest order of the resonances searched between grid speeds.
    """

    sweep: SweepResult
    formulations: tuple
    series: tuple
    accuracy: float
    integrator: str
    modes_hz: tuple = ()
    max_order: int = 6

    def per_series(self) -> list[dict]:
        res, out = self.sweep, []
        for s in range(len(res.labels)):
            pk = res.peaks[s]
            out.append({
                "label": res.labels[s],
                "formulation": self.formulations[s // len(self.series)],
                "set": self.series[s % len(self.series)][1],
                "instability_factor": res.instability_factor[s],
                "error_estimate": res.error_estimate[s],
                "steps": res.steps[s],
                "liouville_residual_max": float(res.liouville_residual[s].max()),
                "all_converged": bool(res.converged[s].all()),
                "unstable_intervals_hz": res.intervals(s),
                "refinement": None if res.refined is None else {
                    "extra_points": res.refined[s].points,
                    "collision_candidates_checked": res.refined[s].candidates,
                    "collision_candidates_skipped": res.refined[s].skipped,
                    "peak_instability_factor_per_interval": [
                        pk for _, _, pk in res.refined[s].intervals],
                    "resonances_per_interval": [
                        [{"modes": [p, q], "order": k} for p, q, k in rs]
                        for rs in res.refined[s].resonances],
                    "rounds": res.refined[s].rounds},
                "max_instability_factor_on_grid": float(res.instability_factor[s].max()),
                "speed_of_max_on_grid_hz": float(res.speeds_hz[np.argmax(
                    res.instability_factor[s])]),
                "peak": None if pk is None else {"speed_hz": pk[0],
                                                 "instability_factor": pk[1]},
            })
        return out

    def summary(self) -> dict:
        res = self.sweep
        single = len(res.labels) == 1
        return self.head | {
            "speeds_hz": res.speeds_hz,
            "labels": list(res.labels),
            "instability_factor": (res.instability_factor[0] if single
                                   else res.instability_factor),
            "accuracy_requested": self.accuracy,
            "integrator": self.integrator,
            "series": self.per_series(),
            "units": {"speeds_hz": "Hz", "instability_factor": "dimensionless",
                      "unstable_intervals_hz": "Hz (refined edges where refine is on, else "
                                               "the first and last unstable grid speed)"},
        }

    def tables(self) -> dict[str, Table]:
        res, rows = self.sweep, []
        for s, label in enumerate(res.labels):
            for i, f in enumerate(res.speeds_hz):
                rows.append((label, f, res.instability_factor[s, i], res.error_estimate[s, i],
                             res.steps[s, i], res.liouville_residual[s, i],
                             not res.unstable[s, i]))
        return {"sweep": Table(("series", "speed_hz", "instability_factor_dimless",
                                "error_estimate_dimless", "steps",
                                "liouville_residual_dimless", "stable"), rows)}

    def figures(self) -> dict:
        from enginemount.report.campbell import plot_campbell  # matplotlib on demand

        out = {"sweep": self.sweep.plot(title=self.title(
            "instability factor over speed", formulation=", ".join(self.formulations)))}
        if self.sweep.multipliers is not None:
            out["campbell"] = plot_campbell(self.sweep, self.modes_hz, title=self.title(
                "Campbell diagram", formulation=", ".join(self.formulations)))
        return out

    def lines(self) -> list[str]:
        res = self.sweep
        unit = self.head.get("speed_unit")
        unit = None if unit in (None, "Hz") else unit
        series = self.per_series()
        unstable = [d["label"] for d in series if d["unstable_intervals_hz"]]
        verdict = ("stable at every speed" if not unstable else
                   f"UNSTABLE in {sum(len(d['unstable_intervals_hz']) for d in series)} "
                   f"interval(s) ({', '.join(unstable)})")
        out = [f"sweep over {res.speeds_hz.size} speeds, {self.speed_text(res.speeds_hz[0])}"
               f" to {self.speed_text(res.speeds_hz[-1])}: {verdict}"]
        for d in series:
            if unit is None:
                iv = ", ".join(f"[{a:.3f}, {b:.3f}] Hz" for a, b in d["unstable_intervals_hz"])
            else:                                    # in the unit typed (rpm)
                iv = ", ".join(f"[{self.speed_text(a)} to {self.speed_text(b)}]"
                               for a, b in d["unstable_intervals_hz"])
            pk = d["peak"]
            at = (f"{pk['speed_hz']:.4f} Hz" if unit is None else
                  self.speed_text(pk["speed_hz"])) if pk else ""
            iv = iv or "none"
            pk_txt = f"; peak j = {pk['instability_factor']:.5f} at {at}" if pk else ""
            out.append(f"  {d['label']}: unstable {iv}{pk_txt}")
            ref = d["refinement"]
            if ref is not None:
                out.append(f"    refined with {ref['extra_points']} extra points in "
                           f"{ref['rounds']} rounds ({ref['collision_candidates_checked']} "
                           f"collision candidates checked between grid speeds)")
        return out

    def result_warnings(self) -> list[str]:
        out = []
        for d in self.per_series():
            ref = d["refinement"]
            if ref is not None and ref["collision_candidates_skipped"]:
                out.append(f"series {d['label']}: {ref['collision_candidates_skipped']} "
                           f"higher-order collision candidates not checked (raise "
                           f"analysis.refine_budget, or use a finer grid)")
            top = [r for rs in (ref or {}).get("resonances_per_interval", []) for r in rs
                   if r["order"] >= self.max_order]
            if top:
                p, q = top[0]["modes"]
                out.append(f"series {d['label']}: a tongue of order {top[0]['order']} (modes "
                           f"{p} + {q}) is open, so higher orders than analysis.max_order = "
                           f"{self.max_order} may be too: raise analysis.max_order")
            if not d["all_converged"]:
                out.append(f"series {d['label']}: some points did not reach the requested "
                           f"accuracy")
        return out


def _series(problem: Problem) -> list[tuple[str, dict]]:
    return [(s.label, dict(s.set)) for s in problem.analysis.series] or [("base", {})]


def check(problem: Problem, model) -> list[str]:
    """Series overrides name parameters and stay physical; the mass matrix at the ends
    of the speed grid (which is not allocated: its ends come from the spec)."""
    spec = problem.analysis
    labels = {}
    for i, s in enumerate(spec.series):
        if s.label in labels:
            raise ProblemError(f"analysis.series[{i}].label",
                               f"{s.label!r} is already the label of "
                               f"analysis.series[{labels[s.label]}]")
        labels[s.label] = i
        check_overrides(model, dict(s.set), f"analysis.series[{i}].set",
                        problem.allow_nonphysical)
    check_mass_at(model, spec.speed_bounds())
    return []


def run(problem: Problem, model, context: RunContext) -> SweepAnalysis:
    """The sweep in each formulation asked for."""
    spec = problem.analysis
    series = _series(problem)
    names = formulations_of(problem)
    refine = RefineOptions(spec.edge_tolerance_hz, spec.refine_budget, spec.min_growth,
                           spec.max_order) if spec.refine else None
    options = SweepOptions(spec.accuracy, spec.steps, spec.integrator, refine=refine,
                           allow_nonphysical=problem.allow_nonphysical)
    parts, modes = [], []
    for name in names:
        m = model if name == problem.formulation else model_for(problem, name)
        for _, overrides in series:      # formulation-major, as the series of the sweep
            M, K = mean_matrices(m, m.values(overrides))
            modes.append(tuple(float(f) for f in natural_frequencies(M, K) if f > 0))
        parts.append(sweep(m, spec.speeds(), series, options,
                           context.defaulted(spec)))
    res = parts[0] if len(parts) == 1 else join_sweeps(parts, names)
    return SweepAnalysis(header(problem, model), res, tuple(names), tuple(series),
                         spec.accuracy, spec.integrator, tuple(modes), spec.max_order)


class SweepKind(Kind):
    """``kind: sweep``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
