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

The pairing is a linear assignment whose cost is a distance on a line (folded
frequencies), which the sorted order solves exactly (:func:`line_matching`): no
``scipy.optimize.linear_sum_assignment``, whose import costs half a second of a sweep's
start.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.monodromy.assignment import linear_assignment

__all__ = ["line_matching", "linear_assignment", "krein_signatures", "assign_branches",
           "floquet_frequencies_at", "Attached", "attach", "track", "unstable_pairs"]


def line_matching(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of a one-to-one pairing of the points ``x`` with the points ``y``
    (of a line) of least total distance ``sum |x_i - y_j|``: ``min(len(x), len(y))``
    pairs, rows ascending, as ``scipy.optimize.linear_sum_assignment`` returns them for
    that cost. On a line a least pairing never crosses: the sorted points are paired in
    order, skipping the surplus of the longer list where a running minimum says."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size > y.size:
        cols, rows = line_matching(y, x)
        order = np.argsort(rows)
        return rows[order], cols[order]
    ix, iy = np.argsort(x, kind="stable"), np.argsort(y, kind="stable")
    xs, ys = x[ix], y[iy]
    n, m = xs.size, ys.size
    if n == m:
        pick = np.arange(m)
    else:
        dp = np.full((n + 1, m + 1), np.inf)
        dp[0] = 0.0
        for i in range(1, n + 1):
            dp[i, i:] = np.minimum.accumulate(dp[i - 1, i - 1:m] + np.abs(xs[i - 1] - ys[i - 1:]))
        pick, j = np.zeros(n, dtype=int), m
        for i in range(n, 0, -1):
            while j > i and dp[i, j] == dp[i, j - 1]:
                j -= 1
            pick[i - 1] = j - 1
            j -= 1
    rows, cols = ix, iy[pick]
    order = np.argsort(rows)
    return rows[order], cols[order]


def _fold(nu: np.ndarray, f: float) -> np.ndarray:
    """Frequencies folded into [0, f/2] (a multiplier's argument, in Hz)."""
    return np.abs((np.asarray(nu) + 0.5 * f) % f - 0.5 * f)


def assign_branches(theta: np.ndarray, f: float, modes: np.ndarray):
    """Pair folded Floquet frequencies ``theta`` (Hz, in [0, f/2]) one to one with
    ``modes`` (least total distance), each unwrapped by a sign and whole multiples of the
    speed ``f`` to its branch nearest its mode. Returns ``(rows, cols, values)``:
    ``theta[rows[i]]`` belongs to ``modes[cols[i]]`` with unwrapped value ``values[i]``.

    The distance of a value's nearest branch to a mode is the distance of ``theta`` to
    the mode folded into [0, f/2], so the pairing is :func:`line_matching` there."""
    theta, modes = np.asarray(theta, dtype=float), np.asarray(modes, dtype=float)
    rows, cols = line_matching(theta, _fold(modes, f))
    th, mo = theta[rows], modes[cols]
    plus = th + np.round((mo - th) / f) * f
    minus = -th + np.round((mo + th) / f) * f
    values = np.where(np.abs(plus - mo) <= np.abs(minus - mo), plus, minus)
    return rows, cols, np.abs(values)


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


def krein_signatures(X: np.ndarray, M0: np.ndarray, D0: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of the monodromy ``X`` (state ``[q; q']``; or a stack of them, shape
    (..., 2n, 2n)) and the Krein quantity of each eigenvector,
    ``Im(q^H p) / (|q| |M0 q'|)`` with the momentum ``p = M0 q' + G0 q / 2`` (``M0`` the
    mass matrix at t = 0, ``G0`` the skew part of the velocity matrix ``D0`` there: the
    gyroscopic terms). For a mode ``q = phi exp(i w t)`` it has the sign of ``w``: the
    sign of the Floquet frequency that a multiplier ``exp(i theta)`` stands for,
    ``+theta`` or ``-theta`` (plus whole multiples of the speed). It is small where
    the sign is not defined: a multiplier off the unit circle, a real one, or two about
    to meet."""
    w, V = np.linalg.eig(X)
    n = X.shape[-1] // 2
    q, mq = V[..., :n, :], M0 @ V[..., n:, :]
    p = mq if D0 is None else mq + 0.25 * (D0 - np.swapaxes(D0, -1, -2)) @ q
    den = np.linalg.norm(q, axis=-2) * np.linalg.norm(mq, axis=-2)
    kappa = np.imag(np.sum(q.conj() * p, axis=-2)) / np.where(den > 0, den, 1.0)
    # at a double eigenvalue (two multipliers meeting on the circle) the eigenvectors
    # are any basis of the pair's plane: no sign
    gap = np.abs(w[..., :, None] - w[..., None, :])
    gap[..., np.arange(w.shape[-1]), np.arange(w.shape[-1])] = np.inf
    kappa = np.where(gap.min(axis=-1) < DOUBLE * np.maximum(np.abs(w), 1.0), 0.0, kappa)
    return w, kappa


#: Multipliers closer than this (relative) are a double one, of no defined signature.
DOUBLE = 1e-5


#: A Krein quantity of at least this size fixes the sign of a multiplier's frequency.
DEFINITE = 0.2


def _signed_branches(theta, kappa, f: float, predicted):
    """:func:`assign_branches` where each multiplier of definite signature stands for
    the frequencies ``sign(kappa) theta + m f`` only: its distance to a branch is that
    of this one representation (on the circle of circumference ``f``)."""
    sign = np.where(np.abs(kappa) >= DEFINITE, np.sign(kappa), 0.0)
    own = sign[:, None] * theta[:, None]
    circ = np.abs((own - predicted[None, :] + 0.5 * f) % f - 0.5 * f)
    folded = np.abs(theta[:, None] - _fold(predicted, f)[None, :])
    cost = np.where(sign[:, None] != 0, circ, folded)
    rows, cols = linear_assignment(cost)
    th, mo, sg = theta[rows], predicted[cols], sign[rows]
    plus = th + np.round((mo - th) / f) * f
    minus = -th + np.round((mo + th) / f) * f
    values = np.where(sg > 0, plus, np.where(sg < 0, minus, np.where(
        np.abs(plus - mo) <= np.abs(minus - mo), plus, minus)))
    return rows, cols, np.abs(values)


def attach(b: np.ndarray, f: float, predicted: np.ndarray,
           kappa: np.ndarray | None = None) -> Attached:
    """The multipliers ``b`` at speed ``f`` (Hz) on the branches ``predicted`` (Hz).

    With ``kappa`` (:func:`krein_signatures` of ``b``), a multiplier of definite
    signature takes the branch value of its own sign nearest the prediction: next to
    a fold (an argument near 0 or pi, a branch near its principal resonance) the value
    of the other sign may lie nearer, and would stand for a meeting of the other type
    (sum instead of difference)."""
    keep = b.imag >= 0
    up = b[keep]
    ang = np.abs(np.angle(up))
    if kappa is None:
        rows, cols, values = assign_branches(ang / (2 * np.pi) * f, f, predicted)
    else:
        rows, cols, values = _signed_branches(ang / (2 * np.pi) * f, np.asarray(kappa)[keep],
                                              f, predicted)
    nb = predicted.size
    nu, modulus, angle = np.empty((3, nb))
    nu.fill(np.nan)
    modulus.fill(np.nan)
    angle.fill(np.nan)
    size = np.zeros(nb, dtype=int)
    nu[cols] = values
    modulus[cols] = np.abs(up[rows])
    angle[cols] = ang[rows]
    growth = modulus.copy()
    size[cols] = 1
    if rows.size < up.size:              # a real pair's second multiplier: its cluster
        rest = np.ones(up.size, dtype=bool)
        rest[rows] = False
        for r in np.flatnonzero(rest):
            c = cols[int(np.argmin(np.abs(ang[rows] - ang[r])))]
            growth[c] = max(growth[c], abs(up[r]))
            size[c] += 1
    return Attached(nu, growth, size, modulus, angle)


def track(multipliers, speeds: np.ndarray, predicted: np.ndarray, kappas=None) -> list[Attached]:
    """Every grid speed's multipliers on the branches predicted there (``predicted``,
    shape (m, nb), Hz: the averaged system's frequencies at each speed, or the modes),
    with their Krein quantities ``kappas`` where given."""
    kappas = [None] * len(speeds) if kappas is None else kappas
    return [attach(np.asarray(b), float(f), np.asarray(p, dtype=float), k)
            for b, f, p, k in zip(multipliers, speeds, predicted, kappas, strict=True)]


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
