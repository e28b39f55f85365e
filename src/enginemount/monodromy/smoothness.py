"""Are the coefficients smooth on a step grid? And where do they jump or kink?

A collocation step of ``s`` nodes reads the coefficients through the polynomial of
degree ``s - 1`` that interpolates them at its nodes. Extrapolated to the step's ends,
the polynomials of two neighbouring steps meet at their common boundary to within
``O(h^s)`` where the coefficients are smooth; across a jump they miss by the jump, across
a kink by ``O(h)``. So the largest such *roughness* of a step grid (relative to each
coefficient matrix's largest entry) falls like ``h^s`` between two step counts for smooth
coefficients and stalls for a jump: the step control then stops refining
(:func:`is_rough`), because the method's order is lost and a difference of two levels no
longer bounds the error (a square-wave coefficient gave an estimate 400 times too small).

:func:`find_breaks` then locates each jump or kink to about 1e-13 of the period, by
zooming in on the boundaries where the neighbouring polynomials disagree, and the
integration is repeated with the steps aligned to the breaks
(:meth:`~enginemount.periodic.system.PeriodicSystem.with_breakpoints`), which gives the
method its order back.

Only ``M``, ``D`` and ``K`` are measured (the monodromy does not see ``F``). The boundary
at ``t = 0 = T`` is always a step boundary and is not measured.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

__all__ = ["boundary_weights", "RoughnessMeter", "is_rough", "find_breaks",
           "ROUGHNESS_FLOOR"]

#: Roughness below which the coefficients count as resolved by the step grid (relative
#: to each matrix's largest entry): their polynomial pieces agree to this.
ROUGHNESS_FLOOR = 1e-11

#: How far the largest jump between steps must stand out of the median one to count as
#: a break (:meth:`RoughnessMeter.roughness`).
LOCALISED = 100.0

#: Steps per zoom of :func:`find_breaks`, and the most zooms: each keeps 3 of the 8
#: steps, so 40 zooms narrow a step by (3/8)^40 = 1e-17.
_ZOOM, _DEPTH = 8, 40


@cache
def boundary_weights(nodes: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Lagrange weights ``(w0, w1)`` that extrapolate values at ``nodes`` (fractions of a
    step) to the step's start (0) and end (1)."""
    c = np.asarray(nodes, dtype=float)
    w = np.ones((2, c.size))
    for i in range(c.size):
        for j in range(c.size):
            if j != i:
                w[:, i] *= (np.array([0.0, 1.0]) - c[j]) / (c[i] - c[j])
    w.setflags(write=False)
    return w[0], w[1]


def _block_max(values: np.ndarray, n: int) -> np.ndarray:
    """Largest ``|value|`` of the M, D, K blocks of each row: (rows, 3)."""
    nn = n * n
    return np.abs(values[:, :3 * nn]).reshape(len(values), 3, nn).max(axis=2)


