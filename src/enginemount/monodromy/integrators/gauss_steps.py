"""Gauss-Legendre steps of ``M(t) q'' + D(t) q' + K(t) q = 0`` over one period.

The ``s``-stage Gauss-Legendre method is applied to the second-order form directly, so
no ``M^-1`` is formed. With stage accelerations ``a_i`` (velocity stages eliminated),

    M_i a_i + sum_k (h a_ik D_i + h^2 (A^2)_ik K_i) a_k = -K_i q0 - (h c_i K_i + D_i) v0

one ``sn x sn`` solve per step with the ``2n`` columns of ``[q0, v0] = I``, and

    q1 = q0 + h v0 + h^2 sum_i (b A)_i a_i,    v1 = v0 + h sum_i b_i a_i.

This is algebraically the same step as the first-order collocation (``2sn`` unknowns)
at a quarter of its unknowns' cube (tested against it).

A first-order system ``M x' + D x = 0`` (:meth:`PeriodicSystem.first_order
<enginemount.periodic.system.PeriodicSystem.first_order>`: ``M = I``, ``D = -A``) is
stepped in its own form, the stage derivatives ``k_i`` from

    M_i k_i + sum_k h a_ik D_i k_k = -D_i x0,      x1 = x0 + h sum_i b_i k_i,

one ``sn x sn`` solve with ``n`` columns (the velocity block of the second-order step
with ``K = 0``).

The steps are equal between the system's breakpoints
(:meth:`~enginemount.periodic.system.PeriodicSystem.runs`). Besides the monodromy, each
computation reports what it saw (a :class:`Product`): the largest norm of the running
product over the steps, from which the round-off floor of the multipliers follows (a
solution that grows by 1e4 inside the period carries 1e4 times the round-off of one
that does not), and the roughness of the coefficients on the step grid
(:class:`~enginemount.monodromy.smoothness.RoughnessMeter`).
"""

from __future__ import annotations

import math

import numpy as np

from enginemount.errors import ModelError
from enginemount.monodromy.integrators.base import Product
from enginemount.monodromy.integrators.gauss_large import (
    LARGE_STAGE_SIZE,
    is_large,
    large_product,
)
from enginemount.monodromy.integrators.gauss_tableau import gauss_tableau, kernel_tableau
from enginemount.monodromy.smoothness import RoughnessMeter
from enginemount.native.floquet_kernels import segments_kernel
from enginemount.periodic.checks import check_mass, check_samples
from enginemount.periodic.samples import sample_at
from enginemount.periodic.structure import segment_groups, segment_peaks
from enginemount.periodic.system import PeriodicSystem

__all__ = ["Product", "monodromy_gauss", "gauss_product", "monodromy_gauss_many",
           "gauss_many_parts",
           "running_product", "BATCH_STEPS"]

#: Steps per batched call of :func:`monodromy_gauss_many` (its sample buffer is then
#: 256 x 8 nodes x 114 doubles = 1.9 MB for the 6-DOF model at 8 stages: it stays in
#: cache; larger batches were 10 % slower per step).
BATCH_STEPS = 256

#: Width of the 6-DOF model's sample rows: narrower rows (smaller systems) take
#: proportionally more steps per call, the same bytes of samples (a two-DOF system's
#: rows are 14 wide: 2048 steps, one call for a round of 200 points instead of four).
_WIDE_ROWS = 114

#: Nodes per vectorised chunk of the numpy step.
_NODES_PER_CHUNK = 2048


