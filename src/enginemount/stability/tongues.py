"""One tongue of parametric resonance, followed by the resonance that opens it.

A resonance ``P = (p, q)`` of order ``k`` (branches of the Campbell assignment,
:mod:`.branches`) opens where the detuning ``h = nu_p + nu_q - k f`` crosses zero.
Its *own growth* at a speed is the largest modulus on branches ``p`` and ``q``; the
resonance is unstable there when that exceeds the threshold (``1 + error estimate``).
Other resonances' growth does not enter, so neighbouring tongues keep the stable gaps
between them.

Each search is a generator: it yields the speeds it needs next and is sent back their
points (:class:`Point`), or ``None`` when the budget is spent (it then returns what it
has). The caller evaluates the requests of every search at once, one batch per round.

The bound that lets a search stop without finding a tongue is the two-mode normal form
of a narrow combination resonance, ``lambda = -sigma_mean +- sqrt(c^2 + (i Delta / 2 -
delta)^2)`` (``Delta`` the detuning in rad/s, ``delta`` half the difference of the two
modes' damping rates, ``c`` the coupling). Its real part falls from the centre
``Delta = 0`` by at most ``|Delta| / 2`` (checked numerically over ``c``, ``delta``,
``Delta``), so with ``Delta = 2 pi f d`` (``d`` the detuning in units of ``k``) the peak
growth per period obeys ``ln j_peak <= ln j(x) + pi d(x)`` at every speed ``x``. Where the
crossing is bracketed by ``[x1, x2]`` and ``g = (nu_p + nu_q) / f`` has slope at most
``G``, ``d(x_i) <= G (x2 - x1)``; once ``min ln j(x_i) + pi G (x2 - x1)`` is below
``ln(threshold + min_growth)`` no tongue of this resonance there can reach
``min_growth``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from enginemount.stability.branches import Attached

__all__ = ["Point", "Tongue", "Resonance", "crossing", "tongue", "grid_runs", "runs_by_order",
           "curvature_bound"]

#: Rounds a crossing search may take before it is given up as unresolved.
MAX_ROUNDS = 24


@dataclass(frozen=True)
class Point:
    """A speed's multipliers on the branches: ``f`` (Hz), its error estimate, and the
    resonances it is unstable by (:func:`~.branches.unstable_pairs`).

    ``f`` is the coordinate searched along; ``rate``, the frequency of the
    coefficients there (Hz, one over the period), is ``f`` itself for an engine speed
    and differs for a family of systems swept over another parameter
    (:mod:`enginemount.stability.family`): Mathieu's ``a`` at the period pi."""

    f: float
    att: Attached
    err: float
    pairs: tuple = ()
    excitation: float | None = None

    @property
    def rate(self) -> float:
        """The frequency of the coefficients at this point, Hz."""
        return self.f if self.excitation is None else self.excitation


@dataclass(frozen=True)
class Resonance:
    """Branches ``p <= q`` and order ``k``; ``limit``: the instability threshold.

    ``strict``: a point is unstable by this resonance only at its own order ``k``
    (:meth:`order`), so that two tongues of the same branches and neighbouring orders
    that the grid sees as one run (Mathieu's tongues ``k = 0`` and ``1`` at ``q = 1``,
    0.34 apart) are told apart, and the stable gap between them kept."""

    p: int
    q: int
    k: int
    limit: float
    strict: bool = False

    def order(self, pt: Point) -> int:
        """The order ``k`` the point's branches ``p, q`` stand at: ``(nu_p + nu_q) / f``
        rounded (inside a tongue the two are locked there)."""
        a = pt.att
        k = (a.nu[self.p] + a.nu[self.q]) / pt.rate
        return int(round(k)) if np.isfinite(k) else -1

    def growth(self, pt: Point) -> float:
        return float(np.nanmax([pt.att.growth[self.p], pt.att.growth[self.q]]))

    def unstable(self, pt: Point) -> bool:
        """Unstable by this resonance: its branches are the pair that left the circle
        (at the order ``k``, if :attr:`strict`)."""
        return (self.p, self.q) in pt.pairs and (not self.strict or self.order(pt) == self.k)

    def detuning(self, pt: Point) -> float:
        """``nu_p + nu_q - k f``, Hz; 0 where the two are locked (within accuracy)."""
        a = pt.att
        if self.p == self.q and a.size[self.p] > 1:
            return 0.0
        h = a.nu[self.p] + a.nu[self.q] - self.k * pt.rate
        low = max(min(a.modulus[self.p], a.modulus[self.q]), 1e-300)
        tol = pt.rate / (2 * np.pi) * 8 * max(pt.err, 1e-13) / low + 1e-13 * pt.rate
        return 0.0 if abs(h) <= tol else float(h)


