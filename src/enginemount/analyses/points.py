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

from enginemount.analyses.execution import run_points
from enginemount.errors import ProblemError
from enginemount.monodromy.integrators import DEFAULT_METHOD
from enginemount.monodromy.result import FloquetResult
from enginemount.plant.checks import check_plant
from enginemount.report.tables import Table

__all__ = ["evaluate_points", "check_overrides", "stack_results", "floquet_fields",
           "multipliers_table", "integrator_label"]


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


def evaluate_points(model, values: Sequence[np.ndarray], accuracy: float,
                    steps: int | None = None, progress: bool | None = None,
                    desc: str = "points", workers: int | None = None,
                    scheduler: str | None = None, checkpoint=None,
                    method: str = DEFAULT_METHOD,
                    keep_monodromy: bool = True) -> list[FloquetResult]:
    """Floquet analysis of ``model`` at each parameter vector in ``values``.

    ``workers`` local processes (default: all cores), or a Dask ``scheduler`` address;
    results do not depend on either. ``progress=None`` shows a bar only on a terminal.
    With ``checkpoint`` (a folder), finished blocks of points are saved there and found
    again by a later call with the same inputs: an interrupted run resumes.
    ``keep_monodromy=False``: the results carry no monodromy matrix (sweeps, charts).
    """
    bar = tqdm(total=len(values), desc=desc, unit="pt",
               disable=None if progress is None else not progress, leave=False)
    try:
        return run_points(model, values, accuracy, steps, workers, scheduler, bar, checkpoint,
                          method, keep_monodromy)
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


def integrator_label(method: str) -> str:
    """``rk4`` -> ``RK4``, ``gauss16`` -> ``Gauss-Legendre order-16``, ``hill`` -> ``Hill``
    (what the step count of a result counts: steps, or harmonics for Hill)."""
    if method == "rk4":
        return "RK4"
    if method == "hill":
        return "Hill harmonic"
    return f"Gauss-Legendre order-{method[5:]}"


def floquet_fields(r: FloquetResult) -> dict:
    """Summary fields of one Floquet result."""
    return {
        "integrator": r.method,
        "multipliers": [[float(b.real), float(b.imag)] for b in r.multipliers],
        "multipliers_abs": [float(abs(b)) for b in r.multipliers],
        "instability_factor": r.instability_factor,
        "stable": r.stable,
        "stability": r.stability,
        "period_s": r.period,
        "steps": r.steps,
        "error_estimate": r.error_estimate,
        "liouville_residual": r.liouville_residual,
        "trace_integral": r.trace_integral,
        "accuracy_requested": r.accuracy,
        "converged": r.converged,
    }


def multipliers_table(r: FloquetResult, time_unit: str) -> Table:
    """Multipliers and characteristic exponents, one row each."""
    a = r.exponents
    per = f"per_{time_unit}"
    cols = ("index", "re_dimless", "im_dimless", "abs_dimless", "angle_deg",
            f"exponent_re_{per}", f"exponent_im_rad_{per}")
    rows = [(i + 1, b.real, b.imag, abs(b), np.degrees(np.angle(b)), e.real, e.imag)
            for i, (b, e) in enumerate(zip(r.multipliers, a, strict=True))]
    return Table(cols, rows)
