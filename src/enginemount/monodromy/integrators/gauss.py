"""Gauss-Legendre collocation for the monodromy of ``M(t) q'' + D(t) q' + K(t) q = 0``.

The ``s``-stage Gauss-Legendre method has order ``2s``, is A-stable and symplectic
(undamped Lagrangian systems keep their multipliers on the unit circle), and its error
per step on an oscillation of frequency ``w`` is the Pade error of the diagonal
``[s/s]`` approximant of ``exp``, ``(s!)^2 / ((2s)! (2s+1)!) (h w)^(2s+1)``. With
``s = 8`` (order 16) a step may span a third of the fastest natural period at 1e-8,
where RK4 needs hundreds of steps per period: that is what makes low speeds cheap.

The method is applied to the second-order form directly, so no ``M^-1`` is formed.
With stage accelerations ``a_i`` (velocity stages eliminated),

    M_i a_i + sum_k (h a_ik D_i + h^2 (A^2)_ik K_i) a_k = -K_i q0 - (h c_i K_i + D_i) v0

one ``sn x sn`` solve per step with the ``2n`` columns of ``[q0, v0] = I``, and

    q1 = q0 + h v0 + h^2 sum_i (b A)_i a_i,    v1 = v0 + h sum_i b_i a_i.

This is algebraically the same step as the first-order collocation (``2sn`` unknowns)
at a quarter of its unknowns' cube (tested against it).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numpy.polynomial import legendre

from enginemount.errors import ModelError
from enginemount.native.floquet_kernels import mass_screen_kernel, peaks_kernel, segments_kernel
from enginemount.monodromy.integrators.rk4 import CHUNK, ordered_product
from enginemount.periodic.system import PeriodicSystem, check_mass, check_mass_sign, sample_many, split_flat

__all__ = ["gauss_tableau", "monodromy_gauss", "monodromy_gauss_many", "pade_error_constant",
           "BATCH_STEPS", "SPLIT_DOFS", "dof_groups"]

def _chunk(stages: int) -> int:
    """Steps per vectorised chunk for ``stages`` stages (about :data:`CHUNK` nodes)."""
    return max(64, CHUNK // stages)


@cache
def gauss_tableau(stages: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Butcher tableau ``(A, b, c)`` of the ``stages``-stage Gauss-Legendre method.

    ``c`` are the Gauss nodes on [0, 1], ``b`` the weights, and
    ``A_ij = int_0^{c_i} l_j`` with ``l_j`` the Lagrange basis on ``c``, computed through
    the Legendre expansion ``l_j = b_j sum_k (2k+1) P_k(c_j) P_k`` (shifted), which
    stays accurate where a Vandermonde inverse does not (``stages`` > 10).
    """
    s = int(stages)
    if s < 1:
        raise ValueError(f"`stages` must be >= 1, got {stages}")
    x, w = legendre.leggauss(s)
    c, b = (x + 1.0) / 2.0, w / 2.0

    def P(k, arg):
        return legendre.legval(arg, np.eye(k + 1)[k])

    # int_0^{c} P_k(2 tau - 1) dtau = (P_{k+1}(x) - P_{k-1}(x)) / (2 (2k+1)), k >= 1
    integ = np.empty((s, s))
    integ[:, 0] = c
    for k in range(1, s):
        integ[:, k] = (P(k + 1, x) - P(k - 1, x)) / (2 * (2 * k + 1))
    Pc = np.stack([P(k, x) for k in range(s)], axis=1)
    A = (integ * (2 * np.arange(s) + 1)) @ Pc.T * b[None, :]
    for arr in (A, b, c):
        arr.setflags(write=False)
    return A, b, c


def pade_error_constant(stages: int) -> float:
    """``(s!)^2 / ((2s)! (2s+1)!)``: the local error constant of ``s``-stage Gauss."""
    s = int(stages)
    return math.factorial(s) ** 2 / (math.factorial(2 * s) * math.factorial(2 * s + 1))


