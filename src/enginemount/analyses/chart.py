"""``kind: chart``: the instability factor j over a grid of two parameters (any two
model parameters, or delta and eps of the SDOF equation)."""

from __future__ import annotations

from dataclasses import dataclass

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, header
from enginemount.execution.chunks import Task
from enginemount.preparation.model import check_mass_at
from enginemount.problem.build import Problem
from enginemount.report.tables import Table, unit_suffix
from enginemount.stability.charts import ChartOptions, ChartResult, chart, check_axes

__all__ = ["ChartKind", "ChartResult", "ChartAnalysis", "chart", "check_axes", "check", "run",
           "axis_column"]


def axis_column(name: str, unit: str) -> str:
    """The CSV column of a chart axis: the parameter's name with its unit suffix, once
    (``speed_hz`` stays ``speed_hz``; ``mounts.symmetric.stiffness.z`` in N/m becomes
    ``mounts.symmetric.stiffness.z_N_per_m``)."""
    suffix = unit_suffix(unit)
    return name if name.endswith(f"_{suffix}") else f"{name}_{suffix}"


@dataclass(frozen=True)
class ChartAnalysis(AnalysisResult):
    """Result of ``kind: chart``."""

    chart: ChartResult
    speed_hz: float | None
    accuracy: float
    integrator: str

    def summary(self) -> dict:
        res = self.chart
        return self.head | {
            "x": {"parameter": res.x_name, "unit": res.x_unit, "values": res.x},
            "y": {"parameter": res.y_name, "unit": res.y_unit, "values": res.y},
            "speed_hz": self.speed_hz,
            "instability_factor": res.instability_factor,
            "unstable_fraction": float(res.unstable.mean()),
            "max_instability_factor": float(res.instability_factor.max()),
            "accuracy_requested": self.accuracy,
            "integrator": self.integrator,
            "units": {"instability_factor": "dimensionless, rows along y, columns along x"},
        }

    def tables(self) -> dict[str, Table]:
        res = self.chart
        xc, yc = axis_column(res.x_name, res.x_unit), axis_column(res.y_name, res.y_unit)
        rows = []
        for iy, yv in enumerate(res.y):
            for ix, xv in enumerate(res.x):
                rows.append((xv, yv, res.instability_factor[iy, ix],
                             res.error_estimate[iy, ix], res.steps[iy, ix],
                             bool(res.unstable[iy, ix])))
        return {"chart": Table((xc, yc, "instability_factor_dimless", "error_estimate_dimless",
                                "steps", "unstable"), rows)}

    def figures(self) -> dict:
        return {"chart": self.chart.plot(title=self.title("stability chart", self.speed_hz))}

    def lines(self) -> list[str]:
        res = self.chart
        return [f"chart {res.y.size} x {res.x.size} points over ({res.x_name}, {res.y_name}): "
                f"{100 * res.unstable.mean():.1f} % unstable, max j = "
                f"{res.instability_factor.max():.5f}"]


def _base(problem: Problem) -> dict:
    spec = problem.analysis
    return {} if problem.sdof is not None or spec.speed_hz is None else \
        {"speed_hz": spec.speed_hz}


def check(problem: Problem, model) -> list[str]:
    """Axis parameters exist and are physical at the axis ends; the mass matrix at the
    speeds of the chart (the grid is not allocated)."""
    spec = problem.analysis
    ends = {a: (a.start, a.stop) for a in (spec.x, spec.y)}
    check_axes(model, spec.x.parameter, ends[spec.x], spec.y.parameter, ends[spec.y],
               _base(problem), problem.allow_nonphysical)
    if problem.sdof is not None:
        speeds = [None]
    elif "speed_hz" in (spec.x.parameter, spec.y.parameter):
        ax = spec.x if spec.x.parameter == "speed_hz" else spec.y
        speeds = [min(ax.start, ax.stop), max(ax.start, ax.stop)]
    else:
        speeds = [spec.speed_hz]
    check_mass_at(model, speeds)
    return []


def run(problem: Problem, model, context: RunContext) -> ChartAnalysis:
    """The chart on ``analysis.x`` x ``analysis.y``."""
    spec = problem.analysis
    base = _base(problem)
    options = ChartOptions(base, Task(spec.accuracy, spec.steps, spec.integrator),
                           problem.allow_nonphysical)
    res = chart(model, (spec.x.parameter, spec.x.values()), (spec.y.parameter, spec.y.values()),
                options, context.defaulted(spec))
    return ChartAnalysis(header(problem, model), res, base.get("speed_hz"), spec.accuracy,
                         spec.integrator)


class ChartKind(Kind):
    """``kind: chart``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
