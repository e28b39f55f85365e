"""Analyses on a model: multipliers at one speed, speed sweeps, two-parameter charts
and homogeneous time histories. Each returns a frozen result dataclass.

A *model* is an :class:`~enginemount.models.base.EngineModel` or an
:class:`~enginemount.models.sdof.SdofModel`: anything with ``parameters``
(a :class:`~enginemount.params.ParameterVector`) and ``system(values)``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar
from tqdm import tqdm

from enginemount.plant.checks import check_plant
from enginemount.errors import ProblemError
from enginemount.monodromy.driver import DEFAULT_METHOD, FloquetResult, floquet
from enginemount.monodromy.integrators.rk4 import period_step_matrices

__all__ = ["MultipliersResult", "SweepResult", "ChartResult", "TimeHistoryResult",
           "multipliers_at", "sweep", "chart", "time_history", "evaluate_points",
           "check_overrides", "check_axes"]


@dataclass(frozen=True)
class MultipliersResult:
    """Multipliers at one operating point.

    Attributes
    ----------
    speed_hz : float or None
        Engine speed, Hz (None for the dimensionless SDOF system).
    floquet : FloquetResult
    """

    speed_hz: float | None
    floquet: FloquetResult

    def plot(self, ax=None):
        from enginemount.report.plotting import plot_multipliers

        return plot_multipliers(self.floquet, ax=ax)


@dataclass(frozen=True)
class SweepResult:
    """Instability factor over a speed grid, for one or more series of inputs.

    Attributes
    ----------
    speeds_hz : ndarray, shape (m,)
    labels : tuple of str, length s
    instability_factor, error_estimate, liouville_residual : ndarray, shape (s, m)
    steps : ndarray of int, shape (s, m)
    converged, unstable : ndarray of bool, shape (s, m)
    peaks : tuple of (speed_hz, j) or None, length s
        Maximum of ``j`` refined between grid points (None where no point is unstable).
    """

    speeds_hz: np.ndarray
    labels: tuple
    instability_factor: np.ndarray
    error_estimate: np.ndarray
    liouville_residual: np.ndarray
    steps: np.ndarray
    converged: np.ndarray
    unstable: np.ndarray
    peaks: tuple

    def intervals(self, series: int = 0) -> list[tuple[float, float]]:
        """Runs of consecutive unstable grid speeds, as (first, last) in Hz."""
        out, start = [], None
        flags = self.unstable[series]
        for i, u in enumerate(flags):
            if u and start is None:
                start = i
            if start is not None and (not u or i == len(flags) - 1):
                stop = i if u else i - 1
                out.append((float(self.speeds_hz[start]), float(self.speeds_hz[stop])))
                start = None
        return out

    def plot(self, ax=None):
        from enginemount.report.plotting import plot_sweep

        return plot_sweep(self, ax=ax)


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

    def plot(self, ax=None):
        from enginemount.report.plotting import plot_chart

        return plot_chart(self, ax=ax)


@dataclass(frozen=True)
class TimeHistoryResult:
    """Homogeneous response ``q(t)`` from initial conditions, by the RK4 step map.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Time, in ``time_unit``.
    q, qdot : ndarray, shape (n, m)
    dof_names, dof_units : tuple of str
    time_unit : str
    speed_hz : float or None
    floquet : FloquetResult
        Multipliers at the same speed and steps (``q(kT) = X(T)^k q(0)``).
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    dof_names: tuple
    dof_units: tuple
    time_unit: str
    speed_hz: float | None
    floquet: FloquetResult

    def plot(self, dof: int | None = None, ax=None):
        from enginemount.report.plotting import plot_time_history

        return plot_time_history(self, dof=dof, ax=ax)


# ---------------------------------------------------------------- helpers
def check_overrides(model, overrides: dict[str, float], where: str,
                    allow_nonphysical: frozenset = frozenset()) -> np.ndarray:
    """Parameter values with ``overrides``; physical checks on the result."""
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
    from enginemount.analyses.execution import run_points

    bar = tqdm(total=len(values), desc=desc, unit="pt",
               disable=None if progress is None else not progress, leave=False)
    try:
        return run_points(model, values, accuracy, steps, workers, scheduler, bar, checkpoint,
                          method, keep_monodromy)
    finally:
        bar.close()


def _stack(results: list[FloquetResult], shape):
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


# ---------------------------------------------------------------- analyses
def multipliers_at(model, speed_hz: float | None, accuracy: float = 1e-8,
                   steps: int | None = None, method: str = DEFAULT_METHOD) -> MultipliersResult:
    """Floquet multipliers at one speed (``None`` for the SDOF system)."""
    overrides = {} if speed_hz is None else {"speed_hz": speed_hz}
    r = floquet(model.system(model.values(overrides)), accuracy=accuracy, steps=steps,
                method=method)
    return MultipliersResult(speed_hz, r)


