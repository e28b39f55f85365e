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

from enginemount.native.floquet_kernels import trace_kernel
from enginemount.periodic.coefficients import split_flat
from enginemount.periodic.structure import components
from enginemount.periodic.system import PeriodicSystem, sample_many

__all__ = ["block_spectra", "eig_kappa", "conditioning_error", "match_multipliers",
           "periodic_trace_integral", "periodic_trace_integrals"]


def match_multipliers(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Reorder ``b`` to pair each entry with the nearest entry of ``a`` (one to one): the
    assignment of least total distance.

    When every entry of ``a`` has its own nearest entry of ``b`` (the row minima of the
    distance matrix fall in different columns, the rule between two levels of a step
    ladder), that pairing reaches the lower bound ``sum of row minima`` and is the
    optimum. Otherwise SciPy's ``linear_sum_assignment`` solves it; SciPy's optimisation
    package is imported only then (it costs about half a second of start-up).
    """
    cost = np.abs(a[:, None] - b[None, :])
    cols = np.argmin(cost, axis=1)
    if np.unique(cols).size == cols.size:
        return b[cols]
    from scipy.optimize import linear_sum_assignment  # only for a contested pairing

    rows, cols = linear_sum_assignment(cost)
    out = np.empty_like(b)
    out[rows] = b[cols]
    return out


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
    return float(block_spectra(X[None], [steps])[1][0])


def block_spectra(Xs: np.ndarray, steps=None) -> tuple[np.ndarray, np.ndarray | None]:
    """Eigenvalues (and, with ``steps``, :func:`conditioning_error`) of a stack of finite
    matrices, block by block where a matrix is exactly block-diagonal after a
    permutation (both off-diagonal parts exactly zero: the monodromy of uncoupled DOF
    groups, :func:`~enginemount.periodic.structure.dof_groups`). The spectrum is then exactly the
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
                wb, kb = eig_kappa(B)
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
