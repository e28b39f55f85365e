"""The Campbell assignment: each multiplier of a sweep point on the branch of a rigid-body
mode, and the resonances (branch pairs) that a point is unstable by.

A multiplier ``b`` at speed ``f`` gives its Floquet frequency ``arg(b) f / 2 pi`` only up
to a sign and whole multiples of ``f``. Each speed's multipliers in the upper half plane
are paired one to one with predicted branch frequencies (the rigid-body modes at the
first speed, the previous speed's frequencies after), least total distance, each taking
the value nearest its prediction. A pair of real multipliers (a principal resonance open
at +1 or -1) has one more multiplier than branches: the one left over joins the branch
whose multiplier lies nearest in argument, so a branch's growth is that of its whole
cluster.

The pairing is a linear assignment, solved here by the shortest augmenting path method
(:func:`linear_assignment`, the O(n^3) Hungarian method with potentials) rather than
``scipy.optimize.linear_sum_assignment``: importing ``scipy.optimize`` costs half a second
of a sweep's start, for six by six problems.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["linear_assignment", "assign_branches", "floquet_frequencies_at", "Attached",
           "attach", "track", "unstable_pairs"]


def linear_assignment(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of a least-cost one-to-one assignment of ``cost`` (r, c), as
    ``scipy.optimize.linear_sum_assignment`` returns them: ``min(r, c)`` pairs, rows
    ascending."""
    cost = np.asarray(cost, dtype=float)
    if cost.shape[0] > cost.shape[1]:
        cols, rows = linear_assignment(cost.T)
        order = np.argsort(rows)
        return rows[order], cols[order]
    n, m = cost.shape
    u, v = np.zeros(n + 1), np.zeros(m + 1)
    owner = np.zeros(m + 1, dtype=int)          # owner[j]: row (1-based) of column j
    way = np.zeros(m + 1, dtype=int)
    for i in range(1, n + 1):
        owner[0], j0 = i, 0
        minv = np.full(m + 1, np.inf)
        used = np.zeros(m + 1, dtype=bool)
        while True:
            used[j0] = True
            i0 = owner[j0]
            free = ~used[1:]
            cur = cost[i0 - 1] - u[i0] - v[1:]
            better = free & (cur < minv[1:])
            minv[1:][better] = cur[better]
            way[1:][better] = j0
            cand = np.where(free, minv[1:], np.inf)
            j1 = int(np.argmin(cand)) + 1
            delta = cand[j1 - 1]
            u[owner[used]] += delta
            v[used] -= delta
            minv[~used] -= delta
            j0 = j1
            if owner[j0] == 0:
                break
        while j0:
            j1 = way[j0]
            owner[j0] = owner[j1]
            j0 = j1
    cols = np.flatnonzero(owner[1:])
    rows = owner[1:][cols] - 1
    order = np.argsort(rows)
    return rows[order], cols[order]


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
    rows, cols = linear_assignment(np.abs(cand - modes[None, :]))
    return rows, cols, np.abs(cand[rows, cols])


def floquet_frequencies_at(b: np.ndarray, f: float, modes: np.ndarray) -> np.ndarray:
    """Floquet frequency (Hz) of each rigid-body mode at speed ``f``: the upper-half-plane
    multipliers ``b`` assigned to ``modes`` by :func:`assign_branches`; NaN for a mode
    left without a multiplier."""
    return attach(b, f, modes).nu


@dataclass(frozen=True)
class Attached:
    """The multipliers of one point on the branches.

    Attributes
    ----------
    nu : ndarray, shape (nb,)
        Floquet frequency of each branch, Hz (NaN: no multiplier).
    growth : ndarray, shape (nb,)
        Largest modulus of the branch's cluster (its multiplier and those left over
        that lie nearest it in argument); NaN without a multiplier.
    size : ndarray of int, shape (nb,)
        Multipliers in the cluster.
    modulus, angle : ndarray, shape (nb,)
        Modulus and argument (rad, in [0, pi]) of the branch's own multiplier.
    """

    nu: np.ndarray
    growth: np.ndarray
    size: np.ndarray
    modulus: np.ndarray
    angle: np.ndarray


def attach(b: np.ndarray, f: float, predicted: np.ndarray) -> Attached:
    """The multipliers ``b`` at speed ``f`` (Hz) on the branches ``predicted`` (Hz)."""
    up = b[b.imag >= 0]
    ang = np.abs(np.angle(up))
    rows, cols, values = assign_branches(ang / (2 * np.pi) * f, f, predicted)
    nb = predicted.size
    nu, growth, modulus, angle = (np.full(nb, np.nan) for _ in range(4))
    size = np.zeros(nb, dtype=int)
    nu[cols] = values
    modulus[cols] = np.abs(up[rows])
    angle[cols] = ang[rows]
    growth[cols] = modulus[cols]
    size[cols] = 1
    rest = np.setdiff1d(np.arange(up.size), rows)
    for r in rest:                       # a real pair's second multiplier: its cluster
        c = cols[int(np.argmin(np.abs(ang[rows] - ang[r])))]
        growth[c] = max(growth[c], abs(up[r]))
        size[c] += 1
    return Attached(nu, growth, size, modulus, angle)


def track(multipliers: np.ndarray, speeds: np.ndarray, predicted: np.ndarray) -> list[Attached]:
    """Every grid speed's multipliers on the branches predicted there (``predicted``,
    shape (m, nb), Hz: the averaged system's frequencies at each speed, or the modes)."""
    return [attach(np.asarray(b), float(f), np.asarray(p, dtype=float))
            for b, f, p in zip(multipliers, speeds, predicted, strict=True)]


def unstable_pairs(a: Attached, limit: float) -> list[tuple[int, int]]:
    """The resonances a point is unstable by: for each branch whose cluster grows past
    ``limit``, the pair ``(p, p)`` when its cluster holds a real pair, else ``(p, q)``
    with ``q`` the branch whose multiplier lies nearest in argument (the partner that
    left the unit circle with it, inwards). Sorted, without repeats."""
    out = set()
    ok = np.flatnonzero(np.isfinite(a.nu))
    for p in np.flatnonzero(a.growth > limit):
        others = ok[ok != p]
        if a.size[p] > 1 or others.size == 0:
            out.add((int(p), int(p)))
            continue
        q = int(others[np.argmin(np.abs(a.angle[others] - a.angle[p]))])
        out.add((min(int(p), q), max(int(p), q)))
    return sorted(out)