def sweep(model, speeds_hz, series: Sequence[tuple[str, dict]] = (("base", {}),),
          accuracy: float = 1e-6, steps: int | None = None, progress: bool | None = None,
          refine_peaks: bool = True, allow_nonphysical: frozenset = frozenset(),
          where: Callable[[int], str] = lambda i: f"analysis.series[{i}].set",
          workers: int | None = None, scheduler: str | None = None,
          checkpoint=None, method: str = DEFAULT_METHOD) -> SweepResult:
    """Instability factor ``j`` over ``speeds_hz`` for each series of overrides.

    Parameters
    ----------
    model : EngineModel
    speeds_hz : array_like, shape (m,)
        Engine speeds, Hz, > 0.
    series : sequence of (label, overrides)
        Parameter overrides by name, e.g. ``("eps = 1/3", {"engine.crankshaft.inertia.zz":
        5667})``.
    accuracy : float
        Requested multiplier accuracy at each point.
    refine_peaks : bool
        Refine the maximum of ``j`` between grid points (bounded Brent search).
    """
    speeds = np.asarray(speeds_hz, dtype=float).reshape(-1)
    if speeds.size == 0 or not np.all(speeds > 0):
        raise ProblemError("analysis.speeds_hz", "speeds must be > 0 Hz")
    bases = [check_overrides(model, dict(ov), where(i), allow_nonphysical)
             for i, (_, ov) in enumerate(series)]
    idx = model.parameters.index("speed_hz")
    points = []
    for base in bases:
        for f in speeds:
            v = base.copy()
            v[idx] = f
            points.append(v)
    res = evaluate_points(model, points, accuracy, steps, progress, desc="sweep",
                          workers=workers, scheduler=scheduler, checkpoint=checkpoint,
                          method=method, keep_monodromy=False)
    j, err, liou, st, conv, unst = _stack(res, (len(bases), speeds.size))
    peaks = []
    for s, base in enumerate(bases):
        if not unst[s].any() or not refine_peaks:
            peaks.append(None)
            continue
        k = int(np.argmax(j[s]))
        lo = speeds[max(k - 1, 0)]
        hi = speeds[min(k + 1, speeds.size - 1)]

        def neg_j(f, base=base):
            v = base.copy()
            v[idx] = f
            return -floquet(model.system(v), accuracy=accuracy, steps=steps,
                            method=method).instability_factor

        if hi > lo:
            opt = minimize_scalar(neg_j, bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-5})
            f_pk, j_pk = float(opt.x), float(-opt.fun)
            if j_pk < j[s, k]:
                f_pk, j_pk = float(speeds[k]), float(j[s, k])
        else:
            f_pk, j_pk = float(speeds[k]), float(j[s, k])
        peaks.append((f_pk, j_pk))
    return SweepResult(speeds, tuple(label for label, _ in series), j, err, liou, st, conv, unst,
                       tuple(peaks))


def chart(model, x_name: str, x_values, y_name: str, y_values,
          base: dict[str, float] | None = None, accuracy: float = 1e-6,
          steps: int | None = None, progress: bool | None = None,
          allow_nonphysical: frozenset = frozenset(), workers: int | None = None,
          scheduler: str | None = None, checkpoint=None,
          method: str = DEFAULT_METHOD) -> ChartResult:
    """Instability factor over the grid ``x_values`` x ``y_values`` of two parameters."""
    x = np.asarray(x_values, dtype=float)
    y = np.asarray(y_values, dtype=float)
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
                          method=method, keep_monodromy=False)
    j, err, _, st, _, unst = _stack(res, (y.size, x.size))
    return ChartResult(x_name, model.parameters.unit(x_name), x, y_name,
                       model.parameters.unit(y_name), y, j, err, st, unst)


def check_axes(model, x_name, x, y_name, y, base, allow_nonphysical=frozenset()) -> None:
    """Chart axes name known parameters, and the extreme values are physical."""
    if x_name == y_name:
        raise ProblemError("analysis.y.parameter", f"must differ from analysis.x.parameter "
                                                   f"({x_name!r})")
    for axis, name, vals in (("x", x_name, x), ("y", y_name, y)):
        try:
            model.parameters.index(name)
        except ProblemError as exc:
            raise ProblemError(f"analysis.{axis}.parameter", f"{name!r}: {exc.message}") from None
        for value in (np.min(vals), np.max(vals)):
            check_overrides(model, {**base, name: value}, f"analysis.{axis}", allow_nonphysical)


def time_history(model, speed_hz: float | None, q0=None, qdot0=None,
                 duration: float | None = None, periods: int | None = None,
                 accuracy: float = 1e-8, steps: int | None = None) -> TimeHistoryResult:
    """Homogeneous response from ``q(0) = q0``, ``q'(0) = qdot0``.

    The RK4 step matrices of one period (step count from :func:`floquet` at
    ``accuracy``) are applied period after period. ``duration`` is in the model's
    time unit; default 20 periods.
    """
    overrides = {} if speed_hz is None else {"speed_hz": speed_hz}
    system = model.system(model.values(overrides))
    n = system.n
    x0 = np.zeros(2 * n)
    for name, vec, off in (("q", q0, 0), ("qdot", qdot0, n)):
        if vec is not None:
            vec = np.asarray(vec, dtype=float).reshape(-1)
            if vec.size != n:
                raise ProblemError(f"analysis.initial.{name}",
                                   f"must have {n} entries ({', '.join(model.dof_names)}), "
                                   f"got {vec.size}")
            x0[off:off + n] = vec
    fl = floquet(system, accuracy=accuracy, steps=steps, method="rk4")
    Phi, _ = period_step_matrices(system, fl.steps)
    h = system.period / fl.steps
    total = int(np.ceil(duration / h - 1e-9)) if duration is not None else \
        fl.steps * (periods if periods is not None else 20)
    X = np.empty((total + 1, 2 * n))
    X[0] = x0
    x = x0
    for k in range(total):
        x = Phi[k % fl.steps] @ x
        X[k + 1] = x
    t = h * np.arange(total + 1)
    return TimeHistoryResult(t, X[:, :n].T.copy(), X[:, n:].T.copy(), tuple(model.dof_names),
                             tuple(model.dof_units), model.time_unit, speed_hz, fl)