@dataclass(frozen=True)
class Tongue:
    """An instability interval of one resonance: edges (Hz), the peak of its own
    growth, and the resonance."""

    lo: float
    hi: float
    peak: float
    resonance: Resonance


def _bound(res: Resonance, pts, slope: float, width: float) -> float:
    return math.log(max(min(res.growth(p) for p in pts), 1e-300)) + math.pi * slope * width


def crossing(res: Resonance, lo: Point, hi: Point, slope: float, target: float,
             tol_hz: float, error_hz: float = math.inf):
    """Search ``[lo.f, hi.f]`` (the resonance stable at both, its detuning of opposite
    signs or zero) for a tongue of ``res``. Returns a :class:`Tongue`, ``"dismissed"``
    (no tongue reaching ``exp(target)``), ``"covered"`` (the crossing is closer than
    ``tol_hz`` to points unstable by other resonances on both sides: any gap there is
    below the tolerance) or ``"skipped"`` (budget or rounds ran out).

    ``error_hz``: a bound on the error of ``nu_p + nu_q`` interpolated linearly between
    the ends (from the curvature of the grid's values). Where it is small, the first
    round is one probe at the predicted crossing, whose unperturbed detuning is at most
    ``error_hz / f`` in units of ``k``: the bound at that one probe may settle it."""
    a, b = lo, hi
    ha, hb = res.detuning(a), res.detuning(b)
    scale_a = scale_b = 1.0           # Illinois: halve the end kept twice
    if ha != 0.0 and hb != 0.0 and math.isfinite(error_hz):
        x = (a.f * hb - b.f * ha) / (hb - ha)
        got = yield [x]
        if got is None:
            return "skipped"
        pt = got[0]
        if res.unstable(pt):
            return (yield from tongue(res, a, pt, pt, b, tol_hz))
        h = res.detuning(pt)
        if (math.log(max(res.growth(pt), 1e-300)) + math.pi * error_hz / pt.rate < target
                and abs(h) <= error_hz):
            return "dismissed"
        if h != 0.0:
            a, ha, b, hb = (a, ha, pt, h) if np.sign(h) != np.sign(ha) else (pt, h, b, hb)
    for _ in range(MAX_ROUNDS):
        width = b.f - a.f
        if _bound(res, (a, b), slope, width) < target or width <= 1e-12 * max(abs(a.f), abs(b.f)):
            return "dismissed"
        if width < tol_hz and a.pairs and b.pairs:
            return "covered"       # between two points inside other tongues
        if ha == 0.0 or hb == 0.0:
            return (yield from _summit(res, a, b, slope, target, tol_hz))
        x = (a.f * hb * scale_b - b.f * ha * scale_a) / (hb * scale_b - ha * scale_a)
        # two probes that, if they straddle the crossing, settle it in this round
        d = 0.4 * (target - math.log(max(min(res.growth(a), res.growth(b)), 1e-300))) \
            / (math.pi * max(slope, 1e-300))
        d = min(max(d, 1e-9 * width), 0.25 * width)
        probes = sorted({min(max(x - d, a.f + 0.05 * width), b.f - 0.05 * width),
                         min(max(x + d, a.f + 0.05 * width), b.f - 0.05 * width)})
        got = yield probes
        if got is None:
            return "skipped"
        for pt in got:
            if res.unstable(pt):
                left = max((p for p in (a, *got) if p.f < pt.f and not res.unstable(p)),
                           key=lambda p: p.f)
                right = min((p for p in (b, *got) if p.f > pt.f and not res.unstable(p)),
                            key=lambda p: p.f)
                return (yield from tongue(res, left, pt, pt, right, tol_hz))
        seq = [a, *got, b]
        hs = [ha, *(res.detuning(p) for p in got), hb]
        for i in range(len(seq) - 1):
            if hs[i] == 0.0 or hs[i + 1] == 0.0 or np.sign(hs[i]) != np.sign(hs[i + 1]):
                break
        new_a, new_b = seq[i], seq[i + 1]
        scale_a = 0.5 * scale_a if new_a is a else 1.0
        scale_b = 0.5 * scale_b if new_b is b else 1.0
        a, b, ha, hb = new_a, new_b, hs[i], hs[i + 1]
    return "skipped"


def _summit(res: Resonance, a: Point, b: Point, slope: float, target: float,
            tol_hz: float):
    """Where the two branches are locked but stable (a damped tongue's centre): the
    largest own growth on ``[a, b]``, three probes a round."""
    seen = [a, b]
    for _ in range(MAX_ROUNDS):
        width = b.f - a.f
        best = max(seen, key=res.growth)
        bound = math.log(max(res.growth(best), 1e-300)) + math.pi * slope * width
        if bound < target or width < 0.05 * tol_hz:
            return "dismissed"
        got = yield [a.f + width * t for t in (0.25, 0.5, 0.75)]
        if got is None:
            return "skipped"
        for pt in got:
            if res.unstable(pt):
                left = max((p for p in (a, *got) if p.f < pt.f and not res.unstable(p)),
                           key=lambda p: p.f)
                right = min((p for p in (b, *got) if p.f > pt.f and not res.unstable(p)),
                            key=lambda p: p.f)
                return (yield from tongue(res, left, pt, pt, right, tol_hz))
        seq = [a, *got, b]
        i = int(np.argmax([res.growth(p) for p in seq]))
        a, b = seq[max(i - 1, 0)], seq[min(i + 1, len(seq) - 1)]
        seen = [a, b, seq[i]]
    return "skipped"


