"""Floquet multipliers of a :class:`~enginemount.system.PeriodicSystem`.

The monodromy matrix ``X(T)`` is integrated by ``s``-stage Gauss-Legendre collocation
(order ``2s``, :mod:`enginemount.gauss`; ``"gauss16"`` is the default) or by classical
RK4 (:mod:`enginemount.rk4`, the paper's method and the reference). The number of steps
is chosen for a requested accuracy on the multipliers by step doubling: the multipliers
at three step counts ``N_c < N_m < N_f`` (ratio 2 for RK4, ``10^(3/order)`` for high
orders) are matched one to one, and the observed convergence ratio
``r = |b_m - b_c| / |b_f - b_m|`` (16 for RK4 in the asymptotic range, 4 near a double
multiplier) gives the Richardson estimate ``|b_f - b_m| / (r - 1)`` of the error of the
reported ``b_f``. For Gauss the ratio is trusted only in the asymptotic range
(:func:`_asymptotic`), else the estimate is the plain difference.

Every result also carries the Liouville residual
``|det X(T) - exp(integral of tr P over [0, T])|``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from enginemount.errors import ModelError
from enginemount.monodromy.integrators.gauss import (
    check_samples,
    components,
    monodromy_gauss_many,
    pade_error_constant,
    segment_groups,
)
from enginemount.native.floquet_kernels import trace_kernel
from enginemount.monodromy.integrators.rk4 import monodromy_rk4
from enginemount.periodic.system import (
    PeriodicSystem,
    sample_many,
    split_flat,
    state_matrices,
)

__all__ = ["FloquetResult", "floquet", "initial_steps", "sort_multipliers", "conditioning_error",
           "match_multipliers", "MAX_STEPS", "parse_method", "DEFAULT_METHOD",
           "periodic_trace_integral", "periodic_trace_integrals", "floquet_many",
           "initial_steps_many"]

#: Integrator of :func:`floquet` unless told otherwise: Gauss-Legendre, order 16.
DEFAULT_METHOD = "gauss16"

#: Upper limit of RK4 steps per period in the automatic selection.
MAX_STEPS = 2**21


@dataclass(frozen=True)
class FloquetResult:
    """Floquet analysis of one periodic system.

    Attributes
    ----------
    multipliers : ndarray, shape (2n,), complex
        Eigenvalues ``b_i`` of the monodromy matrix, by decreasing modulus.
    monodromy : ndarray, shape (2n, 2n), or None
        ``X(T)`` from ``X(0) = I``, state ``[q; q']``. None where the caller asked for
        the multipliers only (``keep_monodromy=False``: sweeps and charts, which would
        otherwise hold and ship a 2n x 2n matrix per point for nothing).
    period : float
        ``T``, s.
    steps : int
        Integrator steps over one period used for ``monodromy``.
    error_estimate : float
        Estimated absolute error of the multipliers: the larger of the step-doubling
        (truncation) estimate and :func:`conditioning_error` (round-off amplified by
        the eigenvalue condition, which dominates next to a double multiplier).
    liouville_residual : float
        ``|det X(T) - exp(integral of tr P dt)|``.
    trace_integral : float
        Integral of ``tr P`` over one period: Simpson's rule on the RK4 nodes, or for
        Gauss-Legendre the converged periodic trapezoidal rule
        (:func:`periodic_trace_integral`).
    accuracy : float or None
        Requested accuracy, None when the steps were fixed.
    converged : bool
        False when the automatic selection stopped at :data:`MAX_STEPS` before its
        truncation estimate reached ``accuracy``. Also True when the differences
        between step counts fell to the round-off floor (:func:`conditioning_error`),
        where more steps cannot help: ``error_estimate`` then exceeds ``accuracy`` and
        says what is reachable.
    method : str
        Integrator: ``"rk4"`` or ``"gauss<order>"``.
    """

    multipliers: np.ndarray
    monodromy: np.ndarray | None
    period: float
    steps: int
    error_estimate: float
    liouville_residual: float
    trace_integral: float
    accuracy: float | None
    converged: bool
    method: str = "rk4"

    @property
    def instability_factor(self) -> float:
        """``j = max |b_i|``, dimensionless."""
        return float(np.abs(self.multipliers).max())

    @property
    def exponents(self) -> np.ndarray:
        """Characteristic exponents ``a_i = log(b_i) / T`` (principal log), 1/s."""
        return np.log(self.multipliers.astype(complex)) / self.period

    @property
    def tolerance(self) -> float:
        """Margin on ``j - 1`` below which the verdict is 'marginal'."""
        return max(self.error_estimate, 1e-10)

    @property
    def stability(self) -> str:
        """``"unstable"`` if ``j > 1 + tolerance``, ``"asymptotically stable"`` if
        ``j < 1 - tolerance``, else ``"marginally stable"`` (on the unit circle within the
        error estimate)."""
        j = self.instability_factor
        if j > 1 + self.tolerance:
            return "unstable"
        if j < 1 - self.tolerance:
            return "asymptotically stable"
        return "marginally stable"

    @property
    def stable(self) -> bool:
        """True unless a multiplier lies outside the unit circle by more than the error."""
        return self.stability != "unstable"

    def plot(self, ax=None):
        """Multipliers on the unit circle; see :func:`enginemount.plotting.plot_multipliers`."""
        from enginemount.report.plotting import plot_multipliers

        return plot_multipliers(self, ax=ax)


def sort_multipliers(b: np.ndarray) -> np.ndarray:
    """Sort by decreasing modulus, then by decreasing real part, then imaginary part."""
    b = np.asarray(b, dtype=complex)
    order = np.lexsort((-b.imag, -b.real, -np.round(np.abs(b), 12)))
    return b[order]


def match_multipliers(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Reorder ``b`` to pair each entry with the nearest entry of ``a`` (one to one)."""
    cost = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(cost)
    out = np.empty_like(b)
    out[rows] = b[cols]
    return out


def parse_method(method: str) -> int:
    """Stages of a method name: 0 for ``"rk4"``, ``s`` for ``"gauss<2s>"``.

    >>> parse_method("rk4"), parse_method("gauss16")
    (0, 8)
    """
    if method == "rk4":
        return 0
    if isinstance(method, str) and method.startswith("gauss") and method[5:].isdigit():
        order = int(method[5:])
        if order % 2 == 0 and 2 <= order <= 40:
            return order // 2
    raise ValueError(f"`method` must be 'rk4' or 'gauss<order>' with an even order from 2 "
                     f"to 40 (e.g. 'gauss16'), got {method!r}")


def _spectral_radii(systems, samples: int) -> np.ndarray:
    """Largest ``|eigenvalue|`` of ``P(t)`` over ``samples`` equispaced times, per system."""
    systems = list(systems)
    n = systems[0].n
    t = [np.linspace(0.0, sy.period, samples, endpoint=False) for sy in systems]
    flat, which = sample_many(systems, t)
    tt = np.concatenate(t)
    check_samples(flat, n, tt, which)   # these too: equispaced times may hit a singular M
    P = state_matrices(split_flat(flat, n, tt))
    # Group by group where a system's DOFs split (its own samples, as the stepping
    # does): each group's state matrix has the group's eigenvalues.
    G = len(systems)
    rows = np.arange(G * samples).reshape(G, samples)
    patterns: dict[tuple, list[int]] = {}
    for g, groups in enumerate(segment_groups(flat, np.full(G, samples), n)):
        patterns.setdefault(groups, []).append(g)
    rho = np.empty(G)
    for groups, members in patterns.items():
        sub = P[rows[members].ravel()]
        r = np.zeros(len(sub))
        for grp in groups:
            idx = list(grp) + [n + i for i in grp]
            block = sub if len(groups) == 1 else sub[:, idx][:, :, idx]
            r = np.maximum(r, np.abs(np.linalg.eigvals(block)).max(axis=1))
        rho[members] = r.reshape(len(members), samples).max(axis=1)
    return np.maximum(rho, 1e-12 / np.array([sy.period for sy in systems]))


def initial_steps(system: PeriodicSystem, accuracy: float, samples: int = 32,
                  method: str = "rk4") -> int:
    """First guess of the steps per period for an accuracy on the multipliers.

    From the largest eigenvalue modulus ``rho`` of ``P(t)`` over the period: the RK4
    phase error over one period is about ``rho T (h rho)^4 / 120``; that of ``s``-stage
    Gauss-Legendre ``rho T c_s (h rho)^(2s)`` with ``c_s`` the Pade error constant.
    The step doubling that follows corrects the guess (the time variation of the
    coefficients, which this ignores, can need more steps at high speeds).
    """
    return int(initial_steps_many([system], accuracy, samples, method)[0])


def initial_steps_many(systems, accuracy: float, samples: int = 32,
                       method: str = "rk4") -> np.ndarray:
    """:func:`initial_steps` of several systems (batched sampling and eigenvalues);
    Gauss-Legendre samples ``P`` at 3 times (an odd number: coefficients of period
    ``T/2`` are not seen twice at the same phase), RK4 at ``samples``."""
    stages = parse_method(method)
    systems = list(systems)
    rhoT = _spectral_radii(systems, samples if stages == 0 else min(samples, 3)) \
        * np.array([sy.period for sy in systems])
    out = []
    for x in rhoT:
        if stages == 0:
            hrho = min(0.5, (120.0 * accuracy / max(x, 1e-300)) ** 0.25)
        else:
            c = pade_error_constant(stages)
            hrho = min(3.0, (0.25 * accuracy / (c * max(x, 1e-300))) ** (1.0 / (2 * stages)))
        out.append(int(min(MAX_STEPS, max(8 if stages == 0 else 3, math.ceil(x / hrho)))))
    return np.array(out, dtype=int)


def _ladder_factor(order: int) -> float:
    """Ratio of successive step counts: 2, or less for high orders so that the
    coarsest of three levels stays in the asymptotic range (``r^(2p) <= 1e6``)."""
    return min(2.0, 10.0 ** (3.0 / order))


def _eig(X: np.ndarray) -> np.ndarray:
    return np.linalg.eigvals(X)


def floquet(system: PeriodicSystem, accuracy: float = 1e-8, steps: int | None = None,
            kernel: str = "numpy", max_steps: int = MAX_STEPS,
            extrapolate: bool = False, method: str = DEFAULT_METHOD) -> FloquetResult:
    """Floquet multipliers of ``system`` from its monodromy matrix.

    Parameters
    ----------
    system : PeriodicSystem
    accuracy : float
        Requested absolute accuracy of the multipliers (ignored if ``steps`` given).
    steps : int, optional
        Fix the steps per period. The error is still estimated, from a second
        integration with ``2 * steps``.
    kernel : {"numpy", "casadi"}
        RK4 step-matrix kernel, see :func:`enginemount.rk4.monodromy_rk4` (method
        ``"rk4"`` only).
    max_steps : int
        Limit of the automatic selection.
    method : str
        ``"rk4"``: classical RK4 (the paper's method and the reference).
        ``"gauss<2s>"``: ``s``-stage Gauss-Legendre of order ``2s``, A-stable and
        symplectic (undamped Lagrangian systems keep their multipliers on the circle),
        see :mod:`enginemount.gauss`; ``"gauss16"`` needs about 300 times fewer steps
        than RK4 at 1e-8 on the engine at low speed. Successive step counts grow by
        ``min(2, 10^(3/order))`` for high orders.
    extrapolate : bool
        Report the multipliers of the Richardson-extrapolated monodromy
        ``(16 X_2N - X_N) / 15`` (error O(h^5) instead of O(h^4); 2 to 4 times fewer
        steps at 1e-8 on the engine model). The error estimate is then the full difference
        between two successive extrapolations (no division), and ``monodromy`` is the
        extrapolated matrix. Automatic step selection only.

    Returns
    -------
    FloquetResult

    Examples
    --------
    Undamped oscillator ``q'' + q = 0`` over ``T = 1``: multipliers ``exp(+-i)``.

    >>> import numpy as np
    >>> from enginemount import PeriodicSystem, floquet
    >>> r = floquet(PeriodicSystem(M=1.0, D=0.0, K=1.0, period=1.0))
    >>> np.allclose(sorted(r.multipliers, key=np.imag), [np.exp(-1j), np.exp(1j)])
    True
    >>> r.stability
    'marginally stable'
    """
    if not (np.isfinite(accuracy) and accuracy > 0):
        raise ValueError(f"`accuracy` must be > 0, got {accuracy}")

    stages = parse_method(method)
    order = 4 if stages == 0 else 2 * stages
    if extrapolate and stages:
        raise ValueError("`extrapolate` applies to method 'rk4' only")
    if kernel != "numpy" and stages:
        raise ValueError(f"`kernel` {kernel!r} applies to method 'rk4' only")

    def level(N):
        if stages:
            # the trace integral comes from periodic_trace_integral
            X, tr = monodromy_gauss_many([system], [N], stages)[0], None
        else:
            X, tr = monodromy_rk4(system, N, kernel=kernel)
        return X, tr, _eig(X)

    if steps is not None:
        steps = int(steps)
        if steps < 1:
            raise ValueError(f"`steps` must be >= 1, got {steps}")
        X, tr, b = level(steps)
        _, _, b2 = level(2 * steps)
        r = 2.0 ** order
        err = float(np.abs(match_multipliers(b, b2) - b).max()) * r / (r - 1)
        if stages:
            tr = periodic_trace_integral(system)
        return _result(system, X, tr, b, steps, err, None, True, method)

    if extrapolate:
        return _extrapolated(system, accuracy, level, max_steps)
    if stages:
        return floquet_many([system], accuracy, method=method, max_steps=max_steps)[0]
    # RK4: the same ladder, one level at a time (each level's trace from its own nodes)
    ladder = _ladder(accuracy, 0, max_steps, initial_steps(system, accuracy))
    request = next(ladder)
    while True:
        N, want_cond = request
        X, tr, b = level(N)
        try:
            request = ladder.send((X, b, conditioning_error(X, N) if want_cond else math.nan))
        except StopIteration as stop:
            X_f, b_f, N, err, converged, cond = stop.value
            return _result(system, X_f, tr, b_f, N, err, accuracy, converged, method, cond)


def floquet_many(systems, accuracy: float = 1e-8, method: str = DEFAULT_METHOD,
                 max_steps: int = MAX_STEPS,
                 keep_monodromy: bool = True) -> list[FloquetResult]:
    """:func:`floquet` (automatic steps) for many systems at once.

    For Gauss-Legendre, every point runs its own step ladder (:func:`_ladder`),
    and the levels that all points need next are integrated together
    (:func:`~enginemount.gauss.monodromy_gauss_many`) and their eigenvalues computed
    in one batched call: the per-call overhead that dominates a fast point is paid once
    per round instead of once per point. Each point's result does not depend on the
    other points (tested), and ``floquet(s)`` is ``floquet_many([s])[0]``. RK4: one
    :func:`floquet` call per system. ``keep_monodromy=False``: the results' ``monodromy``
    is None (everything else the same).
    """
    systems = list(systems)
    if not (np.isfinite(accuracy) and accuracy > 0):
        raise ValueError(f"`accuracy` must be > 0, got {accuracy}")
    stages = parse_method(method)
    if stages == 0:
        out = [floquet(sy, accuracy, method=method, max_steps=max_steps) for sy in systems]
        return out if keep_monodromy else [replace(r, monodromy=None) for r in out]
    if len(systems) > 1:
        try:
            return _many(systems, accuracy, stages, method, max_steps, keep_monodromy)
        except ModelError:
            pass       # find the failing point and raise its own message, below
        return [_many([sy], accuracy, stages, method, max_steps, keep_monodromy)[0]
                for sy in systems]
    return _many(systems, accuracy, stages, method, max_steps, keep_monodromy)


def _many(systems, accuracy, stages, method, max_steps, keep_monodromy=True):
    fine = initial_steps_many(systems, accuracy, method=method)
    ladders = [_ladder(accuracy, stages, max_steps, int(f)) for f in fine]
    done: list[tuple | None] = [None] * len(systems)
    pending = {g: next(lad) for g, lad in enumerate(ladders)}
    first = True
    while pending:
        idx = list(pending)
        counts = np.array([pending[g][0] for g in idx])
        Xs = np.stack(monodromy_gauss_many([systems[g] for g in idx], counts, stages,
                                           check=first))
        first = False
        want = np.array([pending[g][1] for g in idx], dtype=bool)
        b = np.empty((len(idx), Xs.shape[1]), dtype=complex)
        cond = np.full(len(idx), np.nan)
        if (~want).any():
            b[~want] = _block_spectra(Xs[~want])[0]
        if want.any():
            b[want], cond[want] = _block_spectra(Xs[want], counts[want])
        for k, g in enumerate(idx):
            try:
                pending[g] = ladders[g].send((Xs[k], b[k], float(cond[k])))
            except StopIteration as stop:
                done[g] = stop.value
                del pending[g]
    traces = periodic_trace_integrals(systems)
    return [_result(sy, X, tr, b, N, err, accuracy, conv, method, cond, keep_monodromy)
            for sy, tr, (X, b, N, err, conv, cond) in zip(systems, traces, done, strict=True)]


def _ladder(accuracy, stages, max_steps, fine):
    """The step ladder of one point, as a generator: yields ``(steps, want_cond)``,
    receives ``(X, multipliers, conditioning_error or nan)``, returns
    ``(X, multipliers, steps, error_estimate, converged, conditioning_error)``.

    ``fine`` is the initial count (:func:`initial_steps`). RK4 (``stages == 0``):
    levels ``fine/4, fine/2, fine, ...`` doubling, the observed ratio always used
    (capped at 16). Gauss-Legendre: levels grow by :func:`_ladder_factor`; three levels
    give the observed convergence ratio, which is trusted only in the asymptotic range
    (:func:`_asymptotic`); when the coarsest level would be too small for that (< 32
    steps) or the guess was raised one level so that the middle level reaches the
    accuracy itself, the coarsest is skipped and the estimate is the plain difference of
    the last two levels.
    """
    order = 4 if stages == 0 else 2 * stages
    if stages == 0:
        mid = max(2, fine // 2)
        coarse = mid // 2 if mid >= 4 else mid
        skip_coarse = False

        def grow(k):
            return 2 * k
    else:
        r = _ladder_factor(order)
        aimed_up = fine < 32 * r * r
        if aimed_up:
            fine = math.ceil(r * fine)
        mid = max(2, round(fine / r))
        coarse = max(1, min(mid - 1, round(fine / r**2)))
        skip_coarse = coarse < 32 or aimed_up

        def grow(k):
            return max(k + 1, math.ceil(r * k))

    c_steps = coarse
    if skip_coarse:
        d_prev = math.inf
        _, b_m, _ = yield mid, False
    else:
        _, b_c, _ = yield coarse, False
        _, b_m, _ = yield mid, False
        d_prev = float(np.abs(match_multipliers(b_m, b_c) - b_m).max())
    while True:
        N = grow(mid)
        X_f, b_f, cond = yield N, True
        d = float(np.abs(match_multipliers(b_m, b_f) - b_m).max())
        top = (N / mid) ** order
        ratio = d_prev / d if d > 0 else top
        if stages and not _asymptotic(ratio, d_prev, (mid / c_steps) ** order, b_f,
                                      c_steps):
            ratio = 2.0      # no extrapolation: the error is bounded by the difference
        err = d / (min(max(ratio, 2.0), top) - 1.0)
        # Differences down at the round-off floor: more steps cannot help.
        floor = err > accuracy and d <= 4.0 * cond
        if err <= accuracy or floor or grow(N) > max_steps:
            return X_f, b_f, N, err, err <= accuracy or floor, cond
        c_steps, mid, b_m, d_prev = mid, N, b_f, d


def periodic_trace_integral(system: PeriodicSystem, points: int = 16,
                            max_points: int = 4096) -> float:
    """Integral of ``tr P = -tr(M^-1 D)`` over one period, for Liouville's formula.

    The trapezoidal rule on equispaced points, which converges geometrically for a
    smooth periodic integrand; the number of points doubles from ``points`` until two
    successive values agree to ``1e-14 (1 + |value|)`` (or ``max_points``). The nodes of
    the coarser rule are reused. It depends only on the crank-angle content of the
    coefficients, not on the speed: 32 points for the engine models.
    """
    return float(periodic_trace_integrals([system], points, max_points)[0])


def periodic_trace_integrals(systems, points: int = 16, max_points: int = 4096) -> np.ndarray:
    """:func:`periodic_trace_integral` of several systems, sampled together."""
    systems = list(systems)
    if not systems:
        return np.zeros(0)
    n = systems[0].n
    fast = trace_kernel()
    T = np.array([sy.period for sy in systems])

    def totals(active, N, offset):
        t = [(np.arange(N) + offset) * (T[g] / N) for g in active]
        flat, which = sample_many([systems[g] for g in active], t)
        if fast is not None:
            tr, bad = fast(flat, n)
        if fast is None or bad:
            c = split_flat(flat, n, np.concatenate(t))
            tr = np.einsum("kij,kji->k", np.linalg.inv(c.M), c.D)
        return -np.bincount(which, weights=tr, minlength=len(active))

    N = int(points)
    active = list(range(len(systems)))
    s = totals(active, N, 0.0)
    value = s * T / N
    while active and N < max_points:
        s_new = s + totals(active, N, 0.5)
        N *= 2
        new = s_new * T[active] / N
        settled = np.abs(new - value[active]) <= 1e-14 * (1.0 + np.abs(new))
        value[active] = new
        keep = ~settled
        active = [g for g, k in zip(active, keep, strict=True) if k]
        s = s_new[keep]
    return value


def _asymptotic(ratio: float, d_prev: float, expected: float, b: np.ndarray,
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


def _extrapolated(system, accuracy, level, max_steps) -> FloquetResult:
    """Richardson extrapolation of successive RK4 monodromy matrices (see ``floquet``)."""
    N = max(4, initial_steps(system, accuracy ** 0.8) // 4)
    X_c, _, _ = level(N)
    X_m, _, _ = level(2 * N)
    E_prev = (16 * X_m - X_c) / 15
    b_prev = _eig(E_prev)
    N *= 2
    while True:
        X_f, tr_f, _ = level(2 * N)
        E = (16 * X_f - X_m) / 15
        b = _eig(E)
        err = float(np.abs(match_multipliers(b_prev, b) - b_prev).max())
        N *= 2
        if err <= accuracy or 2 * N > max_steps:
            return _result(system, E, tr_f, b, N, err, accuracy, err <= accuracy)
        X_m, b_prev = X_f, b


def conditioning_error(X: np.ndarray, steps: int) -> float:
    """Error of the multipliers that round-off alone leaves: ``max_i kappa_i ||E||``.

    ``kappa_i = ||y_i|| ||x_i|| / |y_i^H x_i|`` is the condition number of eigenvalue
    ``i`` (left and right eigenvectors) and ``||E|| = 4 u sqrt(steps) ||X||_F`` the
    round-off accumulated in ``X`` over the step products (``u`` the unit round-off).
    Near a double multiplier (a transition curve, a Jordan block) ``kappa`` grows like
    ``||E||^(-1/2)`` and this tends to ``sqrt(||E||)``, about 1e-8 for ``||X|| ~ 1``: no
    step count does better, and a step-doubling estimate does not see it.
    """
    X = np.asarray(X, dtype=float)
    if not np.isfinite(X).all():
        return math.inf
    return float(_block_spectra(X[None], [steps])[1][0])


def _block_spectra(Xs: np.ndarray, steps=None) -> tuple[np.ndarray, np.ndarray | None]:
    """Eigenvalues (and, with ``steps``, :func:`conditioning_error`) of a stack of finite
    matrices, block by block where a matrix is exactly block-diagonal after a
    permutation (both off-diagonal parts exactly zero: the monodromy of uncoupled DOF
    groups, :func:`~enginemount.gauss.dof_groups`). The spectrum is then exactly the
    union of the blocks' spectra, and each eigenvalue's condition number is its
    block's; ``||E||`` keeps the whole matrix's norm. Batched per block pattern."""
    m = Xs.shape[1]
    w = np.empty((len(Xs), m), dtype=complex)
    cond = None if steps is None else np.empty(len(Xs))
    patterns: dict[tuple, list[int]] = {}
    for k, X in enumerate(Xs):
        nz = X != 0
        patterns.setdefault(components(nz | nz.T), []).append(k)
    for blocks, sel in patterns.items():
        sub = Xs[sel]
        parts, kappa = [], np.zeros(len(sel))
        for blk in blocks:
            B = sub[:, blk][:, :, blk] if len(blocks) > 1 else sub
            if steps is None:
                parts.append(np.linalg.eigvals(B))
            else:
                wb, kb = _eig_kappa(B)
                parts.append(wb)
                kappa = np.maximum(kappa, kb)
        w[sel] = np.concatenate(parts, axis=1)
        if steps is not None:
            st = np.asarray(steps, dtype=float)[sel]
            E = (4 * np.finfo(float).eps * np.sqrt(np.maximum(st, 1.0))
                 * np.linalg.norm(sub, axis=(1, 2)))
            cap = np.sqrt(E * np.maximum(1.0, np.abs(w[sel]).max(axis=1)))
            cond[sel] = np.minimum(kappa * E, cap)
    return w, cond


def _eig_kappa(Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and the largest eigenvalue condition number of each matrix.

    With right eigenvectors ``V`` (columns) the left ones are the rows of ``V^-1``
    (``y_i^H x_i = 1``), so ``kappa_i = ||x_i|| ||(V^-1)_i||``; infinite for an exactly
    defective matrix. Batched numpy calls.
    """
    w, V = np.linalg.eig(Xs)
    kappa = np.full(len(Xs), np.inf)
    try:
        W = np.linalg.inv(V)
        kappa = (np.linalg.norm(V, axis=1) * np.linalg.norm(W, axis=2)).max(axis=1)
    except np.linalg.LinAlgError:
        for k in range(len(Xs)):
            try:
                Wk = np.linalg.inv(V[k])
                kappa[k] = (np.linalg.norm(V[k], axis=0) * np.linalg.norm(Wk, axis=1)).max()
            except np.linalg.LinAlgError:
                pass
    return w, np.where(np.isfinite(kappa), kappa, np.inf)


def _result(system, X, tr, b, steps, err, accuracy, converged,
            method="rk4", cond=None, keep_monodromy=True) -> FloquetResult:
    with np.errstate(over="ignore", invalid="ignore"):
        det = float(np.linalg.det(X))
    liouville = abs(det - math.exp(tr)) if tr < 700 else math.inf
    err = max(float(err), conditioning_error(X, steps) if cond is None else cond)
    return FloquetResult(multipliers=sort_multipliers(b),
                         monodromy=X if keep_monodromy else None, period=system.period,
                         steps=int(steps), error_estimate=float(err),
                         liouville_residual=float(liouville), trace_integral=float(tr),
                         accuracy=accuracy, converged=bool(converged), method=method)