def monodromy_gauss(system: PeriodicSystem, steps: int, stages: int = 8,
                    trace: bool = True, check: bool = True, native: bool = True):
    """Monodromy ``X(T)`` (state ``[q; q']``) by ``stages``-stage Gauss-Legendre.

    Parameters
    ----------
    system : PeriodicSystem
    steps : int
        Equal steps over one period.
    stages : int
        Stages ``s``; the order is ``2s``.
    trace : bool
        Integrate ``tr P`` too (an ``M^-1`` per node, about 15 % of the work);
        otherwise ``trace_integral`` is None.
    check : bool
        Check the sampled mass matrices (:func:`~enginemount.system.check_mass`); a
        caller that already checked the same system on other nodes may skip it.
    native : bool
        Use the compiled step (:mod:`enginemount.gauss_native`) when it can be built
        (default); False: the numpy step.

    Returns
    -------
    X : ndarray, shape (2n, 2n)
    trace_integral : float or None
        Gauss quadrature (same nodes) of ``tr P = -tr(M^-1 D)`` over the period, for
        Liouville's formula.
    """
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"`steps` must be >= 1, got {steps}")
    A, b, c = gauss_tableau(stages)
    s, n = len(c), system.n
    h = system.period / steps
    if native and _batchable(system):
        X = monodromy_gauss_many([system], [steps], stages, check=check)[0]
        if not trace:
            return X, None
        trace_int = 0.0
        for start in range(0, steps, _chunk(s)):
            k = np.arange(start, min(start + _chunk(s), steps))
            trace_int += _trace_part(system.evaluate(((k[:, None] + c) * h).ravel()), h, b)
        return X, trace_int
    CC = np.stack([h * A, h * h * (A @ A)], axis=-1)[None, :, None, :, :]
    hc = (h * c)[None, :, None, None]
    wq, wv = h * h * (b @ A), h * b
    E = np.eye(2 * n)
    E[:n, n:] = h * np.eye(n)
    X = np.eye(2 * n)
    trace_int = 0.0
    chunk = _chunk(s)
    for start in range(0, steps, chunk):
        k = np.arange(start, min(start + chunk, steps))
        B = k.size
        coef = system.evaluate(((k[:, None] + c[None, :]) * h).ravel())
        if check:
            check_mass(coef)
        M, D, K = (a.reshape(B, s, n, n) for a in (coef.M, coef.D, coef.K))
        Phi = _numpy_steps(M, D, K, CC, hc, wq, wv, E)
        if not np.isfinite(Phi).all():
            check_mass(coef)   # names a non-finite coefficient, if that is the cause
            raise ModelError("Gauss-Legendre step matrices are not finite")
        X = ordered_product(Phi) @ X
        if trace:
            trace_int += _trace_part(coef, h, b)
    return X, (trace_int if trace else None)


def _trace_part(coef, h, b) -> float:
    """Gauss quadrature of ``tr P = -tr(M^-1 D)`` over the steps whose nodes ``coef``
    holds (``len(b)`` per step, in order)."""
    trZ = np.einsum("kij,kji->k", np.linalg.inv(coef.M), coef.D).reshape(-1, len(b))
    return -h * float((trZ * b[None, :]).sum())


#: Steps per batched call of :func:`monodromy_gauss_many` (its sample buffer is then
#: 256 x 8 nodes x 114 doubles = 1.9 MB for the 6-DOF model at 8 stages: it stays in
#: cache; larger batches were 10 % slower per step).
BATCH_STEPS = 256


#: Step uncoupled groups of DOFs separately (see :func:`dof_groups`); False couples all
#: (benchmarks measure both).
SPLIT_DOFS = True


