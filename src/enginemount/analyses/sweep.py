"""``kind: sweep``: the instability factor j over a speed grid, for one or more series
of parameter changes, in one or more formulations."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import minimize_scalar

from enginemount.analyses.base import (
    AnalysisResult,
    RunContext,
    check_mass_at,
    formulations_of,
    header,
    model_for,
)
from enginemount.analyses.plausibility import mean_matrices, rigid_body_frequencies
from enginemount.analyses.points import check_overrides, evaluate_points, stack_results
from enginemount.analyses.refine import RefinedIntervals, assign_branches, refine_intervals
from enginemount.errors import ProblemError
from enginemount.monodromy.driver import floquet
from enginemount.monodromy.integrators import DEFAULT_METHOD
from enginemount.problem.build import Problem
from enginemount.quantities import array_of
from enginemount.report.tables import Table

__all__ = ["SweepResult", "SweepAnalysis", "sweep", "join_sweeps", "check", "run"]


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
          accuracy: float = 1e-6, steps: int | None = None, progress: bool | None = None,
          refine_peaks: bool = True, allow_nonphysical: frozenset = frozenset(),
          where: Callable[[int], str] = lambda i: f"analysis.series[{i}].set",
          workers: int | None = None, scheduler: str | None = None,
          checkpoint=None, method: str = DEFAULT_METHOD, refine: bool = False,
          edge_tolerance_hz: float = 1e-3, refine_budget: int = 500,
          min_growth: float = 1e-3, executor=None) -> SweepResult:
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
    workers, scheduler, executor
        Where the points run (see :func:`~enginemount.analyses.points.evaluate_points`).
    refine : bool
        Refine the instability intervals between grid speeds (edges by bisection, and
        parametric resonances the grid steps over, :mod:`enginemount.analyses.refine`)
        with at most ``refine_budget`` extra points per series, edges to
        ``edge_tolerance_hz``; an interval found between grid speeds is kept when its
        peak ``j - 1`` exceeds ``min_growth``.
    """
    speeds = array_of(speeds_hz, "Hz", "speed", "speeds_hz").reshape(-1)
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
                          method=method, keep_monodromy=False, executor=executor)
    j, err, liou, st, conv, unst = stack_results(res, (len(bases), speeds.size))
    mult = np.stack([r.multipliers for r in res]).reshape(len(bases), speeds.size, -1)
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
    refined = None
    if refine:
        refined = tuple(_refined(model, base, idx, speeds, j[s], unst[s], mult[s], accuracy,
                                 steps, method, edge_tolerance_hz, refine_budget, min_growth)
                        for s, base in enumerate(bases))
    return SweepResult(speeds, tuple(label for label, _ in series), j, err, liou, st, conv, unst,
                       tuple(peaks), mult, refined)


def _refined(model, base, idx, speeds, j, unstable, multipliers, accuracy, steps, method,
             edge_tolerance_hz, budget, min_growth) -> RefinedIntervals:
    def evaluate(f):
        v = base.copy()
        v[idx] = f
        r = floquet(model.system(v), accuracy=accuracy, steps=steps, method=method)
        jf = r.instability_factor
        return jf, jf > 1 + max(r.error_estimate, 1e-10), r.multipliers

    M, K = mean_matrices(model, base)
    modes = [float(f) for f in rigid_body_frequencies(M, K) if f > 0]
    return refine_intervals(evaluate, speeds, j, unstable, multipliers, modes,
                            edge_tolerance_hz, budget, min_growth)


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
    """

    sweep: SweepResult
    formulations: tuple
    series: tuple
    accuracy: float
    integrator: str
    modes_hz: tuple = ()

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
                        pk for _, _, pk in res.refined[s].intervals]},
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
        out = [f"sweep over {res.speeds_hz.size} speeds, {res.speeds_hz[0]:g} to "
               f"{res.speeds_hz[-1]:g} Hz"]
        for d in self.per_series():
            iv = ", ".join(f"[{a:.3f}, {b:.3f}] Hz"
                           for a, b in d["unstable_intervals_hz"]) or "none"
            pk = d["peak"]
            pk_txt = (f"; peak j = {pk['instability_factor']:.5f} at {pk['speed_hz']:.4f} Hz"
                      if pk else "")
            out.append(f"  {d['label']}: unstable {iv}{pk_txt}")
            ref = d["refinement"]
            if ref is not None:
                out.append(f"    refined with {ref['extra_points']} extra points "
                           f"({ref['collision_candidates_checked']} collision candidates "
                           f"checked between grid speeds)")
        return out

    def result_warnings(self) -> list[str]:
        out = []
        for d in self.per_series():
            ref = d["refinement"]
            if ref is not None and ref["collision_candidates_skipped"]:
                out.append(f"series {d['label']}: {ref['collision_candidates_skipped']} "
                           f"higher-order collision candidates not checked (raise "
                           f"analysis.refine_budget, or use a finer grid)")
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
    parts, modes = [], []
    for name in names:
        m = model if name == problem.formulation else model_for(problem, name)
        for _, overrides in series:      # formulation-major, as the series of the sweep
            M, K = mean_matrices(m, m.values(overrides))
            modes.append(tuple(float(f) for f in rigid_body_frequencies(M, K) if f > 0))
        parts.append(sweep(m, spec.speeds(), series, spec.accuracy, spec.steps,
                           context.progress, allow_nonphysical=problem.allow_nonphysical,
                           workers=context.workers if context.workers is not None
                           else spec.workers,
                           scheduler=context.scheduler if context.scheduler is not None
                           else spec.scheduler,
                           checkpoint=context.checkpoint, method=spec.integrator,
                           executor=context.executor,
                           refine=spec.refine, edge_tolerance_hz=spec.edge_tolerance_hz,
                           refine_budget=spec.refine_budget, min_growth=spec.min_growth))
    res = parts[0] if len(parts) == 1 else join_sweeps(parts, names)
    return SweepAnalysis(header(problem, model), res, tuple(names), tuple(series),
                         spec.accuracy, spec.integrator, tuple(modes))
