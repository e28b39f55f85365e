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

:class:`GaussLegendre` is the integrator behind the names ``"gauss<order>"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.polynomial import legendre

from enginemount.errors import ModelError
from enginemount.monodromy.integrators import MAX_STEPS
from enginemount.monodromy.integrators.base import Integrator
from enginemount.monodromy.integrators.rk4 import CHUNK, ordered_product
from enginemount.monodromy.ladder import asymptotic, ladder_factor
from enginemount.monodromy.spectra import periodic_trace_integrals
from enginemount.native.floquet_kernels import segments_kernel
from enginemount.periodic.checks import check_mass, check_samples
from enginemount.periodic.structure import segment_groups
from enginemount.periodic.system import PeriodicSystem, sample_many

__all__ = ["GaussLegendre", "gauss_tableau", "kernel_tableau", "monodromy_gauss",
           "monodromy_gauss_many", "pade_error_constant", "BATCH_STEPS"]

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


@cache
def kernel_tableau(stages: int) -> np.ndarray:
    """``[A, A^2, c, bA, b]`` of ``stages``-stage Gauss-Legendre, packed for the compiled
    step (:func:`~enginemount.native.floquet_kernels.segments_kernel`); read-only."""
    A, b, c = gauss_tableau(stages)
    T = np.concatenate([A.ravel(), (A @ A).ravel(), c, b @ A, b])
    T.setflags(write=False)
    return T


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
        Check the sampled mass matrices (:func:`~enginemount.periodic.checks.check_mass`);
        a caller that already checked the same system on other nodes may skip it.
    native : bool
        Use the compiled step (:mod:`enginemount.native.floquet_kernels`) when it can be
        built (default); False: the numpy step.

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


def _batchable(system: PeriodicSystem) -> bool:
    return system.backend == "casadi" and segments_kernel() is not None


def monodromy_gauss_many(systems, steps, stages: int = 8, check: bool = True,
                         batch_steps: int = BATCH_STEPS, split_dofs: bool = True,
                         native: bool = True):
    """Monodromies of several systems, ``steps[g]`` Gauss-Legendre steps for system ``g``.

    Systems that share a coefficient Function (the points of a sweep or chart) are
    sampled and stepped together, ``batch_steps`` steps per call of the compiled
    kernel (:func:`~enginemount.native.floquet_kernels.segments_kernel`). Each system's
    matrix is computed from its own samples by the same per-step arithmetic whatever
    else is in the batch, so it does not depend on the batch (tested). Without the
    kernel (or ``native=False``), or for numpy-backed systems, one
    :func:`monodromy_gauss` call per system. ``split_dofs``: step uncoupled groups of
    DOFs separately (:func:`~enginemount.periodic.structure.dof_groups`); False couples
    all (benchmarks measure both).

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
        if native and _batchable(sy):
            # by identity within this call (the systems are alive while it runs)
            groups.setdefault(id(sy.coefficients), []).append(g)
        else:
            out[g] = monodromy_gauss(sy, steps[g], stages, trace=False, check=check,
                                     native=False)[0]
    c = gauss_tableau(stages)[2]
    s = len(c)
    tableau = kernel_tableau(stages)
    seg = segments_kernel()
    for members in groups.values():
        n = systems[members[0]].n
        X = {g: np.eye(2 * n) for g in members}
        for batch in _batches([(g, steps[g]) for g in members], batch_steps):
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
            if split_dofs:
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
                    bad = seg(sub, tableau, s, n, counts[js], np.asarray(hs)[js], Xs, dofs)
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


def _batches(items, batch_steps: int):
    """Split ``(g, N)`` into pieces ``(g, first_step, count)`` grouped into batches of at
    most ``batch_steps`` steps, each system at most once per batch, in order."""
    batch, total, members = [], 0, set()
    for g, N in items:
        for k0 in range(0, N, batch_steps):
            cnt = min(batch_steps, N - k0)
            if batch and (total + cnt > batch_steps or g in members):
                yield batch
                batch, total, members = [], 0, set()
            batch.append((g, k0, cnt))
            members.add(g)
            total += cnt
    if batch:
        yield batch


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


@dataclass(frozen=True)
class GaussLegendre(Integrator):
    """``s``-stage Gauss-Legendre collocation of order ``2s``: ``"gauss<order>"``.

    Parameters
    ----------
    order : int
        Even, 2 to 40 (``"gauss16"``: 8 stages, the default method).
    batch_steps : int
        Steps per call of the compiled kernel (:data:`BATCH_STEPS`).
    split_dofs : bool
        Step uncoupled DOF groups separately (False: all coupled, for benchmarks).
    native : bool
        Compiled step and trace kernels when they can be built (False: numpy, the
        fallback without a compiler; the same to round-off).

    Step control: a first guess from the Pade error ``rho T c_s (h rho)^(2s)`` (at least
    3 steps), levels growing by :func:`~enginemount.monodromy.ladder.ladder_factor`, the
    observed ratio trusted only in the asymptotic range
    (:func:`~enginemount.monodromy.ladder.asymptotic`); the levels of many systems are
    integrated together (:func:`monodromy_gauss_many`).
    """

    order: int = 16
    batch_steps: int = BATCH_STEPS
    split_dofs: bool = True
    native: bool = True

    def __post_init__(self):
        if not (isinstance(self.order, int) and self.order % 2 == 0
                and 2 <= self.order <= 40):
            raise ValueError(f"`order` must be an even integer from 2 to 40, "
                             f"got {self.order!r}")
        object.__setattr__(self, "_factor", ladder_factor(self.order))

    @property
    def name(self) -> str:
        return f"gauss{self.order}"

    @property
    def stages(self) -> int:
        """``s = order / 2``."""
        return self.order // 2

    def initial_steps(self, rho_t: float, accuracy: float) -> int:
        stages = self.stages
        c = pade_error_constant(stages)
        hrho = min(3.0, (0.25 * accuracy / (c * max(rho_t, 1e-300))) ** (1.0 / (2 * stages)))
        return int(min(MAX_STEPS, max(3, math.ceil(rho_t / hrho))))

    def first_levels(self, fine: int) -> tuple[int, int, bool]:
        r = self._factor
        aimed_up = fine < 32 * r * r
        if aimed_up:
            fine = math.ceil(r * fine)
        mid = max(2, round(fine / r))
        coarse = max(1, min(mid - 1, round(fine / r**2)))
        return coarse, mid, coarse < 32 or aimed_up

    def grow(self, k: int) -> int:
        return max(k + 1, math.ceil(self._factor * k))

    def trusts(self, ratio, d_prev, expected, b, coarse_steps) -> bool:
        return asymptotic(ratio, d_prev, expected, b, coarse_steps)

    def monodromies(self, systems, steps, check: bool = True) -> list:
        """:func:`monodromy_gauss_many`; no trace (see :meth:`trace_integrals`)."""
        Xs = monodromy_gauss_many(systems, steps, self.stages, check=check,
                                  batch_steps=self.batch_steps, split_dofs=self.split_dofs,
                                  native=self.native)
        return [(X, None) for X in Xs]

    def trace_integrals(self, systems, traces) -> np.ndarray:
        return periodic_trace_integrals(systems, native=self.native)
