"""``kind: chart``: the instability factor j over a grid of two parameters (any two
model parameters, or delta and eps of the SDOF equation)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, check_mass_at, header
from enginemount.errors import ProblemError
from enginemount.execution.evaluate import check_overrides, evaluate_points, stack_results
from enginemount.monodromy.integrators import DEFAULT_METHOD
from enginemount.problem.build import Problem
from enginemount.quantities import array_of, unit_of_parameter
from enginemount.report.tables import Table, unit_suffix

__all__ = ["ChartKind", "ChartResult", "ChartAnalysis", "chart", "check_axes", "check", "run"]


@dataclass(frozen=True)
class ChartResult:
    """Instability factor over a grid of two parameters.

    Attributes
    ----------
    x_name, y_name : str
    x_unit, y_unit : str
    x : ndarray, shape (nx,)
    y : ndarray, shape (ny,)
    instability_factor, error_estimate : ndarray, shape (ny, nx)
    steps : ndarray of int, shape (ny, nx)
    unstable : ndarray of bool, shape (ny, nx)
    """

    x_name: str
    x_unit: str
    x: np.ndarray
    y_name: str
    y_unit: str
    y: np.ndarray
    instability_factor: np.ndarray
    error_estimate: np.ndarray
    steps: np.ndarray
    unstable: np.ndarray

    def plot(self, ax=None, title: str | None = None):
        """j on a colour scale (:func:`~enginemount.report.plotting.plot_chart`)."""
        from enginemount.report.plotting import plot_chart  # matplotlib on demand

        return plot_chart(self, ax=ax, title=title)


def check_axes(model, x_name, x, y_name, y, base, allow_nonphysical=frozenset()) -> None:
    """Chart axes name known parameters, and the extreme values are physical.

    ``x`` and ``y`` are the axis values, or just their two ends.
    """
    if x_name == y_name:
        raise ProblemError("analysis.y.parameter", f"must differ from analysis.x.parameter "
                                                   f"({x_name!r})")
    for axis, name, vals in (("x", x_name, x), ("y", y_name, y)):
        try:
            model.parameters.index(name)
        except ProblemError as exc:
            raise ProblemError(f"analysis.{axis}.parameter",
                               f"{name!r}: {exc.message}") from None
        for value in (np.min(vals), np.max(vals)):
            check_overrides(model, {**base, name: value}, f"analysis.{axis}",
                            allow_nonphysical)


def _axis(values, name: str, argument: str) -> np.ndarray:
    """An axis' values in its parameter's SI unit (strings and pint quantities read as in
    a problem file)."""
    unit = unit_of_parameter(name) or ("dimensionless", "dimensionless number")
    return array_of(values, *unit, argument)


def chart(model, x_name: str, x_values, y_name: str, y_values,
          base: dict[str, float] | None = None, accuracy: float = 1e-6,
          steps: int | None = None, progress: bool | None = None,
          allow_nonphysical: frozenset = frozenset(), workers: int | None = None,
          scheduler: str | None = None, checkpoint=None,
          method: str = DEFAULT_METHOD, executor=None) -> ChartResult:
    """Instability factor over the grid ``x_values`` x ``y_values`` of two parameters,
    the points run on ``executor`` (or ``workers`` / ``scheduler``, see
    :func:`~enginemount.execution.evaluate.evaluate_points`)."""
    x = _axis(x_values, x_name, "x_values")
    y = _axis(y_values, y_name, "y_values")
    base = dict(base or {})
    check_axes(model, x_name, x, y_name, y, base, allow_nonphysical)
    ix, iy = model.parameters.index(x_name), model.parameters.index(y_name)
    v0 = model.values(base)
    points = []
    for yv in y:
        for xv in x:
            v = v0.copy()
            v[ix], v[iy] = xv, yv
            points.append(v)
    res = evaluate_points(model, points, accuracy, steps, progress, desc="chart",
                          workers=workers, scheduler=scheduler, checkpoint=checkpoint,
                          method=method, keep_monodromy=False, executor=executor)
    j, err, _, st, _, unst = stack_results(res, (y.size, x.size))
    return ChartResult(x_name, model.parameters.unit(x_name), x, y_name,
                       model.parameters.unit(y_name), y, j, err, st, unst)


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
        xc = f"{res.x_name}_{unit_suffix(res.x_unit)}"
        yc = f"{res.y_name}_{unit_suffix(res.y_unit)}"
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
    res = chart(model, spec.x.parameter, spec.x.values(), spec.y.parameter, spec.y.values(),
                base, spec.accuracy, spec.steps, context.progress, problem.allow_nonphysical,
                workers=context.workers if context.workers is not None else spec.workers,
                scheduler=context.scheduler if context.scheduler is not None
                else spec.scheduler,
                checkpoint=context.checkpoint, method=spec.integrator,
                executor=context.executor)
    return ChartAnalysis(header(problem, model), res, base.get("speed_hz"), spec.accuracy,
                         spec.integrator)


class ChartKind(Kind):
    """``kind: chart``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
