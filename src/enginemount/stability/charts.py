"""Charts of the instability factor over a grid of two parameters (any two model
parameters, or delta and eps of the SDOF equation)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from enginemount.errors import ProblemError
from enginemount.execution.chunks import Task
from enginemount.execution.context import RunContext
from enginemount.execution.evaluate import check_overrides, evaluate_points, stack_results
from enginemount.quantities import array_of, unit_of_parameter

__all__ = ["ChartResult", "ChartOptions", "chart", "check_axes"]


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


@dataclass(frozen=True)
class ChartOptions:
    """What every point of a chart computes, and the problem it is checked against.

    Attributes
    ----------
    base : dict
        Parameter overrides of every point (the chart's other parameters).
    task : Task
        Accuracy, steps, integrator (:class:`~enginemount.execution.chunks.Task`; the
        monodromy is not kept).
    allow_nonphysical : frozenset of str
        Bodies whose inertia may break the triangle inequality.
    """

    base: dict = field(default_factory=dict)
    task: Task = Task(1e-6, keep_monodromy=False)
    allow_nonphysical: frozenset = frozenset()


def _axis(values, name: str, argument: str) -> np.ndarray:
    """An axis' values in its parameter's SI unit (strings and pint quantities read as in
    a problem file)."""
    unit = unit_of_parameter(name) or ("dimensionless", "dimensionless number")
    return array_of(values, *unit, argument)


def chart(model, x: tuple[str, object], y: tuple[str, object],
          options: ChartOptions | None = None,
          context: RunContext | None = None) -> ChartResult:
    """Instability factor over the grid of ``x = (name, values)`` by ``y = (name,
    values)``, two parameters of ``model``; the points run on the context's executor
    (:func:`~enginemount.execution.evaluate.evaluate_points`)."""
    options = ChartOptions() if options is None else options
    (x_name, x_values), (y_name, y_values) = x, y
    xs = _axis(x_values, x_name, "x")
    ys = _axis(y_values, y_name, "y")
    base = dict(options.base)
    check_axes(model, x_name, xs, y_name, ys, base, options.allow_nonphysical)
    v0 = model.values(base)
    points = [model.parameters.at(model.parameters.at(v0, x_name, xv), y_name, yv)
              for yv in ys for xv in xs]
    task = replace(options.task, keep_monodromy=False)
    res = evaluate_points(model, points, task, context, desc="chart")
    j, err, _, st, _, unst = stack_results(res, (ys.size, xs.size))
    return ChartResult(x_name, model.parameters.unit(x_name), xs, y_name,
                       model.parameters.unit(y_name), ys, j, err, st, unst)
