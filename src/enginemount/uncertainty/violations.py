"""Which realisations of a design break its constraints: the check of a robust
optimisation (:mod:`enginemount.uncertainty.robust_design`), on any executor.

Each realisation (a parameter vector) is checked as the optimiser's verification checks
the nominal design (:mod:`enginemount.design.verify`), each check a second code path to
the NLP's rows:

- **stability**: the instability factor ``j`` by the adaptive Floquet engine at every
  speed of the check (batched, :func:`~enginemount.uncertainty.outputs.floquet_parts`),
  and between them where the sweep's refinement finds ``j > rho_max``
  (:func:`~enginemount.design.between.between_points`, as the nominal
  verification refines), breaks where ``j > rho_max + error estimate + 1e-9``
  (:meth:`~enginemount.design.verification.StabilityCheck.passes`);
- **static limits**: :func:`~enginemount.design.verify.static_limit_check`;
- **mode windows**: :func:`~enginemount.design.verify.mode_window_check`;
- **natural frequencies**: the bounds on every undamped natural frequency.

A realisation's ``score`` is its worst violation in the units of each constraint's margin
(stability: ``(log j - log rho_max) / |log rho_max|``; a static deflection: ``|d| / max -
1``; a window or frequency bound: the relative distance outside it; an energy fraction:
its shortfall), 0 where it holds every constraint. A realisation that cannot be analysed
breaks them (score infinite) and says why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.design.between import Between, between_points
from enginemount.design.problem import DesignProblem
from enginemount.design.verify import (
    mean_mass_stiffness,
    mode_window_check,
    natural_frequencies,
    static_limit_check,
)
from enginemount.uncertainty.outputs import FAILURES, floquet_parts, grid_arrays

__all__ = ["ViolationTask", "compute_violations", "FAMILIES"]

#: The constraint families a realisation may break, in the order of ``broken``.
FAMILIES = ("stability", "static_limits", "mode_windows", "natural_frequencies")


@dataclass(frozen=True)
class ViolationTask:
    """What every block checks: the problem's constraints, the speeds of ``j``, the
    Floquet accuracy and method."""

    problem: DesignProblem
    speeds_hz: tuple
    accuracy: float
    method: str = "gauss16"


def _window_score(w, f: float, e: float) -> float:
    out = 0.0
    if w.min_hz is not None:
        out = max(out, (w.min_hz - f) / w.min_hz)
    if w.max_hz is not None:
        out = max(out, (f - w.max_hz) / w.max_hz)
    if w.min_fraction is not None:
        out = max(out, w.min_fraction - e)
    return out


def _design_scores(model, v, problem: DesignProblem) -> tuple[list, float]:
    """``(broken static, windows, natural)`` and their worst score for one realisation."""
    f_low = min(problem.speeds_hz)
    mean = mean_mass_stiffness(model, v, f_low)
    score, broken = 0.0, [False, False, False]
    rows, ok = static_limit_check(model, v, problem, mean)
    if not ok:
        broken[0] = True
        score = max([score] + [np.inf if r.error else abs(r.deflection_m) / r.max_m - 1
                               for r in rows if not r.ok])
    if problem.mode_windows:
        rows, ok = mode_window_check(model, v, problem, mean)
        if not ok:
            broken[1] = True
            score = max([score] + [_window_score(w, r.frequency_hz, r.energy_fraction)
                                   for w, r in zip(problem.mode_windows, rows, strict=True)])
    if problem.natural_frequency_bounds_hz is not None:
        nat = natural_frequencies(model, v, f_low, mean)
        lo, hi = problem.natural_frequency_bounds_hz
        s = max(0.0 if lo is None else (lo - nat.min()) / lo,
                0.0 if hi is None else (nat.max() - hi) / hi)
        if s > 1e-6:
            broken[2] = True
            score = max(score, s)
    return broken, score


def _between(model, values, parts, task: ViolationTask, messages: list):
    """:func:`between_points` of the block, one realisation at a time where the block's
    refinement fails (a realisation whose refinement fails gets its message and no grid
    results: it fails)."""
    kw = {"rho_max": task.problem.rho_max, "accuracy": task.accuracy, "method": task.method}
    try:
        return between_points(model, values, task.speeds_hz, parts, **kw)
    except FAILURES:
        pass
    points, spent, skipped = [], [], []
    for i, v in enumerate(values):
        try:
            one = between_points(model, v[None], task.speeds_hz, [parts[i]], **kw)
        except FAILURES as exc:
            one = Between([[]], (0,), (0,))
            parts[i], messages[i] = None, f"refinement between speeds: {exc}"
        points += one.points
        spent += one.spent
        skipped += one.skipped
    return Between(points, tuple(spent), tuple(skipped))


def compute_violations(model, values: np.ndarray, task: ViolationTask) -> dict:
    """The check of the realisations ``values`` (m, n_p), as arrays whose first axis is
    the realisation: ``j``, ``error`` (m, s) at the speeds; ``j_between``,
    ``error_between``, ``speed_between_hz`` (m,) the largest ``j`` found between them
    (NaN: none), its error estimate and speed; ``beyond_between`` (m,) whether one of
    those breaks ``rho_max``; ``refine_skipped`` (m,) the refinement's candidates left
    unchecked when its budget ran out; ``broken`` (m, families) bool; ``score`` (m,);
    ``worst_speed_hz`` (m,) (NaN where stable); ``failed`` (m,); ``message``."""
    values = np.atleast_2d(np.asarray(values, dtype=float))
    m, problem, rho = len(values), task.problem, task.problem.rho_max
    parts, messages = floquet_parts(model, values, task)
    found = _between(model, values, parts, task, messages)
    extra = found.points
    j, err, _ = grid_arrays(parts, len(task.speeds_hz))
    jb, eb, fb = np.full(m, np.nan), np.full(m, np.nan), np.full(m, np.nan)
    beyond = np.array([any(a > rho + e + 1e-9 for _, a, e in x) for x in extra], dtype=bool)
    broken = np.zeros((m, len(FAMILIES)), dtype=bool)
    score, worst = np.zeros(m), np.full(m, np.nan)
    for i in range(m):
        pts = [(f, a, e) for f, a, e in zip(task.speeds_hz, j[i], err[i], strict=True)]
        if extra[i]:
            k = int(np.argmax([a for _, a, _ in extra[i]]))
            fb[i], jb[i], eb[i] = extra[i][k]
            pts += extra[i]
        bad = [(f, (np.log(a) - np.log(rho)) / abs(np.log(rho))) for f, a, e in pts
               if a > rho + e + 1e-9]
        if bad:
            broken[i, 0] = True
            worst[i], score[i] = max(bad, key=lambda b: b[1])
    failed = np.array([part is None for part in parts])
    for i, v in enumerate(values):
        if failed[i]:
            continue
        try:
            flags, s = _design_scores(model, v, problem)
        except FAILURES as exc:
            failed[i], messages[i] = True, f"checks: {exc}"
            continue
        broken[i, 1:] = flags
        score[i] = max(score[i], s)
    broken[failed] = True
    score[failed] = np.inf
    return {"j": j, "error": err, "j_between": jb, "error_between": eb,
            "speed_between_hz": fb, "beyond_between": beyond,
            "refine_skipped": np.array(found.skipped, dtype=int), "broken": broken,
            "score": score, "worst_speed_hz": worst, "failed": failed,
            "message": np.array(messages, dtype=str)}