def _chunk(stages: int, n: int = 1) -> int:
    """Steps per vectorised chunk for ``stages`` stages and ``n`` DOFs: at least 64, or
    fewer where their stage matrices would pass 32 MB."""
    return max(1, min(max(64, _NODES_PER_CHUNK // stages),
                      (32 * 2**20) // (8 * (stages * n) ** 2)))


def running_product(Phi: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, float]:
    """``Phi[N-1] ... Phi[0] X`` step by step, and the largest squared Frobenius norm of
    the running product."""
    peak = 0.0
    for P in Phi:
        X = P @ X
        peak = max(peak, float(np.vdot(X, X)))
    return X, peak


def _rows(coef) -> np.ndarray:
    """The samples as flat rows ``[M, D, K, ...]``."""
    if coef.flat is not None:
        return coef.flat
    m = coef.t.size
    return np.concatenate([coef.M.reshape(m, -1), coef.D.reshape(m, -1),
                           coef.K.reshape(m, -1)], axis=1)


def _trace_part(coef, h, b) -> float:
    """Gauss quadrature of ``tr P = -tr(M^-1 D)`` over the steps whose nodes ``coef``
    holds (``len(b)`` per step, in order)."""
    trZ = np.einsum("kij,kji->k", np.linalg.inv(coef.M), coef.D).reshape(-1, len(b))
    return -h * float((trZ * b[None, :]).sum())


def _numpy_steps(M, D, K, CC, hc, wq, wv, E):
    """Step matrices of a chunk of steps in numpy (the fallback of the C kernel)."""
    B, s, n, _ = M.shape
    # G[b, i, p, k, q] = h A_ik D_i[p, q] + h^2 (A^2)_ik K_i[p, q] (+ M_i on i = k)
    G = np.matmul(CC, np.stack([D, K], axis=-2))
    for i in range(s):
        G[:, i, :, i, :] += M[:, i]
    R = np.empty((B, s, n, 2 * n))
    np.negative(K, out=R[..., :n])
    np.negative(D + hc * K, out=R[..., n:])
    try:
        acc = np.linalg.solve(G.reshape(B, s * n, s * n), R.reshape(B, s * n, 2 * n))
    except np.linalg.LinAlgError as exc:
        raise ModelError(f"Gauss-Legendre stage system is singular ({exc})") from None
    acc = acc.reshape(B, s, n, 2 * n)
    Phi = np.empty((B, 2 * n, 2 * n))
    Phi[:] = E
    Phi[:, :n] += np.einsum("i,kipq->kpq", wq, acc)
    Phi[:, n:] += np.einsum("i,kipq->kpq", wv, acc)
    return Phi


def _numpy_steps_first(M, D, hA, wv, E):
    """First-order step matrices of a chunk of steps in numpy (module docstring)."""
    B, s, n, _ = M.shape
    # G[b, i, p, k, q] = h A_ik D_i[p, q] (+ M_i on i = k)
    G = hA[None, :, None, :, None] * D[:, :, :, None, :]
    for i in range(s):
        G[:, i, :, i, :] += M[:, i]
    try:
        acc = np.linalg.solve(G.reshape(B, s * n, s * n), -D.reshape(B, s * n, n))
    except np.linalg.LinAlgError as exc:
        raise ModelError(f"Gauss-Legendre stage system is singular ({exc})") from None
    return E + np.einsum("i,kipq->kpq", wv, acc.reshape(B, s, n, n))


def _step_constants(A, b, c, h, n, order: int = 2):
    if order == 1:
        return h * A, h * b, np.eye(n)
    CC = np.stack([h * A, h * h * (A @ A)], axis=-1)[None, :, None, :, :]
    E = np.eye(2 * n)
    E[:n, n:] = h * np.eye(n)
    return CC, (h * c)[None, :, None, None], h * h * (b @ A), h * b, E


def _numpy_product(system: PeriodicSystem, steps: int, stages: int, trace: bool,
                   check: bool) -> Product:
    """The numpy path of :func:`gauss_product`, chunk by chunk."""
    A, b, c = gauss_tableau(stages)
    s, n, order = len(c), system.n, system.order
    X, peak2 = np.eye(system.states), float(system.states)
    meter = RoughnessMeter(1, n, c)
    trace_int = 0.0
    step = _numpy_steps_first if order == 1 else _numpy_steps
    for run in system.runs(steps):
        consts = _step_constants(A, b, c, run.h, n, order)
        for first in range(0, run.count, _chunk(s, n)):
            cnt = min(_chunk(s, n), run.count - first)
            coef = system.evaluate(run.node_times(c, first, cnt))
            if check:
                check_mass(coef)
            M, D, K = (a.reshape(cnt, s, n, n) for a in (coef.M, coef.D, coef.K))
            Phi = step(M, D, *consts) if order == 1 else step(M, D, K, *consts)
            if not np.isfinite(Phi).all():
                check_mass(coef)   # names a non-finite coefficient, if that is the cause
                raise ModelError("Gauss-Legendre step matrices are not finite")
            X, p2 = running_product(Phi, X)
            peak2 = max(peak2, p2)
            meter.feed(_rows(coef), [(0, cnt, first > 0)])
            if trace:
                trace_int += _trace_part(coef, run.h, b)
    return Product(X, math.sqrt(peak2), float(meter.roughness()[0]),
                   trace_int if trace else None)


def _batchable(system: PeriodicSystem) -> bool:
    return system.backend == "casadi" and segments_kernel() is not None


def _large(system: PeriodicSystem, stages: int) -> bool:
    """Whether ``system`` has a DOF group of :data:`~enginemount.monodromy.integrators.
    gauss_large.LARGE_STAGE_SIZE` stage unknowns or more (its coupling seen at three
    times): stepped by LAPACK (:func:`~enginemount.monodromy.integrators.gauss_large.
    large_product`)."""
    if stages * system.n < LARGE_STAGE_SIZE:
        return False
    t = np.array([0.1234, 0.4321, 0.7777]) * system.period
    c = system.evaluate(t)
    flat = c.flat if c.flat is not None else np.concatenate(
        [a.reshape(t.size, -1) for a in (c.M, c.D, c.K, c.F)], axis=1)
    return is_large(flat, system.n, t.size, stages)


def gauss_product(system: PeriodicSystem, steps: int, stages: int = 8,
                  trace: bool = False, check: bool = True, native: bool = True) -> Product:
    """:func:`monodromy_gauss` as a :class:`Product` (with the trace where asked)."""
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"`steps` must be >= 1, got {steps}")
    if not (native and _batchable(system)) and not _large(system, stages):
        return _numpy_product(system, steps, stages, trace, check)
    prod = monodromy_gauss_many([system], [steps], stages, check=check, details=True)[0]
    if not trace:
        return prod
    _, b, c = gauss_tableau(stages)
    trace_int = 0.0
    for run in system.runs(steps):
        for first in range(0, run.count, _chunk(len(c))):
            cnt = min(_chunk(len(c)), run.count - first)
            trace_int += _trace_part(system.evaluate(run.node_times(c, first, cnt)),
                                     run.h, b)
    return Product(prod.X, prod.peak, prod.roughness, trace_int)


def monodromy_gauss(system: PeriodicSystem, steps: int, stages: int = 8,
                    trace: bool = True, check: bool = True, native: bool = True):
    """Monodromy ``X(T)`` (state ``[q; q']``) by ``stages``-stage Gauss-Legendre.

    Parameters
    ----------
    system : PeriodicSystem
    steps : int
        Steps over one period (equal between the system's breakpoints).
    stages : int
        Stages ``s``; the order is ``2s``.
    trace : bool
        Integrate ``tr P`` too (an ``M^-1`` per node, about 15 % of the work);
        otherwise ``trace_integral`` is None.
    check : bool
        Check the sampled mass matrices (:func:`~enginemount.periodic.checks.check_mass`);
        a caller that already checked the same system on other nodes may skip it.
    native : bool
        Use the compiled step (:mod:`enginemount.native.floquet_kernels`) when it can be
        built (default); False: the numpy step.

    Returns
    -------
    X : ndarray, shape (states, states)
        ``2n`` states ``[q; q']``, or ``n`` for a first-order system.
    trace_integral : float or None
        Gauss quadrature (same nodes) of ``tr P = -tr(M^-1 D)`` over the period, for
        Liouville's formula.
    """
    prod = gauss_product(system, steps, stages, trace, check, native)
    return prod.X, prod.trace


def _batches(items, batch_steps: int):
    """Split ``(g, runs)`` into pieces ``(g, run, first_step, count)`` grouped into
    batches of at most ``batch_steps`` steps, each system at most once per batch (its
    running product is updated by one segment of the kernel), in order."""
    batch, total, members = [], 0, set()
    for g, runs in items:
        for run in runs:
            for first in range(0, run.count, batch_steps):
                cnt = min(batch_steps, run.count - first)
                if batch and (total + cnt > batch_steps or g in members):
                    yield batch
                    batch, total, members = [], 0, set()
                batch.append((g, run, first, cnt))
                members.add(g)
                total += cnt
    if batch:
        yield batch


def _node_times(batch, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The node times of a batch's pieces ``(g, run, first, count)``, piece after piece
    (:meth:`StepRun.node_times <enginemount.periodic.grid.StepRun.node_times>` of each,
    the same arithmetic), and the piece of each time."""
    counts = np.array([cnt for _, _, _, cnt in batch])
    piece = np.repeat(np.arange(len(batch)), counts)
    firsts = np.array([first for _, _, first, _ in batch])
    k = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts - firsts, counts)
    start = np.array([run.start for _, run, _, _ in batch])[piece]
    h = np.array([run.h for _, run, _, _ in batch])[piece]
    t = (start[:, None] + (k[:, None] + c[None, :]) * h[:, None]).ravel()
    return t, np.repeat(piece, c.size)


def _step_batch(seg, flat, batch, Xb, c, n, split_dofs, first=False):
    """One batch through the compiled kernel: ``Xb`` updated in place; returns the
    pieces' squared running-product peaks and the largest entries of their M, D, K.
    ``first``: first-order systems."""
    s = len(c)
    tableau = kernel_tableau(s)
    counts = np.array([cnt for _, _, _, cnt in batch])
    hs = np.array([run.h for _, run, _, _ in batch])
    ends = np.cumsum(counts * s)
    peaks = segment_peaks(flat, counts * s, n)
    pieces: dict[tuple, list[int]] = {}
    if split_dofs:
        found = segment_groups(flat, counts * s, n, peaks)
        if found.count(found[0]) == len(found):     # one pattern for all pieces
            pieces[found[0]] = list(range(len(batch)))
        else:
            for j, groups_ in enumerate(found):
                pieces.setdefault(groups_, []).append(j)
    else:
        pieces[(tuple(range(n)),)] = list(range(len(batch)))
    peak2 = np.zeros(len(batch))
    for groups_, js in pieces.items():
        whole = len(js) == len(batch)
        sub = flat if whole else np.concatenate(
            [flat[ends[j] - counts[j] * s:ends[j]] for j in js])
        Xs = Xb if whole else np.ascontiguousarray(Xb[js])
        for dofs in groups_:
            pg = np.zeros(len(js))
            bad = seg(sub, tableau, counts[js], hs[js], Xs, dofs, pg, first)
            if bad:
                raise ModelError(f"Gauss-Legendre stage system is singular (step "
                                 f"{bad - 1} of a batch of {counts.sum()})")
            peak2[js] += pg     # the groups' rows: their largest norms add up
        if not whole:
            Xb[js] = Xs
    return peak2, peaks.reshape(len(batch), 3, n * n).max(axis=2)


def monodromy_gauss_many(systems, steps, stages: int = 8, check: bool = True,
                         batch_steps: int = BATCH_STEPS, split_dofs: bool = True,
                         native: bool = True, details: bool = False):
    """Monodromies of several systems, ``steps[g]`` Gauss-Legendre steps for system ``g``.

    Systems that share a coefficient Function (the points of a sweep or chart) are
    sampled and stepped together, ``batch_steps`` steps per call of the compiled
    kernel (:func:`~enginemount.native.floquet_kernels.segments_kernel`; more for systems
    smaller than 6 DOFs, in proportion to their sample rows). Each system's
    matrix is computed from its own samples by the same per-step arithmetic whatever
    else is in the batch, so it does not depend on the batch (tested). Without the
    kernel (or ``native=False``), or for numpy-backed systems, the numpy step one
    system at a time. ``split_dofs``: step uncoupled groups of DOFs separately
    (:func:`~enginemount.periodic.structure.dof_groups`); False couples all (benchmarks
    measure both).

    Returns
    -------
    list of ndarray, shape (2n, 2n), or with ``details`` of :class:`Product`
    """
    X, peak, rough = gauss_many_parts(systems, steps, stages, check, batch_steps,
                                      split_dofs, native)
    if not details:
        return X
    return [Product(x, p, r) for x, p, r in zip(X, peak, rough, strict=True)]


def gauss_many_parts(systems, steps, stages: int = 8, check: bool = True,
                     batch_steps: int = BATCH_STEPS, split_dofs: bool = True,
                     native: bool = True) -> tuple[list, list, list]:
    """:func:`monodromy_gauss_many` as lists of the monodromies, the running products'
    largest norms and the roughness (no :class:`Product` per system for many points)."""
    systems, steps = list(systems), [int(N) for N in steps]
    if any(N < 1 for N in steps):
        raise ValueError(f"`steps` must be >= 1, got {min(steps)}")
    out: list = [None] * len(systems)
    groups: dict[int, list[int]] = {}
    for g, sy in enumerate(systems):
        if _large(sy, stages):
            out[g] = large_product(sy, steps[g], stages, check)
        elif native and _batchable(sy):
            # by identity within this call (the systems are alive while it runs)
            groups.setdefault((id(sy.coefficients), sy.order), []).append(g)
        else:
            out[g] = _numpy_product(sy, steps[g], stages, False, check)
    c = gauss_tableau(stages)[2]
    seg = segments_kernel()
    for members in groups.values():
        n, first = systems[members[0]].n, systems[members[0]].order == 1
        m = systems[members[0]].states
        # running products and their peaks, one row per member (local index)
        local = dict(zip(members, range(len(members)), strict=True))
        X = np.broadcast_to(np.eye(m), (len(members), m, m)).copy()
        peak2 = np.full(len(members), float(m))
        meter = RoughnessMeter(len(systems), n, c)
        items = [(g, systems[g].runs(steps[g])) for g in members]
        per_call = batch_steps * max(1, _WIDE_ROWS // (3 * n * n + n))
        for batch in _batches(items, per_call):
            group = [systems[g] for g, _, _, _ in batch]
            rows = np.array([local[g] for g, _, _, _ in batch])
            t, which = _node_times(batch, c)
            flat = sample_at(group, t, which)
            if check:
                check_samples(flat, n, t, which)
            Xb = X[rows]
            pk, scales = _step_batch(seg, flat, batch, Xb, c, n, split_dofs, first)
            if not np.isfinite(Xb).all():
                check_samples(flat, n, t, which)   # a non-finite value?
                raise ModelError("Gauss-Legendre step matrices (or their product) are "
                                 "not finite")
            meter.feed(flat, [(g, cnt, first > 0) for g, _, first, cnt in batch], scales)
            X[rows] = Xb                  # each member at most once per batch
            peak2[rows] = np.maximum(peak2[rows], pk)
        rough = meter.roughness()
        for g, Xg, p2 in zip(members, X, np.sqrt(peak2).tolist(), strict=True):
            out[g] = (Xg, p2, float(rough[g]))
    parts = [o if isinstance(o, tuple) else (o.X, o.peak, o.roughness) for o in out]
    return [p[0] for p in parts], [p[1] for p in parts], [p[2] for p in parts]
