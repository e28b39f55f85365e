"""Floquet analysis at many parameter points, shared by sweeps and charts, and the
parameter-override checks every kind uses.

A *model* is an :class:`~enginemount.models.base.EngineModel` or an
:class:`~enginemount.models.sdof.SdofModel`: anything with ``parameters`` (a
:class:`~enginemount.plant.parameters.ParameterVector`) and ``system(values)``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from tqdm import tqdm

from enginemount.errors import ProblemError
from enginemount.execution.context import RunContext
from enginemount.execution.points import Task, executor_for, run_points
from enginemount.monodromy.result import FloquetResult
from enginemount.plant.checks import check_plant

__all__ = ["evaluate_points", "check_overrides", "stack_results"]


def check_overrides(model, overrides: dict[str, float], where: str,
                    allow_nonphysical: frozenset = frozenset()) -> np.ndarray:
    """Parameter values with ``overrides``; physical checks on the result.

    Raises :class:`ProblemError` at ``where.<name>`` for an unknown parameter name, or
    at the checked key for unphysical values.
    """
    for name in overrides:
        try:
            model.parameters.index(name)
        except ProblemError as exc:
            raise ProblemError(f"{where}.{name}" if where else name, exc.message) from None
    values = model.values(overrides)
    described = model.parameters.describe(values)
    if hasattr(described, "engine"):
        check_plant(described, allow_nonphysical, prefix=where)
    else:
        if not values[0] > 0:
            raise ProblemError(f"{where}: delta", f"must be > 0, got {values[0]}")
        if not values[1] < 1:
            raise ProblemError(f"{where}: eps", f"must be < 1, got {values[1]}")
    return values


def evaluate_points(model, values: Sequence[np.ndarray], task: Task | float,
                    context: RunContext | None = None,
                    desc: str = "points") -> list[FloquetResult]:
    """Floquet analysis of ``model`` at each parameter vector in ``values``
    (:func:`~enginemount.execution.points.run_points` with a progress bar).

    On the context's executor (a ``concurrent.futures`` executor: a
    :class:`~enginemount.execution.points.LocalExecutor`, a process pool, Dask's
    ``client.get_executor()``); without one, on its ``workers`` local processes
    (default: all cores) or the Dask ``scheduler`` at that address, made for this call
    (:func:`~enginemount.execution.points.executor_for`). Results do not depend on the
    executor. ``context.progress=None`` shows a bar only on a terminal. With
    ``context.checkpoint`` (a folder), finished blocks of points are saved there and
    found again by a later call with the same inputs: an interrupted run resumes.
    """
    context = RunContext() if context is None else context
    progress = context.progress
    bar = tqdm(total=len(values), desc=desc, unit="pt",
               disable=None if progress is None else not progress, leave=False)
    try:
        if context.executor is not None:
            return run_points(model, values, task, executor=context.executor, bar=bar,
                              checkpoint=context.checkpoint)
        with executor_for(context.workers, context.scheduler) as ex:
            return run_points(model, values, task, executor=ex, bar=bar,
                              checkpoint=context.checkpoint)
    finally:
        bar.close()


def stack_results(results: list[FloquetResult], shape):
    """``(j, error, liouville, steps, converged, unstable)`` arrays of ``shape``."""
    def arr(f, dtype=float):
        return np.array([f(r) for r in results], dtype=dtype).reshape(shape)

    # j from the stacked multiplier moduli, and FloquetResult.stable's test (j > 1 + its
    # tolerance) on the arrays: one pass instead of a property call per point and field
    j = np.abs(np.stack([r.multipliers for r in results])).max(axis=1).reshape(shape) \
        if results else np.zeros(shape)
    err = arr(lambda r: r.error_estimate)
    unstable = j > 1 + np.maximum(err, 1e-10)
    return (j, err, arr(lambda r: r.liouville_residual), arr(lambda r: r.steps, int),
            arr(lambda r: r.converged, bool), unstable)
