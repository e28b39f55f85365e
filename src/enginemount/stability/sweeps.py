"""Sweeps of the instability factor over a speed grid, for one or more series of
parameter changes (:func:`sweep`), with the unstable intervals refined tongue by tongue
(:mod:`enginemount.stability.refine`)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from enginemount.errors import ProblemError
from enginemount.execution.context import RunContext
from enginemount.execution.evaluate import check_overrides, evaluate_points, stack_results
from enginemount.execution.points import Task, executor_for
from enginemount.models.averaged import mean_matrices, natural_frequencies
from enginemount.monodromy.integrators import DEFAULT_METHOD
from enginemount.quantities import array_of
from enginemount.stability.branches import assign_branches
from enginemount.stability.refine import RefineOptions
from enginemount.stability.rounds import (
    SpeedEvaluator,
    averaged_frequencies,
    peaks,
    refine_sweep,
)

__all__ = ["SweepResult", "SweepOptions", "sweep", "join_sweeps"]


def _series_key(i: int) -> str:
    return f"analysis.series[{i}].set"


@dataclass(frozen=True)
class SweepOptions:
    """How a sweep computes its points.

    Attributes
    ----------
    accuracy : float
        Requested multiplier accuracy at each point.
    steps : int or None
        Fixed steps per period instead of the automatic selection.
    method : str
        Floquet integrator (:func:`~enginemount.monodromy.driver.floquet`).
    refine_peaks : bool
        Refine the maximum of ``j`` between grid points (golden section).
    refine : RefineOptions or None
        Refine the instability intervals between grid speeds, each tongue followed by
        the resonance that opens it (:mod:`enginemount.stability.refine`); None: the
        grid's intervals only.
    allow_nonphysical : frozenset of str
        Bodies whose inertia may break the triangle inequality.
    where : callable
        The key path of series ``i``'s overrides, for the messages.
    """

    accuracy: float = 1e-6
    steps: int | None = None
    method: str = DEFAULT_METHOD
    refine_peaks: bool = True
    refine: RefineOptions | None = None
    allow_nonphysical: frozenset = frozenset()
    where: Callable[[int], str] = _series_key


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
    multipliers : ndarray, shape (s, m, 2n), complex, or None
        The multipliers at every point (by decreasing modulus).
    refined : tuple of RefinedIntervals or None, length s
        Instability intervals refined between grid speeds (:mod:`.refine`).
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
    multipliers: np.ndarray | None = None
    refined: tuple | None = None

    def floquet_frequencies(self, series: int = 0, near=None) -> tuple[np.ndarray, np.ndarray]:
        """Floquet frequencies (Hz) and growth rates (1/s) of the multipliers in the upper
        half plane, shape (m, k) each (NaN where a speed has fewer).

        A multiplier ``b`` gives ``arg(b) f / 2 pi`` only up to whole multiples of the
        speed ``f`` and a sign. With ``near`` (the rigid-body modes, Hz) the multipliers
        of each speed are assigned one to one to the modes, each taking its branch
        nearest to its mode (least total distance); without, the values lie in [0, f/2].
        Growth rates are ``ln|b| f``.
        """
        b = self.multipliers[series]
        f = self.speeds_hz
        k_up = int((b.imag >= 0).sum(axis=1).max())
        nu = np.full((f.size, k_up), np.nan)
        growth = np.full((f.size, k_up), np.nan)
        near = None if near is None or not len(near) else np.asarray(near, dtype=float)
        for i in range(f.size):
            up = b[i][b[i].imag >= 0]
            theta = np.abs(np.angle(up)) / (2 * np.pi) * f[i]
            with np.errstate(divide="ignore"):
                growth[i, :up.size] = np.log(np.abs(up)) * f[i]
            if near is None:
                nu[i, :up.size] = theta
                continue
            rows, _, values = assign_branches(theta, f[i], near)
            val = theta.copy()
            val[rows] = values
            nu[i, :up.size] = val
        return nu, growth

    def intervals(self, series: int = 0) -> list[tuple[float, float]]:
        """Instability intervals, Hz: the refined ones (edges to the edge tolerance, and
        those found between grid speeds) where the sweep was refined, else the runs of
        consecutive unstable grid speeds as (first, last)."""
        if self.refined is not None and self.refined[series] is not None:
            return [(lo, hi) for lo, hi, _ in self.refined[series].intervals]
        return self.grid_intervals(series)

    def grid_intervals(self, series: int = 0) -> list[tuple[float, float]]:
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

    def plot(self, ax=None, title: str | None = None):
        """j over speed (:func:`~enginemount.report.plotting.plot_sweep`)."""
        from enginemount.report.plotting import plot_sweep  # matplotlib on demand

        return plot_sweep(self, ax=ax, title=title)


def sweep(model, speeds_hz, series: Sequence[tuple[str, dict]] = (("base", {}),),
          options: SweepOptions = SweepOptions(),
          context: RunContext | None = None) -> SweepResult:
    """Instability factor ``j`` over ``speeds_hz`` for each series of overrides.

    Parameters
    ----------
    model : EngineModel
    speeds_hz : array_like, shape (m,)
        Engine speeds, Hz, > 0.
    series : sequence of (label, overrides)
        Parameter overrides by name, e.g. ``("eps = 1/3", {"engine.crankshaft.inertia.zz":
        5667})``.
    options : SweepOptions
        Accuracy, integrator, refinement.
    context : RunContext, optional
        Where the points run (the grid, and every round of extra points after it), the
        progress bar and the checkpoints; default: in this process.
    """
    context = RunContext() if context is None else context
    speeds = array_of(speeds_hz, "Hz", "speed", "speeds_hz").reshape(-1)   # "1800 rpm"
    if speeds.size == 0 or not np.all(speeds > 0):
        raise ProblemError("analysis.speeds_hz", "speeds must be > 0 Hz")
    o = options
    bases = [check_overrides(model, dict(ov), o.where(i), o.allow_nonphysical)
             for i, (_, ov) in enumerate(series)]
    points = [model.parameters.at(base, "speed_hz", f) for base in bases for f in speeds]
    own = context.executor is None
    ex = executor_for(context.workers, context.scheduler) if own else context.executor
    try:
        res = evaluate_points(model, points,
                              Task(o.accuracy, o.steps, o.method, o.refine is not None),
                              replace(context, executor=ex), desc="sweep")
        j, err, liou, st, conv, unst = stack_results(res, (len(bases), speeds.size))
        mult = np.stack([r.multipliers for r in res]).reshape(len(bases), speeds.size, -1)
        extra = SpeedEvaluator(model, bases, Task(o.accuracy, o.steps, o.method, False), ex,
                               context.checkpoint)
        pk = peaks(extra, speeds, j, unst) if o.refine_peaks else (None,) * len(bases)
        refined = None if o.refine is None else _refined(
            model, bases, speeds, res, err, extra, o.refine)
    finally:
        if own:
            ex.shutdown()
    return SweepResult(speeds, tuple(label for label, _ in series), j, err, liou, st, conv, unst,
                       tuple(pk), mult, refined)


def _refined(model, bases, speeds, res, err, extra, refine: RefineOptions):
    """The refinement of every series, from the rigid-body modes of its averaged
    system."""
    modes, predicted = [], []
    for base in bases:
        M, K = mean_matrices(model, base)
        modes.append(sorted(float(f) for f in natural_frequencies(M, K) if f > 0))
        predicted.append(averaged_frequencies(model, base, speeds, modes[-1]))
    grid = [res[s * speeds.size:(s + 1) * speeds.size] for s in range(len(bases))]
    return refine_sweep(extra, speeds, grid, err, modes, predicted, refine)


def join_sweeps(parts: Sequence[SweepResult], names: Sequence[str]) -> SweepResult:
    """One SweepResult with the series of each part, labelled ``"label (name)"`` by the
    formulation ``names[k]`` of part ``k`` (same speeds in every part)."""
    cat = {f: np.concatenate([getattr(p, f) for p in parts], axis=0)
           for f in ("instability_factor", "error_estimate", "liouville_residual", "steps",
                     "converged", "unstable", "multipliers")
           if all(getattr(p, f) is not None for p in parts)}
    if all(p.refined is not None for p in parts):
        cat["refined"] = tuple(r for p in parts for r in p.refined)
    labels = tuple(f"{label} ({n})" for p, n in zip(parts, names, strict=True)
                   for label in p.labels)
    peaks = tuple(pk for p in parts for pk in p.peaks)
    return replace(parts[0], labels=labels, peaks=peaks, **cat)