def dof_groups(rows: np.ndarray, n: int) -> tuple[tuple[int, ...], ...]:
    """Groups of DOFs whose equations do not involve each other on these samples.

    ``rows``: samples ``[M, D, K, ...]`` (flattened, row-major) of one system. Two DOFs
    are coupled when an entry of ``M``, ``D`` or ``K`` joining them exceeds, at any of
    the samples, the machine epsilon times the largest entry of that matrix there; the
    groups are the connected components. Entries below that are round-off (the model's
    formulas give 1e-18 relative where terms cancel, e.g. M[2, 4] of the paper model):
    setting them to zero perturbs the coefficients less than evaluating them did. At
    these nodes the stage system of the whole is then the groups' stage systems side by
    side, and stepping each group alone is the same Gauss-Legendre step at a fraction of
    the cost: the 6-DOF engine of Table 1 splits into {q1, q5, q6}, {q2, q4} and {q3},
    so its 48 x 48 stage solve becomes 24, 16 and 8 wide, a sixth of the flops. A model
    with every DOF coupled gets one group (all of them).
    """
    return segment_groups(rows, [len(rows)], n)[0]


_GROUPS: dict[bytes, tuple] = {}


def segment_groups(flat: np.ndarray, rows, n: int) -> list[tuple[tuple[int, ...], ...]]:
    """:func:`dof_groups` of each segment of ``flat`` (``rows[g]`` consecutive samples of
    segment ``g``), in one pass (the compiled peaks when there is a compiler)."""
    rows = np.asarray(rows, dtype=int)
    fast = peaks_kernel()
    if fast is not None:
        peaks = fast(np.ascontiguousarray(flat), rows, 3 * n * n)
    else:
        peaks = np.maximum.reduceat(np.abs(flat[:, :3 * n * n]),
                                    np.r_[0, np.cumsum(rows)[:-1]], axis=0)
    a = peaks.reshape(len(peaks), 3, n * n)
    # not (a <= threshold): a NaN couples everything (and the step then reports it)
    nz = ~(a <= np.finfo(float).eps * a.max(axis=2, keepdims=True))
    nz = nz.reshape(len(peaks), 3, n, n).any(axis=1)
    nz |= nz.transpose(0, 2, 1)
    keys = np.packbits(nz.reshape(len(peaks), -1), axis=1)
    out, seen = [], {}
    for k, key in enumerate(keys):
        kb = key.tobytes()
        groups = seen.get(kb)
        if groups is None:
            groups = seen[kb] = components(nz[k])
        out.append(groups)
    return out


def components(nz: np.ndarray) -> tuple[tuple[int, ...], ...]:
    """Connected components of the graph with symmetric boolean adjacency ``nz``, each
    sorted, in order of their smallest index (cached by pattern)."""
    key = nz.tobytes()
    groups = _GROUPS.get(key)
    if groups is None:
        n = nz.shape[0]
        label = list(range(n))

        def root(i):
            while label[i] != i:
                label[i] = label[label[i]]
                i = label[i]
            return i

        for p, q in zip(*np.nonzero(nz), strict=True):
            ra, rb = root(int(p)), root(int(q))
            if ra != rb:
                label[max(ra, rb)] = min(ra, rb)
        found: dict[int, list[int]] = {}
        for i in range(n):
            found.setdefault(root(i), []).append(i)
        groups = _GROUPS[key] = tuple(tuple(g) for g in found.values())
    return groups


def _batchable(system: PeriodicSystem) -> bool:
    return system.backend == "casadi" and segments_kernel() is not None


