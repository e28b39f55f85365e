"""The solves of one mount optimisation (:func:`~enginemount.design.optimizer.
optimize_mounts`): the first round, then the outer loop from its best designs.

* **First round** (:func:`first_round`): ``starts: 1``, one local solve from the start
  (the LTI optimum with ``lti_presolve``, retried from the start if it fails);
  ``starts: N``, the start and ``N - 1`` Latin-hypercube points of the scaled box;
  ``starts: auto``, the global search of :mod:`enginemount.design.search` (the tied
  sub-space first, then a screened space-filling sample, the best polished), with the
  start design itself a candidate.
* **Outer loop** (:func:`settle`): the best first-round design (feasible first, by
  objective) goes through the outer loop: its stability between the design speeds is
  checked, the worst violating speeds are added, the NLP is solved again, until the
  check passes or ``rounds`` solves have run. A design found unstable between the grid
  speeds may end higher than the next first-round design: so the next one goes through
  the loop too (with the speeds added so far) while its first-round objective is lower
  than the best design that passed, by more than :data:`SAME_OBJECTIVE`, and while the
  best that passed is no local optimum (Ipopt did not converge there, or it is a design
  no solve from it improved on, such as a sub-space optimum), at most
  :data:`MAX_SETTLED` designs in all. The best that passed wins (else the lowest).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from enginemount.design.ipopt import solve_round
from enginemount.design.nlp import DesignNLP
from enginemount.design.result import LocalOptimum, SearchRecord, SubspaceRecord
from enginemount.design.search import (
    FEASIBLE_TOL,
    POLISH,
    POLISH_AFTER_SUBSPACE,
    SAME_OBJECTIVE,
    Candidate,
    SerialStarts,
    Space,
    SubspaceNLP,
    distinct,
    search_space,
    tied_space,
    violation,
)
from enginemount.design.verification import StabilityCheck
from enginemount.design.verify import added_speeds, mode_window_check, window_breaks

__all__ = ["Run", "Settled", "first_round", "settle", "latin_hypercube", "MAX_SETTLED"]

#: Most first-round designs taken through the outer loop.
MAX_SETTLED = 3


def latin_hypercube(lower, upper, count: int, seed: int = 0) -> np.ndarray:
    """``count`` points of a Latin hypercube in the box ``[lower, upper]`` (rows)."""
    rng = np.random.default_rng(seed)
    n = len(lower)
    u = (rng.permuted(np.tile(np.arange(count), (n, 1)), axis=1).T
         + rng.random((count, n))) / count
    return np.asarray(lower) + u * (np.asarray(upper) - np.asarray(lower))


class Run:
    """What the solves of one optimisation share (the context of its steps): the model,
    the problem, the NLP (which may switch to the windows on every candidate mode), the
    scaled start design ``x0``, its objective ``f0`` (the scale of the solves; 1 where it
    is not positive) and multipliers ``j0`` (per design speed, the NLP's discretisation),
    how the first round's solves run (``starts``, a
    :class:`~enginemount.design.search.SerialStarts`), the stability test
    (``stability``, a :class:`~enginemount.design.stability_test.StabilityTest`), and the
    iterations, history, labelled solves and wall time of every solve so far."""

    def __init__(self, model, problem, nlp, *, threads: int = 1, stability=None,
                 verify: bool = True, starts: SerialStarts | None = None):
        self.model, self.problem, self.nlp = model, problem, nlp
        self.threads, self.stability, self.verify = threads, stability, verify
        self.starts = starts or SerialStarts()
        speeds, weights = nlp.grid()
        self.x0 = nlp.dmap.to_x(nlp.dmap.start)
        f0 = nlp.evaluate(self.x0, speeds, weights)[0]
        self.f0 = f0 if np.isfinite(f0) and f0 > 0 else 1.0
        self.j0 = nlp.instability_factors(self.x0, problem.speeds_hz)
        self.iterations, self.history, self.solves = 0, [], []
        self.label = None                 # of the solves after a switch of the windows
        self.wall = 0.0

    def record(self, stats, label: str) -> None:
        self.iterations += int(stats.get("iter_count", 0))
        part = [float(np.exp(v)) * self.f0 for v in stats.get("iterations", {}).get("obj", [])]
        self.history += part
        self.solves.append((label + (f", {self.label}" if self.label else ""), len(part)))

    def solve(self, x, extra, label: str):
        speeds, weights = self.nlp.grid(extra)
        t0 = time.perf_counter()
        x, stats, status = solve_round(self.nlp, speeds, weights, x, self.f0,
                                       self.problem.max_iter)
        self.wall += time.perf_counter() - t0
        self.record(stats, label)
        return x, stats, status

    def measure(self, x, extra=()) -> tuple[float, float]:
        """``(objective, violation)`` of the scaled design ``x`` (clipped to the box) on
        the design speeds and ``extra``."""
        dm = self.nlp.dmap
        speeds, weights = self.nlp.grid(extra)
        f, g = self.nlp.evaluate(dm.to_x(np.clip(dm.to_d(x), dm.lower, dm.upper)), speeds,
                                 weights)
        return float(f), violation(self.nlp, g, len(speeds))

    def candidate(self, x, stats, status, source) -> Candidate:
        f, v = self.measure(x)
        return Candidate(np.asarray(x, float), f, v, status,
                         bool(stats.get("success", False)), source, stats)

    def switch_windows(self) -> None:
        """The NLP with every candidate mode held to the windows (design/windows.py)."""
        counts = dict(self.nlp.evaluations)
        self.nlp = DesignNLP(self.model, replace(self.nlp.problem, window_candidates=True),
                             threads=self.threads)
        for key, v in counts.items():
            self.nlp.evaluations[key] += v
        self.label = "windows on every candidate mode"


def first_round(run: Run, x_first):
    """The first round's designs, distinct, best first, and the search's record.

    Returns ``(candidates, local_optima, search)``: ``local_optima`` as
    :attr:`~enginemount.design.result.OptimizationResult.local_optima` (with ``starts >
    1`` or ``auto``), ``search`` a :class:`~enginemount.design.result.SearchRecord`
    (None for one start).
    """
    starts = run.problem.starts
    if starts == "auto":
        return _global(run, x_first)
    if starts > 1:
        return _multi(run, x_first)
    inits = (x_first, run.x0) if run.problem.lti_presolve else (x_first,)
    for i, x_init in enumerate(inits):
        # from the LTI optimum; if that fails, once more from the start
        x, stats, status = run.solve(x_init, (), "round 1" + (", from the start" if i else ""))
        if stats.get("success", False):
            break
    return [run.candidate(x, stats, status, "round 1")], (), None


def _optima(dm, candidates) -> tuple:
    """The :class:`~enginemount.design.result.LocalOptimum` of each candidate that a
    solve ended at."""
    return tuple(LocalOptimum(np.clip(dm.to_d(c.x), dm.lower, dm.upper), c.objective,
                              c.status)
                 for c in candidates if c.status != "point" and not c.kept)


def _multi(run, x_first):
    """``starts: N``: the start and ``N - 1`` Latin-hypercube points, each solved."""
    dm = run.nlp.dmap
    lo, hi = dm.to_x(dm.lower), dm.to_x(dm.upper)
    points = [x_first] + list(latin_hypercube(lo, hi, run.problem.starts - 1))
    speeds, weights = run.nlp.grid()
    t0 = time.perf_counter()
    out = run.starts.solve(run.nlp, speeds, weights, points, run.f0)
    run.wall += time.perf_counter() - t0
    found = []
    for k, (x, stats, status) in enumerate(out):
        run.record(stats, f"start {k + 1}")
        found.append(run.candidate(x, stats, status, f"start {k + 1}"))
    cands = distinct(found, lo, hi)
    return cands, _optima(dm, cands), SearchRecord(run.problem.starts, len(points))


def _subspace(run, t0):
    """The tied sub-space searched first (:func:`~enginemount.design.search.
    tied_space`): ``(record, pool)``, its :class:`~enginemount.design.result.
    SubspaceRecord` and its optima as designs of the full space; ``(None, [])`` where
    the design is not per mount."""
    space = tied_space(run.problem)
    if space is None:
        return None, []
    speeds, weights = run.nlp.grid()
    sub = SubspaceNLP(run.nlp, space, run.model)
    found, rec, runs = search_space(Space(sub, speeds, weights, run.f0, run.starts),
                                    sub.dmap.to_x(sub.dmap.start), polish=POLISH,
                                    label="sub-space ")
    for label, stats, _ in runs:
        run.record(stats, label)
    optima = [c for c in found if c.status != "point" and not c.kept]
    record = SubspaceRecord(rec["variables"], rec["sample"], rec["feasible_in_sample"],
                            rec["polished"], tuple(sub.dmap.names), time.perf_counter() - t0,
                            _optima(sub.dmap, optima))
    pool = [Candidate(sub.to_full(c.x), c.objective, c.violation, "point", False,
                      f"sub-space optimum {k + 1} (every mount equal)")
            for k, c in enumerate(optima)]
    return record, pool


def _global(run, x_first):
    """``starts: auto`` (:mod:`enginemount.design.search`)."""
    nlp = run.nlp
    dm = nlp.dmap
    speeds, weights = nlp.grid()
    t0 = time.perf_counter()
    subspace, pool = _subspace(run, t0)
    t1 = time.perf_counter()
    found, rec, runs = search_space(Space(nlp, speeds, weights, run.f0, run.starts), x_first,
                                    pool=pool,
                                    polish=POLISH_AFTER_SUBSPACE if pool else POLISH)
    for label, stats, _ in runs:
        run.record(stats, label)
    f_start, v_start = run.measure(run.x0)
    # the start design is a candidate of its own, never marked polished (as Ipopt from
    # it is the first local solve where x_first is the start: the outer loop may solve
    # from it once more, to the same end)
    start = Candidate(run.x0, f_start, v_start, "point", False, "the start design")
    cands = distinct(found + [start], dm.to_x(dm.lower), dm.to_x(dm.upper))
    record = SearchRecord("auto", rec["polished"] + (0 if subspace is None
                                                     else subspace.polished),
                          rec["variables"], rec["sample"], rec["feasible_in_sample"],
                          rec["polished"], time.perf_counter() - t1, subspace)
    run.wall += time.perf_counter() - t0
    return cands, _optima(dm, found), record


@dataclass(frozen=True)
class Settled:
    """A first-round design after the outer loop (:func:`settle`).

    ``candidate`` is where it began; ``x``, ``stats``, ``status`` of its last solve;
    ``ok`` a usable design (converged, or a feasible design no solve improved on);
    ``rounds`` NLP solves of its outer loop; ``check`` the stability check of ``x`` (None
    without verification); ``passed`` ``ok`` and stable between the design speeds;
    ``objective`` on the design speeds; ``extra`` the speeds added when it ended;
    ``first_check`` the check of the candidate's own design, if made; ``note`` what the
    message should say (a kept design)."""

    candidate: Candidate
    x: np.ndarray
    stats: dict
    status: str
    ok: bool
    rounds: int
    check: StabilityCheck | None
    passed: bool
    objective: float
    extra: tuple
    first_check: StabilityCheck | None = None
    note: str = ""

    def rank(self) -> tuple:
        return (not self.passed, not self.ok, self.objective)

    @property
    def converged(self) -> bool:
        """Whether Ipopt converged at ``x`` (not a kept design)."""
        return bool(self.stats.get("success", False)) and not self.note

    @property
    def settled(self) -> bool:
        """Passed, and a local optimum of the space (Ipopt converged there): the outer
        loop need not try designs of the first round that are no lower."""
        return self.passed and self.converged


def settle(run: Run, candidates) -> tuple[Settled, list]:
    """The outer loop from the first round's best designs (module docstring): the best
    :class:`Settled` and every one made, in order."""
    pool = [c for c in candidates if c.feasible] or list(candidates[:1])
    extra, done, best = [], [], None
    for c in pool:
        if best is not None:
            if len(done) >= MAX_SETTLED:
                break
            if best.settled and c.objective >= best.objective * (1 - SAME_OBJECTIVE):
                break
        s = _outer_loop(run, c, extra)
        done.append(s)
        if best is None or s.rank() < best.rank():
            best = s
    return best, done


def _continued(run, c: Candidate, extra):
    """A solve from the first-round design ``c`` (a design no solve started from, or
    with speeds added since): ``(x, stats, status, ok, note)``; ``c`` itself is kept if
    the solve ends higher or infeasible while ``c`` is feasible."""
    label = f"from {c.source}" if c.status == "point" else c.source
    x, stats, status = run.solve(c.x, extra, label + (", speeds added" if extra else ""))
    f_new, v_new = run.measure(x, extra)
    f_c, v_c = run.measure(c.x, extra)
    if v_c <= FEASIBLE_TOL and (v_new > FEASIBLE_TOL or f_new > f_c * (1 + 1e-9)):
        return c.x, stats, status, True, (f"; the design is {c.source} itself: Ipopt from "
                                          f"it ended higher ({status})")
    return x, stats, status, bool(stats.get("success", False)), ""


def _windows_break(model, values, problem) -> bool:
    """Whether the design's dominant mode (the verification's,
    :func:`~enginemount.design.verify.mode_window_check`) is outside a frequency window
    of ``problem``. Its energy fraction is not asked: the blend bounds it conservatively."""
    if not any(w.framed for w in problem.mode_windows):
        return False
    rows = mode_window_check(model, values, problem)[0]
    return any(window_breaks(w, r.frequency_hz, r.energy_fraction)[0]
               for w, r in zip(problem.mode_windows, rows, strict=True))


def _outer_loop(run: Run, c: Candidate, extra: list) -> Settled:
    """The outer loop from ``c`` (module docstring); ``extra`` grows in place."""
    x, stats, status, ok, note = c.x, c.stats, c.status, c.converged or bool(c.kept), c.kept
    if (c.status == "point" and not c.kept) or extra:
        # a design no solve started from (a sub-space optimum), or speeds added since
        x, stats, status, ok, note = _continued(run, c, extra)
    rounds, check, first = 1, None, None
    at_start = x is c.x                  # still the candidate's own design
    dm = run.nlp.dmap
    while run.verify and ok:
        values = dm.values(np.clip(dm.to_d(x), dm.lower, dm.upper))
        if not run.nlp.problem.window_candidates and _windows_break(run.model, values,
                                                                    run.problem):
            # the blend met a window that the verified mode breaks: once more, warm, with
            # every candidate mode held to the windows (design/windows.py)
            run.switch_windows()
        elif rounds >= run.problem.rounds:
            break
        else:
            check = run.stability(values)
            first = check if at_start else first
            new = added_speeds(check, run.problem.rho_max, run.nlp.grid(extra)[0])
            if not new:
                break
            extra += new
        rounds += 1
        check = None                     # a check belongs to the design it was made of
        for i, x_init in enumerate((x, run.x0)):
            # warm start from the last optimum; if that round fails (the added speeds
            # may cut it off from every feasible point nearby), once more from the start
            x, stats, status = run.solve(x_init, extra, f"round {rounds}"
                                         + (", from the start" if i else "")
                                         + ("" if c.source == "round 1" else
                                            f", from {c.source}"))
            if stats.get("success", False):
                break
        ok, note, at_start = bool(stats.get("success", False)), "", False
    values = dm.values(np.clip(dm.to_d(x), dm.lower, dm.upper))
    if run.verify and check is None:
        check = run.stability(values)
        first = check if at_start else first
    passed = ok and (check is None or check.passes(run.problem.rho_max))
    return Settled(c, x, stats, status, ok, rounds, check, passed, run.measure(x)[0],
                   tuple(extra), first, note)
