"""A sweep's extra points in batched rounds on the run's executor: the refinement of its
unstable intervals (:mod:`.refine`) and the peak of ``j`` between grid speeds.

Every round's speeds, of every series, go out as one call of
:func:`~enginemount.execution.points.run_points` (chunks of
:func:`~enginemount.monodromy.driver.floquet_many` on the executor of the grid itself),
so the refinement costs what the same number of grid points costs.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from enginemount.execution.points import Task, run_points
from enginemount.models.averaged import mean_coefficients
from enginemount.periodic.system import sample_many
from enginemount.stability.branches import krein_signatures, line_matching
from enginemount.stability.refine import (
    RefinedIntervals,
    RefineOptions,
    SeriesRefinement,
    refine_all,
)

__all__ = ["SpeedEvaluator", "refine_sweep", "peaks", "averaged_frequencies"]

_GOLD = (math.sqrt(5.0) - 1.0) / 2.0


class SpeedEvaluator:
    """Floquet results at ``(series, speed)`` pairs: each series' parameter vector with
    its speed replaced, all pairs of a call in one :func:`run_points` batch."""

    def __init__(self, model, bases, task: Task, executor, checkpoint=None):
        self.model, self.bases, self.task = model, bases, task
        self.executor, self.checkpoint = executor, checkpoint
        self.points = 0                 # points evaluated so far

    def keeping_monodromy(self) -> SpeedEvaluator:
        """The same evaluator, its results keeping their monodromy."""
        return SpeedEvaluator(self.model, self.bases, replace(self.task, keep_monodromy=True),
                              self.executor, self.checkpoint)

    def __call__(self, asks: list[tuple[int, float]]) -> list:
        values = []
        for s, f in asks:
            v = self.model.parameters.at(self.bases[s], "speed_hz", f)
            values.append(v)
        self.points += len(values)
        return run_points(self.model, values, self.task, executor=self.executor,
                          checkpoint=self.checkpoint)

    def spectrum(self, s: int):
        """``spectrum(speeds, results) -> [(multipliers, kappa), ...]`` for series
        ``s``: the Krein quantities of the results' monodromies
        (:func:`~.branches.krein_signatures`, one stacked eigenvalue call) with the
        mass and velocity matrices at t = 0. The mass matrix there is that of the crank's
        initial angle, the same at every speed: taken once, at the series' values."""
        base = self.bases[s]
        M0 = self.model.system(base).evaluate(np.zeros(1)).M[0]

        def at(speeds, results):
            if not results:
                return []
            # the velocity matrix's gyroscopic part grows with the speed: at each one
            systems = []
            for f in speeds:
                v = self.model.parameters.at(base, "speed_hz", f)
                systems.append(self.model.system(v))
            flat, _ = sample_many(systems, [np.zeros(1)] * len(systems))
            n = M0.shape[0]
            D0 = flat[:, n * n:2 * n * n].reshape(-1, n, n)
            w, kappa = krein_signatures(np.stack([r.monodromy for r in results]), M0, D0)
            return list(zip(w, kappa, strict=True))

        return at


def averaged_frequencies(model, base, speeds, modes, nodes: int = 41):
    """Natural frequencies (Hz) of the revolution-averaged system ``M_bar s^2 + D_bar s +
    K_bar`` at each speed (the zeroth-order Floquet frequencies: gyroscopic and inertial
    terms included), shape (m, len(modes)); each speed's matched to the previous
    speed's (the first to ``modes``), NaN where a mode is overdamped. Computed at
    ``nodes`` speeds spread over the grid and interpolated linearly between them (they
    vary smoothly with speed; 1 ms a speed for the 6-DOF model)."""
    speeds = np.asarray(speeds, dtype=float)
    at = np.unique(np.linspace(0, speeds.size - 1, min(nodes, speeds.size)).round()
                   .astype(int))
    modes = np.asarray(modes, dtype=float)
    out = np.full((at.size, modes.size), np.nan)
    ref = modes
    for i, f in enumerate(speeds[at]):
        v = model.parameters.at(base, "speed_hz", f)
        M, D, K = mean_coefficients(model.system(v))
        n = M.shape[0]
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
        lam = np.linalg.eigvals(A)
        nu = np.sort(lam[lam.imag > 0].imag) / (2 * np.pi)
        if nu.size and modes.size:
            rows, cols = line_matching(nu, ref)
            out[i, cols] = nu[rows]
        ref = np.where(np.isfinite(out[i]), out[i], ref)
    if at.size == speeds.size:
        return out
    return np.column_stack([np.interp(speeds, speeds[at], out[:, c]) for c in
                            range(modes.size)]) if modes.size else np.zeros((speeds.size, 0))


def refine_sweep(evaluate: SpeedEvaluator, speeds, grid, errors, modes, predicted,
                 options: RefineOptions) -> tuple[RefinedIntervals, ...]:
    """The refined intervals of every series (``grid[s]``: the grid results of series
    ``s``, with their monodromies; ``errors[s]``, ``modes[s]``, ``predicted[s]``: their
    error estimates, the rigid-body modes and the averaged frequencies). Every result
    keeps its monodromy, for the Krein signatures."""
    evaluate = evaluate.keeping_monodromy()
    series = [SeriesRefinement(speeds, grid[s], errors[s], modes[s], predicted=predicted[s],
                               spectrum=evaluate.spectrum(s), options=options)
              for s in range(len(modes))]
    return tuple(refine_all(series, evaluate))


def _golden(lo: float, hi: float, j_lo: float, xatol: float):
    """Largest ``j`` on ``[lo, hi]`` by golden section, one probe a round: yields a
    speed, is sent its ``j``; returns ``(speed, j)``."""
    a, b = lo, hi
    c, d = b - _GOLD * (b - a), a + _GOLD * (b - a)
    jc = yield c
    jd = yield d
    while b - a > xatol:
        if jc >= jd:
            b, d, jd = d, c, jc
            c = b - _GOLD * (b - a)
            jc = yield c
        else:
            a, c, jc = c, d, jd
            d = a + _GOLD * (b - a)
            jd = yield d
    return (c, jc) if jc >= jd else (d, jd)


def peaks(evaluate: SpeedEvaluator, speeds, j, unstable, xatol: float = 1e-5) -> tuple:
    """Per series, the largest ``j`` refined between the grid neighbours of its largest
    grid value, as ``(speed_hz, j)`` (None where no grid point is unstable); never
    below the grid's own largest value."""
    out: list = [None] * j.shape[0]
    gens = {}
    for s in range(j.shape[0]):
        if not unstable[s].any():
            continue
        k = int(np.argmax(j[s]))
        lo, hi = speeds[max(k - 1, 0)], speeds[min(k + 1, speeds.size - 1)]
        out[s] = (float(speeds[k]), float(j[s, k]))
        if hi > lo:
            gens[s] = _golden(float(lo), float(hi), float(j[s, k]), xatol)
    asks = {s: next(g) for s, g in gens.items()}
    while asks:
        res = evaluate(list(asks.items()))
        nxt = {}
        for (s, _), r in zip(asks.items(), res, strict=True):
            try:
                nxt[s] = gens[s].send(float(np.abs(r.multipliers).max()))
            except StopIteration as stop:
                f_pk, j_pk = stop.value
                if j_pk > out[s][1]:
                    out[s] = (float(f_pk), float(j_pk))
        asks = nxt
    return tuple(out)