def monodromy_gauss_many(systems, steps, stages: int = 8, check: bool = True):
    """Monodromies of several systems, ``steps[g]`` Gauss-Legendre steps for system ``g``.

    Systems that share a coefficient Function (the points of a sweep or chart) are
    sampled and stepped together, :data:`BATCH_STEPS` steps per call of the compiled
    kernel (:func:`~enginemount.gauss_native.segments_kernel`). Each system's matrix is
    computed from its own samples by the same per-step arithmetic whatever else is in
    the batch, so it does not depend on the batch (tested). Without the kernel, or for
    numpy-backed systems, one :func:`monodromy_gauss` call per system.

    Returns
    -------
    list of ndarray, shape (2n, 2n)
    """
    systems, steps = list(systems), [int(N) for N in steps]
    if any(N < 1 for N in steps):
        raise ValueError(f"`steps` must be >= 1, got {min(steps)}")
    out: list[np.ndarray | None] = [None] * len(systems)
    groups: dict[int, list[int]] = {}
    for g, sy in enumerate(systems):
        if _batchable(sy):
            groups.setdefault(id(sy.coefficients), []).append(g)
        else:
            out[g] = monodromy_gauss(sy, steps[g], stages, trace=False, check=check,
                                     native=False)[0]
    c = gauss_tableau(stages)[2]
    s = len(c)
    seg = segments_kernel()
    for members in groups.values():
        n = systems[members[0]].n
        X = {g: np.eye(2 * n) for g in members}
        for batch in _batches([(g, steps[g]) for g in members]):
            group = [systems[g] for g, _, _ in batch]
            hs = [systems[g].period / steps[g] for g, _, _ in batch]
            t = [((np.arange(k0, k0 + cnt)[:, None] + c) * h).ravel()
                 for (_, k0, cnt), h in zip(batch, hs, strict=True)]
            flat, which = sample_many(group, t)
            t = np.concatenate(t)
            if check:
                check_samples(flat, n, t, which)
            Xb = np.stack([X[g] for g, _, _ in batch])
            counts = np.array([cnt for _, _, cnt in batch])
            ends = np.cumsum(counts * s)
            pieces: dict[tuple, list[int]] = {}
            if SPLIT_DOFS:
                for j, groups_ in enumerate(segment_groups(flat, counts * s, n)):
                    pieces.setdefault(groups_, []).append(j)
            else:
                pieces[(tuple(range(n)),)] = list(range(len(batch)))
            for groups_, js in pieces.items():
                whole = len(js) == len(batch)
                sub = flat if whole else np.concatenate(
                    [flat[ends[j] - counts[j] * s:ends[j]] for j in js])
                Xs = Xb if whole else np.ascontiguousarray(Xb[js])
                for dofs in groups_:
                    bad = seg(sub, s, n, counts[js], np.asarray(hs)[js], Xs, dofs)
                    if bad:
                        raise ModelError(f"Gauss-Legendre stage system is singular (step "
                                         f"{bad - 1} of a batch of {counts.sum()})")
                if not whole:
                    Xb[js] = Xs
            if not np.isfinite(Xb).all():
                check_samples(flat, n, t, which)   # a non-finite coefficient?
                raise ModelError("Gauss-Legendre step matrices (or their product) are "
                                 "not finite")
            for (g, _, _), Xg in zip(batch, Xb, strict=True):
                X[g] = Xg
        for g in members:
            out[g] = X[g]
    return out


def _batches(items):
    """Split ``(g, N)`` into pieces ``(g, first_step, count)`` grouped into batches of at
    most :data:`BATCH_STEPS` steps, each system at most once per batch, in order."""
    batch, total, members = [], 0, set()
    for g, N in items:
        for k0 in range(0, N, BATCH_STEPS):
            cnt = min(BATCH_STEPS, N - k0)
            if batch and (total + cnt > BATCH_STEPS or g in members):
                yield batch
                batch, total, members = [], 0, set()
            batch.append((g, k0, cnt))
            members.add(g)
            total += cnt
    if batch:
        yield batch


def check_samples(flat, n, t, which):
    """:func:`~enginemount.system.check_mass` and
    :func:`~enginemount.system.check_mass_sign` on coefficient rows of several systems
    (``which``: the system of each row), naming the first failing system's sample;
    screened by the compiled twin of the test first, when there is one."""
    screen = mass_screen_kernel()
    if screen is not None and screen(flat, n):
        return
    try:
        c = split_flat(flat, n, t)
        check_mass(c)
        check_mass_sign(c, which)
    except ModelError:
        for part in np.unique(which):
            rows = which == part
            check_mass(split_flat(np.ascontiguousarray(flat[rows]), n, t[rows]))
        raise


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