class RoughnessMeter:
    """The roughness of one step grid per system, fed with the sampled rows step by step.

    Parameters
    ----------
    systems : int
        Number of systems (indices ``g``).
    n : int
        DOFs (rows hold ``[M, D, K, ...]`` flattened).
    nodes : sequence of float
        The step's nodes as fractions of a step (``s`` of them, ``s >= 2``).
    """

    def __init__(self, systems: int, n: int, nodes):
        self.n = n
        w0, w1 = boundary_weights(tuple(float(x) for x in nodes))
        self.weights = np.stack([w0, w1])                 # (2, s): start, end
        self.s = w0.size
        self.systems = systems
        self._values: list[np.ndarray] = []               # relative jumps ...
        self._owners: list[np.ndarray] = []               # ... and their systems
        self._last_end = np.zeros((systems, 3 * n * n))
        self._last_scale = np.zeros((systems, 3))
        self._has_last = np.zeros(systems, dtype=bool)

    def feed(self, rows: np.ndarray, pieces, scales: np.ndarray | None = None) -> None:
        """``rows`` (sum of counts * s, width): the nodes of consecutive pieces
        ``(g, count, continues)``; ``continues`` says the piece follows the previous
        piece of system ``g`` without a breakpoint between them. ``scales`` (pieces, 3):
        the largest entry of M, D and K over each piece, if the caller has them."""
        s, n = self.s, self.n
        nn3 = 3 * n * n
        R = rows[:, :nn3].reshape(-1, s, nn3)
        ends = np.matmul(self.weights, R)                 # (steps, 2, 3 n^2)
        g = np.array([p[0] for p in pieces])
        counts = np.array([p[1] for p in pieces])
        cont = np.array([p[2] for p in pieces], dtype=bool)
        firsts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        lasts = firsts + counts - 1
        if scales is None:
            scales = np.maximum.reduceat(_block_max(rows, n), firsts * s, axis=0)
        # boundaries inside the pieces: between step k and k + 1 of one piece
        step_scale = np.repeat(scales, counts, axis=0)
        inside = np.ones(len(R), dtype=bool)
        inside[lasts] = False
        k = np.flatnonzero(inside[:-1]) if len(R) > 1 else np.zeros(0, dtype=int)
        values = [self._relative(ends[k, 1] - ends[k + 1, 0], step_scale[k])]
        owners = [np.repeat(g, counts - 1)]
        # boundaries with the same system's previous piece (an earlier batch)
        join = cont & self._has_last[g]
        if join.any():
            gj = g[join]
            scale = np.maximum(scales[join], self._last_scale[gj])
            values.append(self._relative(self._last_end[gj] - ends[firsts[join], 0], scale))
            owners.append(gj)
        self._values += values
        self._owners += owners
        self._last_end[g] = ends[lasts, 1]
        self._last_scale[g] = scales
        self._has_last[g] = True

    def _relative(self, jumps: np.ndarray, scale: np.ndarray) -> np.ndarray:
        """Largest block jump relative to its block's scale, per boundary."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(scale > 0, _block_max(jumps, self.n) / scale, 0.0).max(axis=1)

    def roughness(self) -> np.ndarray:
        """Per system: the largest jump between neighbouring steps' polynomials, relative
        to the largest entry of the same matrix over the piece (a zero matrix counts as
        smooth), where it stands out: above :data:`ROUGHNESS_FLOOR` and more than
        :data:`LOCALISED` times the median jump over the step boundaries; else 0. A break
        shows at one or two boundaries; coefficients that the grid does not resolve yet
        (too few steps for their harmonics) miss at every boundary alike, which the step
        ladder's differences see anyway."""
        out = np.zeros(self.systems)
        if not self._values:
            return out
        rel = np.concatenate(self._values)
        owner = np.concatenate(self._owners)
        if rel.size == 0:
            return out
        order = np.lexsort((rel, owner))
        rel, owner = rel[order], owner[order]
        sizes = np.bincount(owner, minlength=self.systems)
        ends = np.cumsum(sizes)
        has = sizes > 0
        top = np.zeros(self.systems)
        middle = np.zeros(self.systems)
        top[has] = rel[ends[has] - 1]
        middle[has] = rel[ends[has] - sizes[has] + (sizes[has] - 1) // 2]
        local = (top > ROUGHNESS_FLOOR) & (top > LOCALISED * middle)
        out[local] = top[local]
        return out


def is_rough(coarse: float, coarse_steps: int, fine: float, fine_steps: int,
             stages: int) -> bool:
    """True when the roughness did not fall at least at half the smooth rate
    (``(N_f / N_c)^(s/2)``) between two step counts while above
    :data:`ROUGHNESS_FLOOR`: the coefficients jump or kink inside the steps."""
    if not (math.isfinite(coarse) and math.isfinite(fine)) or fine <= ROUGHNESS_FLOOR:
        return False
    if fine_steps <= coarse_steps:
        return False
    expected = (fine_steps / coarse_steps) ** (stages / 2)
    return coarse < expected * fine


def _grid_jumps(system, a: float, b: float, parts: int, nodes: np.ndarray):
    """Relative jumps of the polynomial pieces at the ``parts - 1`` inner boundaries of
    ``parts`` equal steps over ``[a, b]``: (parts - 1,), and the boundary times."""
    h = (b - a) / parts
    t = (a + (np.arange(parts)[:, None] + nodes[None, :]) * h).ravel()
    c = system.evaluate(t)
    n = system.n
    rows = np.concatenate([c.M.reshape(t.size, -1), c.D.reshape(t.size, -1),
                           c.K.reshape(t.size, -1)], axis=1)
    w0, w1 = boundary_weights(tuple(nodes.tolist()))
    R = rows.reshape(parts, nodes.size, -1)
    start, end = np.einsum("i,kij->kj", w0, R), np.einsum("i,kij->kj", w1, R)
    scale = _block_max(rows, n).max(axis=0)
    jumps = _block_max(end[:-1] - start[1:], n)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(scale > 0, jumps / scale, 0.0).max(axis=1)
    return rel, a + h * np.arange(1, parts)


def _zoom(system, a: float, b: float, nodes: np.ndarray) -> float | None:
    """Locate one break inside ``[a, b]`` (it lies well inside), or None when the
    coefficients turn out smooth there.

    Each zoom cuts the interval into 8 steps and keeps the steps around the largest jump
    between neighbouring pieces: the 3 around the step that holds the break, or the 2
    beside a boundary on which it sits. The jump's fall from one zoom to the next gives
    the order of the break (0 for a jump, 1 for a kink, ``s`` for smooth coefficients):
    at ``s - 1`` or more the coefficients are smooth there. (A smooth function taken for a
    break costs one needless step boundary; a break taken for smooth costs the order.)
    """
    s = nodes.size
    previous = None
    shrink = 1.0
    for _ in range(_DEPTH):
        rel, times = _grid_jumps(system, a, b, _ZOOM, nodes)
        i = int(np.argmax(rel))
        top = float(rel[i])
        if previous is None and top <= ROUGHNESS_FLOOR:
            return None                       # smooth at this resolution
        if previous is not None and top > 0 and \
                np.log(previous / top) / np.log(1.0 / shrink) >= s - 1:
            return None                       # falls like a smooth function's
        if top <= 1e-2 * ROUGHNESS_FLOOR:
            break                             # a kink, located to within the width
        left = rel[i - 1] if i > 0 else 0.0
        right = rel[i + 1] if i + 1 < rel.size else 0.0
        h = (b - a) / _ZOOM
        if max(left, right) <= 1e-3 * top:    # on boundary i (or within a node of it)
            a, b, shrink = times[i] - h, times[i] + h, 2.0 / _ZOOM
        else:                                 # inside the step between the two largest
            k = i if left >= right else i + 1
            a, b, shrink = a + (k - 1) * h, a + (k + 2) * h, 3.0 / _ZOOM
        previous = top
        if b - a <= 1e-13 * system.period:
            break
    return _polish(system, a, b)


def _values(system, t: np.ndarray) -> np.ndarray:
    c = system.evaluate(t)
    m = t.size
    return np.concatenate([c.M.reshape(m, -1), c.D.reshape(m, -1), c.K.reshape(m, -1)],
                          axis=1)


def _polish(system, a: float, b: float) -> float:
    """The break in ``[a, b]`` to one unit in the last place where it is a jump (the
    coefficients at ``a`` and ``b`` differ by more than 1e-9 of their size): bisection
    on which side's value the midpoint takes, so that every node of a step lies on one
    side of it; else (a kink) the midpoint."""
    va, vb = _values(system, np.array([a, b]))
    size = max(float(np.abs(va).max()), float(np.abs(vb).max()), 1e-300)
    if np.abs(vb - va).max() <= 1e-9 * size:
        return 0.5 * (a + b)
    for _ in range(64):
        m = 0.5 * (a + b)
        if not a < m < b:
            break
        vm = _values(system, np.array([m]))[0]
        if np.abs(vm - va).max() <= np.abs(vm - vb).max():
            a, va = m, vm
        else:
            b, vb = m, vm
    return b


def find_breaks(system, steps: int, nodes, limit: int = 16) -> tuple[float, ...]:
    """Times (s, in ``[0, T)``) where the coefficients of ``system`` jump or kink, found
    from the boundaries of its step grid of ``steps`` steps whose neighbouring
    polynomial pieces disagree (at most ``limit``; empty when none is confirmed)."""
    nodes = np.asarray(nodes, dtype=float)
    found: list[float] = []
    for run in system.runs(steps):
        if run.count < 2:
            continue
        rel, times = _grid_jumps(system, run.start, run.start + run.count * run.h,
                                 run.count, nodes)
        top = float(rel.max()) if rel.size else 0.0
        if top <= ROUGHNESS_FLOOR:
            continue
        suspects = np.flatnonzero(rel >= 1e-2 * top)
        taken: list[int] = []
        for i in suspects[np.argsort(-rel[suspects], kind="stable")]:
            if any(abs(int(i) - j) <= 1 for j in taken) or len(found) >= limit:
                continue
            taken.append(int(i))
            t = _zoom(system, times[i] - 2 * run.h, times[i] + 2 * run.h, nodes)
            if t is not None:
                found.append(float(np.mod(t, system.period)))
    return tuple(sorted(found))
