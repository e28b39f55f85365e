"""Spectra of monodromy matrices and the integrals that check them.

:func:`block_spectra` gives the multipliers of a stack of monodromies block by block
(exactly uncoupled DOF groups) and, with the step counts, the round-off floor
:func:`conditioning_error` from the eigenvalue condition numbers (:func:`eig_kappa`);
:func:`match_multipliers` pairs the multipliers of two levels; and
:func:`periodic_trace_integrals` integrate ``tr P`` over the period for Liouville's
formula ``det X(T) = exp(integral of tr P)``.
"""

from __future__ import annotations

import math

import numpy as np

from enginemount.monodromy.assignment import linear_assignment
from enginemount.native.floquet_kernels import trace_kernel
from enginemount.periodic.coefficients import split_flat
from enginemount.periodic.samples import sample_at
from enginemount.periodic.structure import components
from enginemount.periodic.system import PeriodicSystem, sample_many

__all__ = ["block_spectra", "eig_kappa", "multiplier_bound", "conditioning_error",
           "match_multipliers", "periodic_trace_integral", "periodic_trace_integrals",
           "trace_integrals_of", "piecewise_trace_integral"]


def match_multipliers(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Reorder ``b`` to pair each entry with the nearest entry of ``a`` (one to one): the
    assignment of least total distance.

    When every entry of ``a`` has its own nearest entry of ``b`` (the row minima of the
    distance matrix fall in different columns, the rule between two levels of a step
    ladder), that pairing reaches the lower bound ``sum of row minima`` and is the
    optimum. Otherwise :func:`~enginemount.monodromy.assignment.linear_assignment`
    solves it (no ``scipy.optimize`` import, which cost workers half a second).
    """
    cost = np.abs(a[:, None] - b[None, :])
    cols = np.argmin(cost, axis=1)
    if len(set(cols.tolist())) == cols.size:     # (a set: np.unique costs 5 us a call)
        return b[cols]
    rows, cols = linear_assignment(cost)
    out = np.empty_like(b)
    out[rows] = b[cols]
    return out


def conditioning_error(X: np.ndarray, steps: int, peak: float | None = None) -> float:
    """Error of the multipliers that round-off alone leaves:
    ``max_i min(kappa_i ||E||, sqrt(||E|| ||X||_F))``.

    ``kappa_i = ||y_i|| ||x_i|| / |y_i^H x_i|`` is the condition number of eigenvalue
    ``i`` (left and right eigenvectors) and ``||E|| = 4 u sqrt(steps) peak`` the
    round-off accumulated in ``X`` over the step products (``u`` the unit round-off,
    ``peak`` the largest norm of the running product ``X(t)`` over the period, by default
    ``||X(T)||_F``: a solution that grows by 1e4 inside the period and decays again
    carries 1e4 times the round-off of ``||X(T)||``, as on the Mathieu equation at
    ``q = 10``). Near a double multiplier (a transition curve, a Jordan block) ``kappa``
    grows like ``||E||^(-1/2)``, and the square root, the perturbation of a Jordan block
    whose coupling is at most ``||X||``, bounds it: no step count does better, and a
    step-doubling estimate does not see it.
    """
    X = np.asarray(X, dtype=float)
    if not np.isfinite(X).all():
        return math.inf
    peaks = None if peak is None else [peak]
    return float(block_spectra(X[None], [steps], peaks)[1][0])


def block_spectra(Xs: np.ndarray, steps=None, peaks=None, with_kappa: bool = False):
    """Eigenvalues (and, with ``steps``, :func:`conditioning_error`, with ``peaks`` the
    running products' largest norms) of a stack of finite matrices, block by block where
    a matrix is exactly block-diagonal after a permutation (both off-diagonal parts
    exactly zero: the monodromy of uncoupled DOF groups,
    :func:`~enginemount.periodic.structure.dof_groups`). The spectrum is then exactly the
    union of the blocks' spectra, and each eigenvalue's condition number is its
    block's; ``||E||`` keeps the whole matrix's norm. Batched per block pattern.
    ``with_kappa``: also the largest eigenvalue condition number of each matrix (needs
    ``steps``)."""
    m = Xs.shape[1]
    w = np.empty((len(Xs), m), dtype=complex)
    cond = None if steps is None else np.empty(len(Xs))
    kappas = np.full(len(Xs), np.nan)
    patterns: dict[tuple, list[int]] = {}
    nz = Xs != 0
    nz |= nz.transpose(0, 2, 1)
    seen: dict[bytes, tuple] = {}           # one component search per distinct pattern
    keys = np.packbits(nz.reshape(len(Xs), -1), axis=1)
    if len(keys) and (keys == keys[0]).all():     # one pattern for all
        patterns[components(nz[0])] = list(range(len(Xs)))
    for k, key in enumerate(keys if not patterns else ()):
        kb = key.tobytes()
        blocks = seen.get(kb)
        if blocks is None:
            blocks = seen[kb] = components(nz[k])
        patterns.setdefault(blocks, []).append(k)
    for blocks, sel in patterns.items():
        sub = Xs if len(sel) == len(Xs) else Xs[sel]
        parts, kappa = [], np.zeros(len(sel))
        for blk in blocks:
            B = sub[:, blk][:, :, blk] if len(blocks) > 1 else sub
            if steps is None:
                parts.append(np.linalg.eigvals(B))
            else:
                wb, kb = eig_kappa(B)
                parts.append(wb)
                kappa = np.maximum(kappa, kb)
        w[sel] = np.concatenate(parts, axis=1)
        if steps is not None:
            st = np.asarray(steps, dtype=float)[sel]
            norm = np.linalg.norm(sub, axis=(1, 2))
            size = norm if peaks is None else np.maximum(norm, np.asarray(peaks)[sel])
            E = 4 * np.finfo(float).eps * np.sqrt(np.maximum(st, 1.0)) * size
            cap = np.sqrt(E * np.maximum(1.0, norm))
            cond[sel] = np.minimum(kappa * E, cap)
            kappas[sel] = kappa
    return (w, cond, kappas) if with_kappa else (w, cond)


def multiplier_bound(kappa: float, delta: float, norm: float) -> float:
    """How far the multipliers can move when the monodromy moves by ``delta``
    (Frobenius): ``min(kappa delta, sqrt(delta max(1, norm)))``, first order for simple
    multipliers, the square root of a Jordan block's perturbation (its coupling at most
    ``norm = ||X||``) next to a double one."""
    if not np.isfinite(delta):
        return math.inf
    first = kappa * delta if np.isfinite(kappa) else math.inf
    return float(min(first, math.sqrt(delta * max(1.0, norm))))


def eig_kappa(Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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


def periodic_trace_integral(system: PeriodicSystem, points: int = 16,
                            max_points: int = 4096, native: bool = True) -> float:
    """Integral of ``tr P = -tr(M^-1 D)`` over one period, for Liouville's formula.

    The trapezoidal rule on equispaced points, which converges geometrically for a
    smooth periodic integrand; the number of points doubles from ``points`` until two
    successive values agree to ``1e-14 (1 + |value|)`` (or ``max_points``). The nodes of
    the coarser rule are reused. It depends only on the crank-angle content of the
    coefficients, not on the speed: 32 points for the engine models. ``native``: the
    compiled ``tr(M^-1 D)`` when there is one (False: numpy; the same to round-off).
    """
    return float(periodic_trace_integrals([system], points, max_points, native)[0])


def periodic_trace_integrals(systems, points: int = 16, max_points: int = 4096,
                             native: bool = True) -> np.ndarray:
    """:func:`periodic_trace_integral` of several systems, sampled together."""
    systems = list(systems)
    if not systems:
        return np.zeros(0)
    n = systems[0].n
    fast = trace_kernel() if native else None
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


def piecewise_trace_integral(system: PeriodicSystem, nodes: int = 16,
                             max_parts: int = 4096) -> float:
    """Integral of ``tr P`` over the period for a system with breakpoints: composite
    Gauss-Legendre (``nodes`` points per part) on each piece between breakpoints, the
    parts doubling until two successive values agree to ``1e-14 (1 + |value|)`` (the
    periodic trapezoidal rule converges slowly across a jump)."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    x, w = (x + 1.0) / 2.0, w / 2.0
    edges = np.array([0.0, *system.breakpoints, system.period])

    def total(parts: int) -> float:
        t, weights = [], []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            h = (b - a) / parts
            t.append((a + (np.arange(parts)[:, None] + x[None, :]) * h).ravel())
            weights.append(np.tile(w * h, parts))
        c = system.evaluate(np.concatenate(t))
        tr = np.einsum("kij,kji->k", np.linalg.inv(c.M), c.D)
        return -float(np.dot(np.concatenate(weights), tr))

    parts = 1
    value = total(parts)
    while parts < max_parts:
        parts *= 2
        new = total(parts)
        if abs(new - value) <= 1e-14 * (1.0 + abs(new)):
            return new
        value = new
    return value


def _constant_trace(system) -> bool:
    """True when ``M`` and ``D`` do not depend on ``t`` (known from the coefficient
    Function's structure): ``tr P`` is then constant."""
    if system.backend != "casadi":
        return False
    return not any(key in ("M", "D") for key, *_ in system.sampler.varying)


def trace_integrals_of(systems, native: bool = True) -> np.ndarray:
    """Integrals of ``tr P`` over the period: ``T tr P`` from one sample where ``M`` and
    ``D`` are constant, else :func:`periodic_trace_integrals` for smooth systems and
    :func:`piecewise_trace_integral` for systems with breakpoints."""
    systems = list(systems)
    out = np.zeros(len(systems))
    known: dict[int, bool] = {}        # per coefficient Function (the points of a family)
    constant = []
    for g, sy in enumerate(systems):
        key = id(sy.coefficients) if sy.backend == "casadi" else -1 - g
        if key not in known:
            known[key] = _constant_trace(sy)
        if known[key]:
            constant.append(g)
    if constant:
        group = [systems[g] for g in constant]
        flat = sample_at(group, np.zeros(len(group)), np.arange(len(group)))
        c = split_flat(flat, group[0].n, np.zeros(len(group)))
        tr = np.trace(np.linalg.solve(c.M, c.D), axis1=1, axis2=2)
        out[constant] = -tr * np.array([sy.period for sy in group])
    done = set(constant)
    smooth = [g for g, sy in enumerate(systems) if not sy.breakpoints and g not in done]
    if smooth:
        out[smooth] = periodic_trace_integrals([systems[g] for g in smooth], native=native)
    for g, sy in enumerate(systems):
        if sy.breakpoints and g not in done:
            out[g] = piecewise_trace_integral(sy)
    return out
