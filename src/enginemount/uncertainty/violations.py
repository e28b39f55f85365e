"""Which realisations of a design break its constraints: the check of a robust
optimisation (:mod:`enginemount.uncertainty.robust_design`), on any executor.

Each realisation (a parameter vector) is checked as the optimiser's verification checks
the nominal design (:mod:`enginemount.design.verify`), each check a second code path to
the NLP's rows:

- **stability**: the instability factor ``j`` by the adaptive Floquet engine at every
  speed of the check (batched, :func:`~enginemount.uncertainty.outputs.compute_samples`)
  breaks where ``j > rho_max + error estimate + 1e-9``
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

from enginemount.design.problem import DesignProblem
from enginemount.design.verify import (
    mean_mass_stiffness,
    mode_window_check,
    natural_frequencies,
    static_limit_check,
)
from enginemount.uncertainty.outputs import FAILURES, SampleTask, compute_samples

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


def compute_violations(model, values: np.ndarray, task: ViolationTask) -> dict:
    """The check of the realisations ``values`` (m, n_p), as arrays whose first axis is
    the realisation: ``j``, ``error`` (m, s); ``broken`` (m, families) bool; ``score``
    (m,); ``worst_speed_hz`` (m,) (NaN where stable); ``failed`` (m,); ``message``."""
    values = np.atleast_2d(np.asarray(values, dtype=float))
    m, problem = len(values), task.problem
    out = compute_samples(model, values, SampleTask(("instability_factor",), task.speeds_hz,
                                                    task.accuracy, task.method))
    j, err = out["j"], out["error"]
    rho = problem.rho_max
    bad_j = j > rho + err + 1e-9
    broken = np.zeros((m, len(FAMILIES)), dtype=bool)
    broken[:, 0] = np.any(bad_j, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        margin = (np.log(j) - np.log(rho)) / abs(np.log(rho))
    score = np.where(broken[:, 0], np.nanmax(np.where(bad_j, margin, -np.inf), axis=1), 0.0)
    worst = np.array([task.speeds_hz[int(np.nanargmax(r))] if b else np.nan
                      for r, b in zip(margin, broken[:, 0], strict=True)])
    messages = list(out["message"])
    failed = out["failed"].copy()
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
    return {"j": j, "error": err, "broken": broken, "score": score,
            "worst_speed_hz": worst, "failed": failed, "message": np.array(messages)}
