"""Unstable intervals between grid speeds: edges by bisection, and the parametric
resonances a coarse grid steps over.

A sweep's grid shows an instability only where a grid speed falls inside it. Two things
are refined here, each by bisection with one Floquet point per step:

1. **Edges.** Every run of unstable grid speeds has its edges bisected between the last
   stable and the first unstable speed, to ``edge_tolerance_hz``.
2. **Collisions between grid speeds.** A parametric resonance opens where two
   multipliers meet on the unit circle. Each multiplier is tracked from speed to speed by
   its Floquet frequency (its argument, unwrapped onto the rigid-body mode it belongs to,
   the Campbell diagram's assignment), and the sum-type condition
   ``g = (nu_p + nu_q) / f = k`` (integer ``k``; ``p = q`` is the principal resonance, a
   pair meeting at +1 or -1, i.e. an argument crossing 0 or pi) is checked at both ends
   of every grid interval. Where ``g`` crosses an integer, the crossing is bisected on
   the sign of ``g - k``; a speed found unstable on the way is an instability interval,
   whose edges are bisected as in 1. Difference-type meetings (``nu_p - nu_q = k f``)
   join multipliers of equal Krein signature when the energy is positive definite
   (mounts on an engine), which cannot destabilise, and are not searched.

Candidates are taken in increasing order ``k`` (low orders open the widest tongues) until
the budget of extra points is spent; the result says how many were checked and skipped.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["RefinedIntervals", "refine_intervals", "floquet_frequencies_at", "assign_branches"]


@dataclass(frozen=True)
class RefinedIntervals:
    """Instability intervals of one series, refined.

    Attributes
    ----------
    intervals : tuple of (lo_hz, hi_hz, peak_j)
        Sorted, disjoint; ``lo < hi`` (an edge at the end of the grid is that grid speed).
    points : int
        Extra Floquet points the refinement cost.
    candidates : int
        Collision candidates checked between grid speeds.
    skipped : int
        Candidates left unchecked when the budget ran out (the highest orders).
    """

    intervals: tuple
    points: int
    candidates: int
    skipped: int


def assign_branches(theta: np.ndarray, f: float, modes: np.ndarray):
    """Pair folded Floquet frequencies ``theta`` (Hz, in [0, f/2]) one to one with
    ``modes`` (least total distance), each unwrapped by a sign and whole multiples of the
    speed ``f`` to its branch nearest its mode. Returns ``(rows, cols, values)``:
    ``theta[rows[i]]`` belongs to ``modes[cols[i]]`` with unwrapped value ``values[i]``."""
    k = np.round((modes[None, :] - theta[:, None]) / f)
    plus = theta[:, None] + k * f
    k2 = np.round((modes[None, :] + theta[:, None]) / f)
    minus = -theta[:, None] + k2 * f
    cand = np.where(np.abs(plus - modes) <= np.abs(minus - modes), plus, minus)
    rows, cols = linear_sum_assignment(np.abs(cand - modes[None, :]))
    return rows, cols, np.abs(cand[rows, cols])


def floquet_frequencies_at(b: np.ndarray, f: float, modes: np.ndarray) -> np.ndarray:
    """Floquet frequency (Hz) of each rigid-body mode at speed ``f``: the upper-half-plane
    multipliers ``b`` assigned to ``modes`` by :func:`assign_branches`; NaN for a mode
    left without a multiplier."""
    up = b[b.imag >= 0]
    rows, cols, values = assign_branches(np.abs(np.angle(up)) / (2 * np.pi) * f, f, modes)
    out = np.full(modes.size, np.nan)
    out[cols] = values
    return out


def _peak(ev, lo: float, hi: float, tol: float, best: float) -> float:
    """Largest ``j`` on [lo, hi] by golden-section search (``j`` is one bump in a
    tongue), at least ``best``."""
    g = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    jc, jd = ev(c)[0], ev(d)[0]
    while b - a > tol / 10:
        if jc >= jd:
            b, d, jd = d, c, jc
            c = b - g * (b - a)
            jc = ev(c)[0]
        else:
            a, c, jc = c, d, jd
            d = a + g * (b - a)
            jd = ev(d)[0]
    return max(best, jc, jd)


def _g(nu: np.ndarray, f: float) -> np.ndarray:
    """``(nu_p + nu_q) / f`` for all pairs p <= q, then ``(nu_q - nu_p) / f`` for p < q,
    flattened."""
    iu = np.triu_indices(nu.size)
    iv = np.triu_indices(nu.size, 1)
    return np.concatenate([(nu[iu[0]] + nu[iu[1]]) / f, np.abs(nu[iv[1]] - nu[iv[0]]) / f])


def refine_intervals(evaluate: Callable[[float], tuple[float, bool, np.ndarray]],
                     speeds: np.ndarray, j: np.ndarray, unstable: np.ndarray,
                     multipliers: np.ndarray, modes_hz, edge_tolerance_hz: float = 1e-3,
                     budget: int = 2000, min_growth: float = 1e-3) -> RefinedIntervals:
    """Refined instability intervals of one series (see the module docstring).

    Parameters
    ----------
    evaluate : callable
        ``evaluate(f) -> (j, unstable, multipliers)`` at speed ``f`` (Hz).
    speeds, j, unstable : ndarray, shape (m,)
        The grid and its results.
    multipliers : ndarray, shape (m, 2n)
    modes_hz : sequence of float
        Rigid-body frequencies (mean mass matrix), for tracking the multipliers.
    edge_tolerance_hz : float
    budget : int
        Most extra Floquet points.
    min_growth : float
        An interval found between grid speeds is kept when its peak ``j - 1`` (refined
        by a bounded search) exceeds this; runs of unstable grid speeds are always kept.
    """
    modes = np.asarray(sorted(modes_hz), dtype=float)
    spent = [0]
    seen: dict[float, tuple[float, bool, np.ndarray]] = {}

    def ev(f):
        f = float(f)
        if f not in seen:
            seen[f] = evaluate(f)
            spent[0] += 1
        return seen[f]

    def edge(stable_f, unstable_f):
        a, b = stable_f, unstable_f
        while abs(b - a) > edge_tolerance_hz and spent[0] < budget:
            m = 0.5 * (a + b)
            if ev(m)[1]:
                b = m
            else:
                a = m
        return 0.5 * (a + b)

    found = []
    # 1. runs of unstable grid speeds
    i = 0
    while i < speeds.size:
        if not unstable[i]:
            i += 1
            continue
        i1 = i
        while i1 + 1 < speeds.size and unstable[i1 + 1]:
            i1 += 1
        lo = speeds[i] if i == 0 else edge(speeds[i - 1], speeds[i])
        hi = speeds[i1] if i1 == speeds.size - 1 else edge(speeds[i1 + 1], speeds[i1])
        found.append([lo, hi, float(j[i:i1 + 1].max())])
        i = i1 + 1
    # 2. collisions between stable grid speeds
    candidates = []
    if modes.size and speeds.size > 1:
        # tracked by continuity: each speed's multipliers onto the previous speed's
        # Floquet frequencies (the modes where those are missing)
        nu = [floquet_frequencies_at(multipliers[0], speeds[0], modes)]
        for i in range(1, speeds.size):
            ref = np.where(np.isfinite(nu[-1]), nu[-1], modes)
            nu.append(floquet_frequencies_at(multipliers[i], speeds[i], ref))
        for i in range(speeds.size - 1):
            if unstable[i] or unstable[i + 1]:
                continue
            ga, gb = _g(nu[i], speeds[i]), _g(nu[i + 1], speeds[i + 1])
            for pair, (x, y) in enumerate(zip(ga, gb, strict=True)):
                if not (np.isfinite(x) and np.isfinite(y)):
                    continue
                lo_k, hi_k = sorted((x, y))
                for k in range(int(np.ceil(lo_k)), int(np.floor(hi_k)) + 1):
                    if k >= 1:
                        candidates.append((k, i, pair))
    candidates.sort()
    checked = 0
    for k, i, pair in candidates:
        if spent[0] >= budget:
            break
        a, b = float(speeds[i]), float(speeds[i + 1])
        if any(lo <= a and b <= hi for lo, hi, _ in found):
            checked += 1
            continue
        checked += 1
        nu_a = nu[i]
        ha = _g(nu_a, a)[pair] - k
        while b - a > edge_tolerance_hz and spent[0] < budget:
            m = 0.5 * (a + b)
            jm, um, bm = ev(m)
            if um:
                lo = edge(a, m)
                hi = edge(b, m)
                peak = _peak(ev, lo, hi, edge_tolerance_hz,
                             max(seen[x][0] for x in seen if lo <= x <= hi) if any(
                                 lo <= x <= hi for x in seen) else jm)
                if peak - 1 > min_growth:
                    found.append([lo, hi, float(peak)])
                break
            nu_m = floquet_frequencies_at(bm, m, np.where(np.isfinite(nu_a), nu_a, modes))
            hm = _g(nu_m, m)[pair] - k
            if not np.isfinite(hm):
                break
            if np.sign(hm) == np.sign(ha):
                a, ha, nu_a = m, hm, nu_m
            else:
                b = m
    # merge overlaps
    found.sort()
    merged = []
    for lo, hi, pk in found:
        if merged and lo <= merged[-1][1] + edge_tolerance_hz:
            merged[-1][1] = max(merged[-1][1], hi)
            merged[-1][2] = max(merged[-1][2], pk)
        else:
            merged.append([lo, hi, pk])
    return RefinedIntervals(tuple((float(a), float(b), float(c)) for a, b, c in merged),
                            spent[0], checked, len(candidates) - checked)
