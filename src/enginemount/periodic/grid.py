"""The step grid of one period: equal steps between breakpoints.

A time-stepping method keeps its order only where the coefficients are smooth inside
each step. A coefficient that jumps (a square wave, a switch) or kinks inside a step
costs the method its order (Gauss-Legendre converges at first order through a jump), so
the steps are aligned to the declared breakpoints (:attr:`PeriodicSystem.breakpoints
<enginemount.periodic.system.PeriodicSystem.breakpoints>`): the period is cut into
pieces at them, and each piece gets equal steps, as many as its share of the period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

__all__ = ["StepRun", "step_runs", "check_breakpoints"]


@dataclass(frozen=True)
class StepRun:
    """``count`` equal steps of length ``h`` (s) from ``start`` (s)."""

    start: float
    h: float
    count: int

    def node_times(self, nodes: np.ndarray, first: int = 0, count: int | None = None):
        """Times of the ``nodes`` (fractions of a step, shape (s,)) of steps
        ``first .. first + count - 1`` of this run, step by step: shape (count * s,)."""
        count = self.count - first if count is None else count
        k = np.arange(first, first + count)
        return (self.start + (k[:, None] + nodes[None, :]) * self.h).ravel()


def check_breakpoints(breakpoints, period: float) -> tuple[float, ...]:
    """The breakpoints as a sorted tuple of distinct times in ``(0, period)``.

    Times are taken modulo the period (``0`` and ``period`` themselves are always step
    boundaries and are dropped); ValueError names a time that is not finite.
    """
    if breakpoints is None:
        return ()
    values = np.atleast_1d(np.asarray(breakpoints, dtype=float)).ravel()
    if not np.isfinite(values).all():
        raise ValueError(f"`breakpoints` must be finite times in s, got {values.tolist()}")
    wrapped = np.mod(values, period)
    tol = 1e-12 * period
    kept = sorted({float(t) for t in wrapped if tol < t < period - tol})
    out: list[float] = []
    for t in kept:
        if not out or t - out[-1] > tol:
            out.append(t)
    return tuple(out)


@lru_cache(maxsize=4096)
def _runs(period: float, breakpoints: tuple[float, ...], steps: int) -> tuple[StepRun, ...]:
    edges = np.array([0.0, *breakpoints, period])
    if len(edges) == 2:
        return (StepRun(0.0, period / steps, steps),)
    lengths = np.diff(edges)
    ideal = steps * lengths / period
    counts = np.maximum(1, np.floor(ideal)).astype(int)
    spare = steps - int(counts.sum())
    if spare > 0:
        order = np.argsort(-(ideal - np.floor(ideal)), kind="stable")
        counts[order[:spare]] += 1
    return tuple(StepRun(float(a), float(L / k), int(k))
                 for a, L, k in zip(edges[:-1], lengths, counts, strict=True))


def step_runs(period: float, breakpoints: tuple[float, ...], steps: int) -> list[StepRun]:
    """``steps`` steps over ``[0, period]``, cut at ``breakpoints`` (sorted, in
    ``(0, period)``): one :class:`StepRun` per piece, its count the piece's share of
    ``steps`` (largest remainders, at least 1 each; so the total is ``steps``, or the
    number of pieces if that is larger).

    >>> [(r.start, r.h, r.count) for r in step_runs(4.0, (1.0,), 8)]
    [(0.0, 0.5, 2), (1.0, 0.5, 6)]
    """
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"`steps` must be >= 1, got {steps}")
    return list(_runs(float(period), tuple(breakpoints), steps))   # cached: pure


def total_steps(runs: list[StepRun]) -> int:
    """Steps of all runs."""
    return int(math.fsum(r.count for r in runs))