def tongue(res: Resonance, left: Point | None, first: Point, last: Point,
           right: Point | None, tol_hz: float, peak: float | None = None):
    """The edges of a tongue of ``res`` unstable on ``[first.f, last.f]``, each bisected
    on the resonance's own growth between it and a stable neighbour (``left``,
    ``right``; None: the tongue runs to the end of the grid, the edge is that point), to
    ``tol_hz``; then its peak (the largest own growth seen, and at the centre).
    Returns a :class:`Tongue` (with the brackets it has when the budget runs out)."""
    top = max(res.growth(first), res.growth(last), peak or 0.0)
    lo = [left, first] if left is not None else None
    hi = [last, right] if right is not None else None
    cut = False
    while True:
        want = [0.5 * (s[0].f + s[1].f) for s in (lo, hi)
                if s is not None and s[1].f - s[0].f > tol_hz]
        if not want:
            break
        got = yield want
        if got is None:
            cut = True
            break
        for pt in got:
            for side in (lo, hi):
                if side is None or not side[0].f < pt.f < side[1].f:
                    continue
                if res.unstable(pt):
                    top = max(top, res.growth(pt))
                side[0 if res.unstable(pt) == (side is hi) else 1] = pt
    e_lo = first.f if lo is None else 0.5 * (lo[0].f + lo[1].f)
    e_hi = last.f if hi is None else 0.5 * (hi[0].f + hi[1].f)
    if cut:
        return Tongue(e_lo, e_hi, top, res)
    got = yield [0.5 * (e_lo + e_hi)]
    if got is not None and res.unstable(got[0]):
        top = max(top, res.growth(got[0]))
    return Tongue(e_lo, e_hi, top, res)


def grid_runs(speeds, results, errors, limit: float) -> list[Tongue]:
    """Runs of grid speeds unstable by any multiplier, as (first, last) speed."""
    j = np.array([np.abs(getattr(r, "multipliers", r)).max() for r in results])
    bad = j > limit + np.maximum(np.asarray(errors, dtype=float), 1e-10)
    out, i = [], 0
    while i < bad.size:
        if bad[i]:
            i1 = i
            while i1 + 1 < bad.size and bad[i1 + 1]:
                i1 += 1
            out.append(Tongue(float(speeds[i]), float(speeds[i1]), float(j[i:i1 + 1].max()),
                              Resonance(-1, -1, 0, limit)))
            i = i1 + 1
        else:
            i += 1
    return out


def runs_by_order(flags, orders) -> list[tuple[int, int, bool]]:
    """Runs ``(first, last, strict)`` of consecutive flagged grid indices. A run whose
    order changes is two or more tongues of neighbouring orders that the grid does not
    separate: it is split where the order changes, each part ``strict`` (told apart from
    the others by its order, :class:`Resonance`), so the stable gap between
    them is searched for."""
    out, m, i = [], len(flags), 0
    while i < m:
        if not flags[i]:
            i += 1
            continue
        i1 = i
        while i1 + 1 < m and flags[i1 + 1]:
            i1 += 1
        cuts = [j for j in range(i + 1, i1 + 1) if orders[j] != orders[j - 1]]
        edges = [i, *cuts, i1 + 1]
        out += [(a, b - 1, bool(cuts)) for a, b in zip(edges[:-1], edges[1:], strict=True)]
        i = i1 + 1
    return out


def curvature_bound(f: np.ndarray, s: np.ndarray) -> np.ndarray:
    """A bound of ``|s''|`` at each grid speed: the largest second divided difference
    over the three triples of speeds that hold it (inf where there are none)."""
    out = np.full(f.size, np.inf)
    if f.size < 3:
        return out
    d1 = np.diff(s) / np.diff(f)
    d2 = np.abs(2 * np.diff(d1) / (f[2:] - f[:-2]))
    d2 = np.where(np.isfinite(d2), d2, np.inf)
    pad = np.r_[np.inf, d2, np.inf]
    out[1:-1] = np.maximum.reduce([pad[:-2], pad[1:-1], pad[2:]])
    out[0], out[-1] = d2[0] if d2.size == 1 else max(d2[0], d2[1]), \
        d2[-1] if d2.size == 1 else max(d2[-1], d2[-2])
    return out
