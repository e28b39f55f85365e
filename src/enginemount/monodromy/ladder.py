"""Step control of the Floquet driver: the first guess and the step ladder.

The number of steps is chosen for a requested accuracy on the multipliers by step
doubling: the multipliers at three step counts ``N_c < N_m < N_f`` (ratio 2 for RK4,
``10^(3/order)`` for high orders) are matched one to one, and the observed convergence
ratio ``r = |b_m - b_c| / |b_f - b_m|`` (16 for RK4 in the asymptotic range, 4 near a
double multiplier) gives the Richardson estimate ``|b_f - b_m| / (r - 1)`` of the error
of the reported ``b_f``. For Gauss-Legendre the ratio is trusted only in the asymptotic
range (:func:`asymptotic`), else the estimate is the plain difference. What differs
between integrators (the guess, the levels, whether a ratio is trusted) is asked of the
integrator (:class:`~enginemount.monodromy.integrators.base.Integrator`); the ladder
itself is one generator, :func:`step_ladder`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from enginemount.monodromy.integrators import integrator_for
from enginemount.monodromy.smoothness import is_rough
from enginemount.monodromy.spectra import match_multipliers, multiplier_bound
from enginemount.periodic.checks import check_samples
from enginemount.periodic.coefficients import split_flat, state_matrices
from enginemount.periodic.samples import sample_at
from enginemount.periodic.structure import segment_groups
from enginemount.periodic.system import PeriodicSystem

if TYPE_CHECKING:
    from enginemount.monodromy.integrators.base import Level

__all__ = ["initial_steps", "initial_steps_many", "step_ladder", "ladder_factor",
           "asymptotic", "Outcome", "LevelChanges"]


def spectral_radii(systems, samples: int) -> np.ndarray:
    """Largest ``|eigenvalue|`` of ``P(t)`` over ``samples`` equispaced times, per system."""
    flat, P, T = _state_samples(list(systems), samples)
    return _radii(flat, P, systems[0].n, systems[0].order, samples, T)


def _state_samples(systems, samples: int):
    """The coefficient rows and state matrices of ``systems`` at ``samples`` equispaced
    times each (the masses checked), and the periods."""
    n = systems[0].n
    # as numpy's linspace(0, T, samples, endpoint=False), for all systems at once
    T = np.array([sy.period for sy in systems])
    tt = (np.arange(samples)[None, :] * (T[:, None] / samples)).ravel()
    which = np.repeat(np.arange(len(systems)), samples)
    flat = sample_at(systems, tt, which)
    check_samples(flat, n, tt, which)   # these too: equispaced times may hit a singular M
    return flat, state_matrices(split_flat(flat, n, tt), systems[0].order), T


def _radii(flat, P, n: int, order: int, samples: int, T) -> np.ndarray:
    """:func:`spectral_radii` from the samples of :func:`_state_samples`."""
    # Group by group where a system's DOFs split (its own samples, as the stepping
    # does): each group's state matrix has the group's eigenvalues.
    G = len(T)
    rows = np.arange(G * samples).reshape(G, samples)
    patterns: dict[tuple, list[int]] = {}
    found = segment_groups(flat, np.full(G, samples), n)
    if found.count(found[0]) == G:          # one pattern for all systems
        patterns[found[0]] = list(range(G))
    for g, groups in enumerate(found if not patterns else ()):
        patterns.setdefault(groups, []).append(g)
    rho = np.empty(G)
    for groups, members in patterns.items():
        sub = P[rows[members].ravel()]
        r = np.zeros(len(sub))
        for grp in groups:
            r = np.maximum(r, _group_radius(sub, list(grp), n, order, len(groups) == 1))
        rho[members] = r.reshape(len(members), samples).max(axis=1)
    return np.maximum(rho, 1e-12 / T)


def _radius_bounds(P: np.ndarray, n: int, order: int, samples: int) -> np.ndarray:
    """An upper bound of each system's spectral radius over its samples, from norms: a
    first-order ``P``'s largest row sum, and for ``P = [[0, I], [A, B]]``
    ``d / 2 + sqrt(d^2 / 4 + k)`` with ``k = ||A||``, ``d = ||B||`` (row sums: an
    eigenvalue ``l`` has ``l^2 x = A x + l B x``, so ``|l|^2 <= k + |l| d``). It also
    bounds :func:`_group_radius`'s estimate for large groups (which grows with ``k`` and
    ``d``)."""
    if order == 1:
        r = np.abs(P).sum(axis=2).max(axis=1)
    else:
        k = np.abs(P[:, n:, :n]).sum(axis=2).max(axis=1)
        d = np.abs(P[:, n:, n:]).sum(axis=2).max(axis=1)
        r = 0.5 * d + np.sqrt(0.25 * d * d + k)
    return r.reshape(-1, samples).max(axis=1)


#: Relative margin of :func:`_radius_bounds` over a computed spectral radius (whose
#: round-off, for an ill-conditioned eigenvalue, may exceed the unit round-off).
BOUND_MARGIN = 1e-6


#: DOF groups of this many DOFs or more take :func:`_group_radius`'s estimate from
#: ``n x n`` eigenvalues rather than those of the ``2n x 2n`` state matrix (8 times the
#: work: 90 ms of a 100-DOF system's first guess).
ESTIMATE_FROM = 24


def _group_radius(P: np.ndarray, grp: list, n: int, order: int, whole: bool) -> np.ndarray:
    """The spectral radius of the DOF group ``grp`` of the state matrices ``P`` (m, ...):
    exactly, or from ``k = rho(M^-1 K)`` and ``d = rho(M^-1 D)`` as
    ``d / 2 + sqrt(d^2 / 4 + k)`` (exact for one DOF and for damping proportional to the
    stiffness's modes) for :data:`ESTIMATE_FROM` DOFs or more of a second-order system."""
    if order == 2 and len(grp) >= ESTIMATE_FROM:
        rows = [n + i for i in grp]
        MK = P[:, rows][:, :, grp]
        MD = P[:, rows][:, :, rows]
        k, d = _radius(MK), _radius(MD)
        return 0.5 * d + np.sqrt(0.25 * d * d + k)
    idx = grp + ([] if order == 1 else [n + i for i in grp])
    block = P if whole else P[:, idx][:, :, idx]
    return np.abs(np.linalg.eigvals(block)).max(axis=1)


def _radius(A: np.ndarray) -> np.ndarray:
    """Largest ``|eigenvalue|`` of each matrix of ``A`` (m, k, k): read off the diagonal
    where every matrix is diagonal (``M^-1 D`` of a diagonal damping), by the symmetric
    solver where every matrix is symmetric (``M^-1 K`` with ``M = I``: a third of the
    general solver's time at ``k = 100``), else the general one."""
    k = A.shape[1]
    if not A.reshape(len(A), -1)[:, ~np.eye(k, dtype=bool).ravel()].any():
        return np.abs(np.diagonal(A, axis1=1, axis2=2)).max(axis=1)
    if np.array_equal(A, A.transpose(0, 2, 1)):
        return np.abs(np.linalg.eigvalsh(A)).max(axis=1)
    return np.abs(np.linalg.eigvals(A)).max(axis=1)


def initial_steps(system: PeriodicSystem, accuracy: float, samples: int = 32,
                  method="rk4") -> int:
    """First guess of the steps per period for an accuracy on the multipliers.

    From the largest eigenvalue modulus ``rho`` of ``P(t)`` over the period: the RK4
    phase error over one period is about ``rho T (h rho)^4 / 120``; that of ``s``-stage
    Gauss-Legendre ``rho T c_s (h rho)^(2s)`` with ``c_s`` the Pade error constant
    (:meth:`~enginemount.monodromy.integrators.base.Integrator.initial_steps`). The step
    doubling that follows corrects the guess (the time variation of the coefficients,
    which this ignores, can need more steps at high speeds).
    """
    return int(initial_steps_many([system], accuracy, samples, method)[0])


def initial_steps_many(systems, accuracy: float, samples: int = 32,
                       method="rk4") -> np.ndarray:
    """:func:`initial_steps` of several systems (batched sampling and eigenvalues);
    ``P`` is sampled at the integrator's
    :meth:`~enginemount.monodromy.integrators.base.Integrator.spectral_samples` times
    (RK4 ``samples``, Gauss-Legendre 3)."""
    integrator = integrator_for(method)
    systems = list(systems)
    samples = integrator.spectral_samples(samples)
    flat, P, T = _state_samples(systems, samples)
    n, order = systems[0].n, systems[0].order

    def guess(rho, periods):
        return np.array([integrator.initial_steps(x, accuracy) for x in rho * periods],
                        dtype=int)

    # The guess does not decrease with rho (the integrators' initial_steps): where a
    # bound of rho gives the count of rho's floor, that is the count, and no eigenvalues
    # are needed (systems with few oscillations a period).
    floor = 1e-12 / T
    lowest, back = np.unique(floor * T, return_inverse=True)    # (one value, or a few)
    fine = guess(lowest, 1.0)[back.ravel()]
    bound = _radius_bounds(P, n, order, samples) * (1.0 + BOUND_MARGIN)
    ok = np.flatnonzero(np.isfinite(bound))
    settled = ok[guess(np.maximum(bound[ok], floor[ok]), T[ok]) == fine[ok]]
    rest = np.setdiff1d(np.arange(len(T)), settled)
    if rest.size:
        rows = (rest[:, None] * samples + np.arange(samples)[None, :]).ravel()
        fine[rest] = guess(_radii(flat[rows], P[rows], n, order, samples, T[rest]),
                           T[rest])
    return fine


def ladder_factor(order: int) -> float:
    """Ratio of successive step counts: 2, or less for high orders so that the
    coarsest of three levels stays in the asymptotic range (``r^(2p) <= 1e6``)."""
    return min(2.0, 10.0 ** (3.0 / order))


@dataclass(frozen=True)
class Outcome:
    """Where the step ladder of one point stopped.

    Attributes
    ----------
    level : Level
        The finest level (its monodromy and multipliers are the result's).
    error : float
        The truncation estimate of its multipliers.
    status : str
        ``"accuracy"`` (the estimate reached it), ``"floor"`` (the levels agree to their
        round-off: more steps cannot help), ``"limit"`` (the next level would pass the
        step limit), or ``"rough"`` (the coefficients converge at less than half the
        method's order on the step grid: they jump or kink inside the steps).
    """

    level: Level
    error: float
    status: str

    @property
    def converged(self) -> bool:
        return self.status in ("accuracy", "floor")


def _difference(a: Level, b: Level) -> float:
    """Largest change of the multipliers between two levels (paired one to one)."""
    return float(np.abs(match_multipliers(a.multipliers, b.multipliers)
                        - a.multipliers).max())


def _matrix_difference(a: Level, b: Level) -> float:
    """``||X_b - X_a||_F``, NaN without monodromies."""
    if a.X is None or b.X is None:
        return math.nan
    d = (b.X - a.X).ravel()
    return math.sqrt(float(d @ d))


def _differences(prev: list, new: list) -> list[tuple[float, float]]:
    """``(_difference(a, b), _matrix_difference(a, b))`` for each pair of levels ``a, b``
    of ``prev, new`` (one size): the matching of the multipliers batched where each entry
    of ``a`` has its own nearest entry of ``b`` (the rule between two levels; the others
    by :func:`~enginemount.monodromy.spectra.match_multipliers`), the same arithmetic as
    one pair at a time."""
    A = np.array([a.multipliers for a in prev])
    B = np.array([b.multipliers for b in new])
    cols = np.argmin(np.abs(A[:, :, None] - B[:, None, :]), axis=2)
    ordered = np.sort(cols, axis=1)
    own = (ordered[:, 1:] != ordered[:, :-1]).all(axis=1)
    d = np.abs(np.take_along_axis(B, cols, axis=1) - A).max(axis=1).tolist()
    if all(a.X is not None for a in prev) and all(b.X is not None for b in new):
        # the differences in one subtraction, each row's square sum as one pair's
        rows = (np.array([b.X for b in new]) - np.array([a.X for a in prev])).reshape(
            len(new), -1)
        dX = [math.sqrt(float(r @ r)) for r in rows]
    else:
        dX = [_matrix_difference(a, b) for a, b in zip(prev, new, strict=True)]
    return [(float(dg) if ok else _difference(a, b), x)
            for a, b, dg, ok, x in zip(prev, new, d, own.tolist(), dX, strict=True)]


class LevelChanges:
    """The changes between consecutive levels of many step ladders, computed a round at a
    time (:meth:`record`, batched) and handed to each ladder (:meth:`between`); a pair not
    recorded is computed when asked. The driver's bookkeeping: a ladder's result does not
    depend on whether its changes were recorded."""

    def __init__(self):
        self._known: dict[int, tuple] = {}

    def record(self, prev: list, new: list) -> None:
        """Compute the changes from ``prev[g]`` to ``new[g]`` (levels of one size; of
        mixed sizes nothing is recorded, and :meth:`between` computes each pair)."""
        if not prev or len({lv.multipliers.shape for lv in (*prev, *new)}) > 1:
            return
        for a, b, ch in zip(prev, new, _differences(prev, new), strict=True):
            self._known[id(b)] = (a, ch)

    def between(self, a: Level, b: Level) -> tuple[float, float]:
        """``(largest change of the multipliers, ||X_b - X_a||_F)`` from ``a`` to ``b``."""
        entry = self._known.pop(id(b), None)
        if entry is not None and entry[0] is a:
            return entry[1]
        return _difference(a, b), _matrix_difference(a, b)


#: The most by which the monodromies' round-off may exceed their model
#: (:attr:`~enginemount.monodromy.integrators.base.Level.matrix_floor`) and still be
#: taken for round-off when their differences stall: the model counts the running
#: product's size but not how much the rest of the period amplifies an error made inside
#: it (50 to 100 times on the Mathieu equation at q = 10).
STALL_MARGIN = 1e4


def _stalled(dX: float, dX_prev: float, matrix_floor: float) -> bool:
    """The monodromies' differences stopped falling (by half from one pair of levels to
    the next) at a size that round-off can explain (:data:`STALL_MARGIN`)."""
    return bool(math.isfinite(dX) and math.isfinite(dX_prev) and dX > 0.5 * dX_prev
                and dX <= STALL_MARGIN * matrix_floor)


def step_ladder(accuracy: float, integrator, max_steps: int, fine: int,
                changes: LevelChanges | None = None):
    """The step ladder of one point, as a generator: yields ``(steps, want_floor)``,
    receives the :class:`~enginemount.monodromy.integrators.base.Level` of that count,
    returns an :class:`Outcome`.

    ``fine`` is the initial count (:func:`initial_steps`); the integrator gives the
    first levels and the growth. RK4: levels ``fine/4, fine/2, fine, ...`` doubling, the
    observed ratio always used (capped at 16). Gauss-Legendre: levels grow by
    :func:`ladder_factor`; three levels give the observed convergence ratio, which is
    trusted only in the asymptotic range (:func:`asymptotic`); when the coarsest level
    would be too small for that (< 32 steps) or the guess was raised one level so that
    the middle level reaches the accuracy itself, the coarsest is skipped and the
    estimate is the plain difference of the last two levels.

    The ladder stops at the round-off floor when the last two multipliers differ by no
    more than 4 times their floor, or the last two monodromies by no more than 4 times
    theirs (:attr:`Level.matrix_floor`: the running product's largest norm, so a
    solution that grows inside the period and a multiplier pair that is double, on a
    tongue's edge, both stop there instead of running to the step limit). It stops as
    ``"rough"`` when the coefficients' roughness on the step grid falls at less than half
    the smooth rate (:func:`~enginemount.monodromy.smoothness.is_rough`): the order is
    lost, and differences of levels no longer bound the error. ``changes``: where the
    driver computed the changes between levels for many ladders at once.
    """
    changes = LevelChanges() if changes is None else changes
    order = integrator.order
    grow = integrator.grow
    measures, stages = integrator.nodes is not None, integrator.stages   # (properties)
    coarse, mid, skip_coarse = integrator.first_levels(fine)
    mid = min(mid, max_steps)
    skip_coarse = skip_coarse or coarse >= mid
    c_steps = coarse
    if skip_coarse:
        d_prev = math.inf
        lv_m = yield mid, False
    else:
        lv_c = yield coarse, False
        lv_m = yield mid, False
        d_prev = _difference(lv_m, lv_c)
        c_steps = lv_c.steps
    dX_prev = math.nan
    err = d_prev
    while True:
        N = grow(mid)
        if N > max_steps:    # the limit: the finest level computed is the result
            return Outcome(lv_m, err, "limit")
        lv_f = yield N, True
        d, dX = changes.between(lv_m, lv_f)
        if measures and is_rough(lv_m.roughness, lv_m.steps, lv_f.roughness, lv_f.steps,
                                 stages):
            return Outcome(lv_f, max(d, lv_f.floor), "rough")
        top = (lv_f.steps / lv_m.steps) ** order
        ratio = d_prev / d if d > 0 else top
        if not integrator.trusts(ratio, d_prev, (lv_m.steps / c_steps) ** order,
                                 lv_f.multipliers, c_steps):
            ratio = 2.0      # no extrapolation: the error is bounded by the difference
        err = d / (min(max(ratio, 2.0), top) - 1.0)
        stalled = _stalled(dX, dX_prev, lv_f.matrix_floor)
        if stalled:          # the monodromies agree no better: that is their error
            err = max(err, multiplier_bound(lv_f.kappa, dX, float(np.linalg.norm(lv_f.X))))
        # Differences down at the round-off floor: more steps cannot help.
        floor = err > accuracy and (d <= 4.0 * lv_f.floor or stalled
                                    or dX <= 4.0 * lv_f.matrix_floor)
        if err <= accuracy or floor:
            return Outcome(lv_f, err, "accuracy" if err <= accuracy else "floor")
        c_steps, mid, lv_m, d_prev, dX_prev = lv_m.steps, N, lv_f, d, dX


def asymptotic(ratio: float, d_prev: float, expected: float, b: np.ndarray,
                coarse_steps: int) -> bool:
    """Trust an observed convergence ratio of a high-order method only in its asymptotic
    range: the coarser difference small against the multipliers (a saturated coarse level
    bounds the ratio from above by chance), and the ratio at least ``expected^0.7``
    (order 2s with some margin; a double multiplier, which converges at half the order,
    gets the plain difference). Odd and even step counts can differ in error by a factor
    of 50 on strongly modulated coefficients (the SDOF equation at eps = 0.93 and 0.95),
    which this guards against: with ``expected^0.4`` a ratio of 91 between 2, 4 and 7
    steps passed and claimed 1e-7 for a true error of 4.6e-6. And the coarsest level has
    at least 32 steps: below that even ratios near theory mislead (order 24 at 1, 2, 3
    steps: ratio 2.9e5, claimed 1e-12, true 1e-8), while another level costs little."""
    return (coarse_steps >= 32 and d_prev <= 1e-2 * (1.0 + float(np.abs(b).max()))
            and ratio >= expected ** 0.7)
