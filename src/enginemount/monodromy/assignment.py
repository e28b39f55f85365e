"""A least-cost one-to-one assignment (:func:`linear_assignment`), as
``scipy.optimize.linear_sum_assignment`` computes it, without importing
``scipy.optimize`` (half a second of a process's start: every worker of a sweep whose
multipliers are matched near a tongue's edge paid it). Used to pair the multipliers of
two step counts (:func:`~enginemount.monodromy.spectra.match_multipliers`) and the
Campbell branches of a sweep (:mod:`enginemount.stability.branches`).
"""

from __future__ import annotations

import itertools
from functools import cache

import numpy as np

__all__ = ["linear_assignment"]


#: Up to this many columns every assignment is tried at once (720 for six by six:
#: faster than the loop below).
_SMALL = 6


@cache
def _permutations(n: int, m: int) -> np.ndarray:
    """Every ordered choice of ``n`` of ``m`` columns, shape (m! / (m - n)!, n), made
    once for each (read-only)."""
    out = np.array(list(itertools.permutations(range(m), n)), dtype=int).reshape(-1, n)
    out.flags.writeable = False
    return out


def linear_assignment(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of a least-cost one-to-one assignment of ``cost`` (r, c), as
    ``scipy.optimize.linear_sum_assignment`` returns them: ``min(r, c)`` pairs, rows
    ascending. After the case where every row's cheapest column is its own: every
    assignment at once up to six columns, else the shortest augmenting path method (the
    O(n^3) Hungarian method with potentials)."""
    cost = np.asarray(cost, dtype=float)
    if cost.shape[0] <= cost.shape[1]:
        best = np.argmin(cost, axis=1)
        if np.unique(best).size == best.size:
            # every row takes its own cheapest column: the sum of the row minima, a
            # lower bound of every assignment, is reached
            return np.arange(cost.shape[0]), best
    if cost.shape[0] > cost.shape[1]:
        cols, rows = linear_assignment(cost.T)
        order = np.argsort(rows)
        return rows[order], cols[order]
    n, m = cost.shape
    if m <= _SMALL:
        perms = _permutations(n, m)
        best = int(np.argmin(cost[np.arange(n), perms].sum(axis=1)))
        return np.arange(n), perms[best].copy()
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
