"""Unstable intervals between grid speeds, each tongue followed by the resonance that
opens it (:mod:`.tongues`), every search of every series advanced in batched rounds.

From the grid, with each speed's multipliers on the branches of the Campbell assignment
(:mod:`.branches`):

1. **Tongues the grid sees.** At an unstable grid speed, the resonances it is unstable
   by (branch pairs). Each such resonance's run of unstable grid speeds has its two edges
   bisected on that resonance's own growth, to ``edge_tolerance_hz``: another tongue in
   the same grid interval does not move them, so the stable gap between the two stays.
2. **Tongues between grid speeds.** Each sum-type resonance ``nu_p + nu_q = k f``
   (``p <= q``, ``1 <= k <= max_order``) whose detuning changes sign between two grid
   speeds where it is stable is searched by regula falsi on the detuning, two probes a
   round, until its tongue is found (then edges as in 1, and its peak) or the
   normal-form bound of :mod:`.tongues` shows that no tongue there reaches
   ``min_growth``. Difference-type meetings (``nu_p - nu_q = k f``) join multipliers
   of equal Krein signature when the energy is positive definite, which cannot
   destabilise, and are not searched; any tongue the grid sees is refined in 1 whatever
   its type.
3. **Tongues met on the way.** A probe unstable by a resonance that no search covers
   there starts that resonance's edge search.
4. Overlapping tongues, and gaps narrower than the edge tolerance between them, are
   merged.

The caller evaluates the speeds that all searches of all series ask for in one batch per
round (:func:`refine_all`; the sweep sends each batch to the run's executor). Searches
take points in order (runs first, then increasing order ``k``) while the budget lasts;
the result says how many candidates were checked and how many were left.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from enginemount.stability.branches import assign_branches, attach, track, unstable_pairs
from enginemount.stability.tongues import (
    Point,
    Resonance,
    Tongue,
    crossing,
    curvature_bound,
    grid_runs,
    runs_by_order,
    tongue,
)

__all__ = ["RefinedIntervals", "RefineOptions", "SeriesRefinement", "refine_all",
           "refine_intervals", "assign_branches"]


@dataclass(frozen=True)
class RefinedIntervals:
    """Instability intervals of one series, refined.

    Attributes
    ----------
    intervals : tuple of (lo_hz, hi_hz, peak_j)
        Sorted, disjoint; ``lo <= hi`` (an edge at the end of the grid is that grid
        speed); ``peak_j``: the largest growth of the resonances inside.
    points : int
        Extra Floquet points the refinement cost.
    candidates : int
        Collision candidates (resonance, order, grid interval) checked between grid
        speeds.
    skipped : int
        Candidates left unchecked when the budget ran out (the highest orders).
    resonances : tuple of tuple of (p, q, k)
        For each interval, the resonances whose tongues make it: mode numbers ``p <= q``
        (1-based, by ascending rigid-body frequency) and order ``k`` (``nu_p + nu_q = k
        f`` for a sum type).
    rounds : int
        Batches of points the refinement took (shared by every series of a sweep).
    """

    intervals: tuple
    points: int
    candidates: int
    skipped: int
    resonances: tuple = ()
    rounds: int = 0


@dataclass(frozen=True)
class RefineOptions:
    """How a series is refined (the sweep's keys of the same names).

    Attributes
    ----------
    edge_tolerance_hz : float
        Bisection tolerance of the edges, Hz.
    budget : int
        Most extra Floquet points.
    min_growth : float
        A tongue found between grid speeds is kept when its peak growth exceeds
        ``threshold + min_growth``.
    max_order : int
        Highest order ``k`` of the resonances searched between grid speeds.
    threshold : float
        A point is unstable where a growth exceeds ``threshold + error estimate``
        (1: the sweep; ``rho_max``: the optimiser's check).
    """

    edge_tolerance_hz: float = 1e-3
    budget: int = 2000
    min_growth: float = 1e-3
    max_order: int = 6
    threshold: float = 1.0


@dataclass
class _Task:
    gen: object
    crossing: bool
    pair: tuple = ()
    region: tuple = (0.0, 0.0)
    request: list | None = None
    outcome: object = None


class SeriesRefinement:
    """The searches of one series (see the module docstring).

    Parameters
    ----------
    speeds : ndarray, shape (m,)
        The grid, Hz, ascending.
    multipliers : ndarray, shape (m, 2n), complex
        The grid's multipliers, or its results where ``spectrum`` is given.
    errors : ndarray, shape (m,)
        Error estimates of the grid points.
    modes_hz : sequence of float
        Rigid-body frequencies (mean mass matrix): the branches, by ascending frequency.
    predicted : ndarray, shape (m, len(modes_hz)), optional
        Each branch's predicted Floquet frequency at each grid speed, Hz (the averaged
        system's, :func:`~enginemount.stability.rounds.averaged_frequencies`; default:
        the modes). Each grid speed's multipliers take the branches nearest these.
    spectrum : callable, optional
        ``spectrum(speeds, results) -> [(multipliers, kappa), ...]``: the multipliers
        of results with their Krein quantities (:func:`~.branches.krein_signatures`),
        which fix the sign of each one's frequency. Without it, each takes the value
        nearest its branch.
    options : RefineOptions
    frequency : callable, optional
        ``frequency(x) -> Hz``: the frequency of the coefficients (one over their period)
        at the coordinate ``x`` searched along; default ``x`` itself (the coordinate is
        the engine speed). A family of systems swept over another parameter
        (:mod:`enginemount.stability.family`) gives its own; every "Hz" above is then in
        the coordinate's unit, and the orders ``k`` count this frequency.
    """

    def __init__(self, speeds, multipliers, errors, modes_hz, *, predicted=None,
                 spectrum=None, options: RefineOptions = RefineOptions(), frequency=None):
        self.speeds = np.asarray(speeds, dtype=float)
        self.frequency = frequency
        self.rates = self.speeds if frequency is None else \
            np.array([float(frequency(x)) for x in self.speeds])
        self.modes = np.asarray(sorted(modes_hz), dtype=float)
        self.limit, self.tol = float(options.threshold), options.edge_tolerance_hz
        self.budget, self.min_growth = options.budget, options.min_growth
        self.max_order = options.max_order
        self.spent, self.covered = 0, 0
        self.spectrum = spectrum
        self.cache: dict[float, Point] = {}
        self.tasks: list[_Task] = []
        self.unbranched: list[Tongue] = []
        if self.modes.size == 0 or self.speeds.size == 0:
            # no rigid-body mode to put the multipliers on: the runs of unstable grid
            # speeds, as the grid gives them
            self.nu = np.zeros((self.speeds.size, 0))
            self.grid = []
            self.unbranched = grid_runs(self.speeds, multipliers, errors, self.limit)
            return
        pred = np.tile(self.modes, (self.speeds.size, 1)) if predicted is None else \
            np.where(np.isfinite(predicted), predicted, self.modes)
        kap = None
        if spectrum is not None:
            pairs = spectrum(self.speeds, list(multipliers))
            multipliers, kap = [b for b, _ in pairs], [k for _, k in pairs]
        att = track(multipliers, self.rates, pred, kap)
        self.nu = np.array([np.where(np.isfinite(a.nu), a.nu, self.modes) for a in att])
        self.grid = [self._make(float(f), a, float(e), float(r))
                     for f, a, e, r in zip(self.speeds, att, errors, self.rates, strict=True)]
        for p in self.grid:
            self.cache[p.f] = p
        inside = self._runs()
        self._crossings(inside)
        for t in self.tasks:
            self._step(t, None, first=True)

    # -- building the searches ------------------------------------------------------
    def _runs(self) -> set:
        """Edge searches of every resonance's runs of unstable grid speeds; returns the
        grid intervals inside one (both ends unstable by the same resonance)."""
        pairs = set()
        for pt in self.grid:
            pairs.update(pt.pairs)
        inside = set()
        m = len(self.grid)
        for p, q in sorted(pairs):
            probe = Resonance(p, q, 0, self.limit)
            flags = [probe.unstable(pt) for pt in self.grid]
            for i, i1, strict in runs_by_order(flags, [probe.order(pt) if flags[j] else 0
                                                        for j, pt in enumerate(self.grid)]):
                inside.update(range(i, i1))
                top = max(range(i, i1 + 1), key=lambda j: probe.growth(self.grid[j]))
                k = probe.order(self.grid[i]) if strict else \
                    int(round((self.nu[top, p] + self.nu[top, q]) / self.rates[top]))
                res = Resonance(p, q, k, self.limit, strict)
                gen = tongue(res, self.grid[i - 1] if i > 0 else None, self.grid[i],
                             self.grid[i1], self.grid[i1 + 1] if i1 + 1 < m else None,
                             self.tol, probe.growth(self.grid[top]))
                self.tasks.append(_Task(gen, False, (p, q), (self.grid[max(i - 1, 0)].f,
                                                             self.grid[min(i1 + 1, m - 1)].f)))
        return inside

    def _crossings(self, inside: set) -> None:
        found = []
        target = math.log(self.limit + self.min_growth)
        nb = self.modes.size
        curv = {(p, q): curvature_bound(self.speeds, self.nu[:, p] + self.nu[:, q])
                for p in range(nb) for q in range(p, nb)}
        for i in range(len(self.grid) - 1):
            a, b = self.grid[i], self.grid[i + 1]
            floor = 16 * max(a.err, b.err, 1e-13) * b.rate / (2 * np.pi)
            d_rate = (b.rate - a.rate) / (b.f - a.f)     # 1 where the coordinate is it
            for p in range(nb):
                for q in range(p, nb):
                    s_a, s_b = self.nu[i, p] + self.nu[i, q], self.nu[i + 1, p] + self.nu[i + 1, q]
                    error = 4 * max(curv[p, q][i], curv[p, q][i + 1]) * (b.f - a.f) ** 2 / 8 \
                        + floor
                    g = sorted((s_a / a.rate, s_b / b.rate))
                    ks = range(max(1, math.ceil(g[0])), min(self.max_order, math.floor(g[1])) + 1)
                    if not ks:
                        continue
                    if i in inside:
                        self.covered += len(ks)
                        continue
                    slope_s = (s_b - s_a) / (b.f - a.f)
                    slope = 1.5 * max(abs(slope_s / r - s * d_rate / r ** 2)
                                      for r, s in ((a.rate, s_a), (b.rate, s_b)))
                    for k in ks:
                        res = Resonance(p, q, k, self.limit)
                        if res.unstable(a) or res.unstable(b):
                            continue
                        found.append(((k, a.f, p, q), crossing(res, a, b, slope, target,
                                                              self.tol, error)))
        found.sort(key=lambda item: item[0])
        self.tasks.extend(_Task(gen, True, key[2:], (key[1], b.f))
                          for key, gen in found for b in [self.cache[self._next(key[1])]])

    def _next(self, f: float) -> float:
        return float(self.speeds[np.searchsorted(self.speeds, f, side="right")])

    def _spawn(self, pts) -> None:
        """A tongue met on the way (a probe unstable by a resonance that no search
        covers there: the grid saw neither it nor its crossing) gets its own edges."""
        known = sorted(self.cache)
        for pt in pts:
            for pair in pt.pairs:
                if any(t.pair == pair and t.region[0] <= pt.f <= t.region[1]
                       for t in self.tasks):
                    continue
                res = Resonance(*pair, int(round((pt.att.nu[pair[0]] + pt.att.nu[pair[1]])
                                                 / pt.rate)), self.limit)
                i = known.index(pt.f)
                left = next((self.cache[f] for f in reversed(known[:i])
                             if not res.unstable(self.cache[f])), None)
                right = next((self.cache[f] for f in known[i + 1:]
                              if not res.unstable(self.cache[f])), None)
                task = _Task(tongue(res, left, pt, pt, right, self.tol), False, pair,
                             (left.f if left else pt.f, right.f if right else pt.f))
                self._step(task, None, first=True)
                at = next((n for n, t in enumerate(self.tasks) if t.crossing),
                          len(self.tasks))
                self.tasks.insert(at, task)

    # -- driving --------------------------------------------------------------------
    def point(self, f: float, multipliers, error: float, kappa=None) -> Point:
        """A new speed's multipliers (with their Krein quantities) on the branches
        predicted there (each branch's frequency interpolated between the grid
        speeds)."""
        pred = np.array([np.interp(f, self.speeds, self.nu[:, c])
                         for c in range(self.modes.size)])
        rate = float(f) if self.frequency is None else float(self.frequency(f))
        return self._make(float(f), attach(np.asarray(multipliers), rate, pred, kappa),
                          float(error), rate)

    def _make(self, f: float, att, err: float, rate: float) -> Point:
        return Point(f, att, err, tuple(unstable_pairs(att, self.limit + max(err, 1e-10))),
                     None if self.frequency is None else rate)

    def _step(self, task: _Task, pts, first: bool = False) -> None:
        try:
            task.request = next(task.gen) if first else task.gen.send(pts)
        except StopIteration as stop:
            task.request, task.outcome = None, stop.value

    def _settle(self) -> None:
        moved = True
        while moved:
            moved = False
            for t in self.tasks:
                if t.request is not None and all(f in self.cache for f in t.request):
                    self._step(t, [self.cache[f] for f in t.request])
                    moved = True

    def requests(self) -> list[float]:
        """The new speeds this round, in order of priority, within the budget; a search
        refused is finished with what it has."""
        self._settle()
        new: dict[float, None] = {}
        for t in self.tasks:
            if t.request is None:
                continue
            need = [f for f in t.request if f not in self.cache and f not in new]
            if self.spent + len(new) + len(need) > self.budget:
                self._step(t, None)
                continue
            new.update(dict.fromkeys(need))
        self.spent += len(new)
        return list(new)

    def feed(self, speeds: Sequence[float], results: Sequence) -> None:
        """Points for speeds this series asked for (anything with ``multipliers`` and
        ``error_estimate``, and ``monodromy`` for a ``spectrum``)."""
        new = []
        spec = [(r.multipliers, None) for r in results] if self.spectrum is None else \
            self.spectrum(speeds, list(results))
        for f, r, (b, kap) in zip(speeds, results, spec, strict=True):
            new.append(self.point(f, b, r.error_estimate, kap))
            self.cache[new[-1].f] = new[-1]
        self._spawn(new)

    def result(self, rounds: int = 0) -> RefinedIntervals:
        """The intervals (merged where tongues overlap or leave a gap narrower than the
        edge tolerance: the handover between two tongues, each bisected to the
        tolerance) and the counts."""
        kept, checked, skipped = [], self.covered, 0
        for t in self.tasks:
            out = t.outcome
            if t.crossing:
                skipped += out == "skipped"
                checked += out != "skipped"
            if isinstance(out, Tongue) and (not t.crossing
                                            or out.peak - self.limit > self.min_growth):
                kept.append(out)
        kept.extend(self.unbranched)
        kept.sort(key=lambda tg: (tg.lo, tg.hi))
        merged: list[list] = []
        for tg in kept:
            r = tg.resonance
            who = () if r.p < 0 else ((r.p + 1, r.q + 1, r.k),)
            if merged and tg.lo <= merged[-1][1] + self.tol:   # a gap below the tolerance
                last = merged[-1]
                last[1], last[2] = max(last[1], tg.hi), max(last[2], tg.peak)
                last[3] = tuple(sorted({*last[3], *who}))
            else:
                merged.append([tg.lo, tg.hi, tg.peak, who])
        return RefinedIntervals(tuple((float(a), float(b), float(c)) for a, b, c, _ in merged),
                                self.spent, checked, skipped, tuple(m[3] for m in merged),
                                rounds)


def refine_all(series: Sequence[SeriesRefinement],
               evaluate: Callable[[list[tuple[int, float]]], list]) -> list[RefinedIntervals]:
    """Advance every series' searches together: each round, the speeds they all ask for
    go to ``evaluate([(series_index, speed), ...]) -> results`` as one batch."""
    rounds = 0
    while True:
        asks = [(s, f) for s, ser in enumerate(series) for f in ser.requests()]
        if not asks:
            break
        results = evaluate(asks)
        rounds += 1
        for s, ser in enumerate(series):
            mine = [(f, r) for (t, f), r in zip(asks, results, strict=True) if t == s]
            ser.feed([f for f, _ in mine], [r for _, r in mine])
    return [ser.result(rounds) for ser in series]


def refine_intervals(evaluate_many: Callable[[list[float]], list], speeds, multipliers,
                     errors, modes_hz, spectrum=None, **options) -> RefinedIntervals:
    """:class:`SeriesRefinement` of one series, ``evaluate_many(speeds) -> results``
    (anything with ``multipliers`` and ``error_estimate``) once per round; ``options``:
    the fields of :class:`RefineOptions`."""
    ser = SeriesRefinement(speeds, multipliers, errors, modes_hz, spectrum=spectrum,
                           options=RefineOptions(**options))
    return refine_all([ser], lambda asks: evaluate_many([f for _, f in asks]))[0]
