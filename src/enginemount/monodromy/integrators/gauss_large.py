"""Gauss-Legendre steps of large systems: LAPACK, and the structure of the time variation.

A DOF group of ``n_g`` DOFs has an ``s n_g`` stage system per step. From about
:data:`LARGE_STAGE_SIZE` unknowns LAPACK (numpy's batched solve) beats the compiled
kernel's unblocked elimination (measured: 9.1 against 5.0 ms a step at ``n = 50``, 8
stages), so large groups are stepped here.

Where only a few rows of ``M, D, K`` vary with ``t`` (a periodic spring in a large
structure: ``r`` rows of ``n``), the stage matrix is a constant part plus a part of rank
``s r``:

    G = Gbar + E_V W,     R = Rbar + E_V dR,

with ``Gbar`` the stage matrix of the coefficients with their varying entries at their
means (constant over a run of equal steps), ``E_V`` the stage rows of the varying rows,
``W`` and ``dR`` the deviations in those rows. Butcher's transformation ``A = T L T^-1``
turns ``Gbar`` into ``s`` complex ``n_g x n_g`` blocks ``Mbar + h l_j Dbar + h^2 l_j^2
Kbar`` (half of them: conjugate pairs), solved once per run for ``[Rbar, E_V]`` and
refined once against ``Gbar`` itself (``T`` has a condition number of 8e3 at 8 stages:
unrefined, the monodromy was off by 2e-12). Each step is then Woodbury's identity,

    G^-1 R = Y - Z (I + W Z)^-1 W Y,    Z = Gbar^-1 E_V,   Y = Gbar^-1 Rbar + Z dR,

``O(s^2 r n_g^2)`` work instead of ``O(s^3 n_g^3)``: exact to round-off (tested against
the dense solve), whatever the size of the variation. The method is chosen by a count of
the floating-point operations of both (:func:`_woodbury_pays`).
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

from enginemount.errors import ModelError
from enginemount.monodromy.integrators.base import Product
from enginemount.monodromy.integrators.gauss_affine import affine_steps
from enginemount.monodromy.integrators.gauss_tableau import gauss_tableau
from enginemount.monodromy.smoothness import RoughnessMeter
from enginemount.periodic.checks import check_samples
from enginemount.periodic.coefficients import split_flat
from enginemount.periodic.structure import segment_groups, segment_peaks

__all__ = ["large_product", "LARGE_STAGE_SIZE", "SAMPLE_BYTES"]

#: Stage unknowns ``s n_g`` of the largest DOF group from which a system is stepped here.
LARGE_STAGE_SIZE = 160

#: Bytes of coefficient samples per chunk of steps.
SAMPLE_BYTES = 16 * 2**20

#: The refinement of the constant part must change it by less than this (relative):
#: else the transformed solve is too ill-conditioned and the dense one is taken.
REFINE_LIMIT = 1e-8


@cache
def _butcher(stages: int):
    """``A``, ``A^2``, the eigenvalues of ``A`` with one of each conjugate pair, the
    matching columns of ``T`` (doubled for a pair: the real part of one term stands for
    both) and rows of ``T^-1``."""
    A = gauss_tableau(stages)[0]
    lam, T = np.linalg.eig(A)
    Tinv = np.linalg.inv(T)
    reps = np.flatnonzero(lam.imag >= 0)
    weight = np.where(lam[reps].imag > 0, 2.0, 1.0)
    return A, A @ A, lam[reps], T[:, reps] * weight[None, :], Tinv[reps]


def _gbar_solve(Mb, Db, Kb, h, B, stages):
    """``Gbar^-1 B`` for ``B`` (s, n, cols), by Butcher's transformation."""
    _, _, lam, Tw, Tinv = _butcher(stages)
    s, n, cols = B.shape
    Bp = (Tinv @ B.reshape(s, n * cols)).reshape(len(lam), n, cols)
    hl = h * lam
    blocks = Mb[None] + hl[:, None, None] * Db[None]
    if Kb is not None:
        blocks = blocks + (hl * hl)[:, None, None] * Kb[None]
    Yp = np.linalg.solve(blocks, Bp)
    return (Tw @ Yp.reshape(len(lam), n * cols)).real.reshape(s, n, cols)


def _stage_mix(S: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """``(S kron I) Y`` for ``Y`` (s, n, cols): one matrix product."""
    s = Y.shape[0]
    return (S @ Y.reshape(s, -1)).reshape(Y.shape)


def _gbar_apply(Mb, Db, Kb, h, Y, stages):
    """``Gbar Y`` for ``Y`` (s, n, cols)."""
    A, A2 = _butcher(stages)[:2]
    out = Mb @ Y + h * (Db @ _stage_mix(A, Y))
    if Kb is not None:
        out += h * h * (Kb @ _stage_mix(A2, Y))
    return out


def _woodbury_pays(s: int, n: int, r: int, mb: int, steps: int) -> bool:
    """The flop counts of Woodbury's steps (with their set-up) and of the dense ones."""
    dense = steps * (2 / 3 * (s * n) ** 3 + 2 * (s * n) ** 2 * mb)
    setup = 3 * s * (8 / 3 * n**3 + 8 * n * n * (mb + s * r)) + 12 * s * n * n * (mb + s * r)
    step = 12 * s * r * n * mb + 4 * s * n * s * r * mb + 2 * (s * r) ** 3 + 6 * s * r * n * s * r
    return setup + steps * step < 0.5 * dense


def _woodbury_steps(M, D, K, h, stages, order, V):
    """Step matrices (B, m, m) of equal steps ``h`` from the nodes' coefficients
    (B, s, n, n) whose rows ``V`` alone vary (module docstring); None where the
    transformed solve is too ill-conditioned."""
    A, A2 = _butcher(stages)[:2]
    _, b, c = gauss_tableau(stages)
    B, s, n, _ = M.shape
    r, first = V.size, order == 1
    bases = []
    for X in (M, D) + (() if first else (K,)):
        base = X[0, 0].copy()
        base[V] = X[:, :, V].mean(axis=(0, 1))
        bases.append(base)
    Mb, Db = bases[0], bases[1]
    Kb = None if first else bases[2]
    if first:
        Rbar = np.broadcast_to(-Db, (s, n, n))
    else:
        Rbar = np.concatenate([np.broadcast_to(-Kb, (s, n, n)),
                               -(Db[None] + (h * c)[:, None, None] * Kb[None])], axis=2)
    E = np.zeros((s, n, s * r))
    for i in range(s):
        E[i, V, i * r + np.arange(r)] = 1.0
    rhs = np.concatenate([Rbar, E], axis=2)
    Y = _gbar_solve(Mb, Db, Kb, h, rhs, stages)
    fix = _gbar_solve(Mb, Db, Kb, h, rhs - _gbar_apply(Mb, Db, Kb, h, Y, stages), stages)
    Y += fix
    if not (np.isfinite(Y).all() and np.abs(fix).max() <= REFINE_LIMIT * np.abs(Y).max()):
        return None
    mb = rhs.shape[2] - s * r
    Ybar, Z = Y[..., :mb], Y[..., mb:]
    dM, dD = M[:, :, V] - Mb[V], D[:, :, V] - Db[V]            # (B, s, r, n)
    terms = [(dM, np.eye(s)), (dD, h * A)]
    if not first:
        dK = K[:, :, V] - Kb[V]
        terms.append((dK, h * h * A2))
        dR = np.concatenate([-dK, -(dD + (h * c)[None, :, None, None] * dK)], axis=3)
    else:
        dR = -dD
    sr = s * r
    mixed = [(dX, _stage_mix(S, Y)) for dX, S in terms]   # Gbar^-1 [Rbar, E], stage-mixed
    WY = sum(dX @ SY[..., :mb] for dX, SY in mixed).reshape(B, sr, mb)
    WZ = sum(dX @ SY[..., mb:] for dX, SY in mixed).reshape(B, sr, sr)
    dRf = dR.reshape(B, sr, mb)
    # G^-1 R = Y - Z (I + W Z)^-1 W Y with Y = Ybar + Z dR: Ybar + Z (dR - sol)
    sol = np.linalg.solve(np.eye(sr)[None] + WZ, WY + WZ @ dRf)
    mix = dRf - sol                                                    # (B, sr, mb)
    weights = [h * b] if first else [h * h * (b @ A), h * b]
    sums = [(w @ Ybar.reshape(s, -1)).reshape(n, mb)[None]
            + (w @ Z.reshape(s, -1)).reshape(n, sr) @ mix for w in weights]
    return _phi(sums, h, n, order)


def _phi(sums, h, n, order):
    """``Phi`` (B, m, m) from the weighted stage sums: ``h sum b_i acc_i`` (and, second
    order, ``h^2 sum (bA)_i acc_i`` first)."""
    if order == 1:
        return np.eye(n)[None] + sums[0]
    B = sums[0].shape[0]
    Phi = np.zeros((B, 2 * n, 2 * n))
    Phi[:, :n, :n] = np.eye(n)
    Phi[:, :n, n:] = h * np.eye(n)
    Phi[:, n:, n:] = np.eye(n)
    Phi[:, :n] += sums[0]
    Phi[:, n:] += sums[1]
    return Phi


def _group_steps(flat, n, idx, cnt, h, stages, order):
    """Step matrices (cnt, m_g, m_g) of the DOF group ``idx`` on a chunk of samples."""
    s, nb = stages, idx.size
    c = split_flat(flat, n, np.zeros(len(flat)))
    whole = nb == n
    M, D, K = ((a if whole else a[:, idx][:, :, idx]).reshape(cnt, s, nb, nb)
               for a in (c.M, c.D, c.K))
    mb = nb if order == 1 else 2 * nb
    keys = (M, D) if order == 1 else (M, D, K)
    rows = np.zeros(nb, dtype=bool)
    for X in keys:
        rows |= (X != X[:1, :1]).any(axis=(0, 1, 3))
    V = np.flatnonzero(rows)
    if 0 < V.size and _woodbury_pays(s, nb, V.size, mb, cnt):
        Phi = _woodbury_steps(M, D, K, h, s, order, V)
        if Phi is not None and np.isfinite(Phi).all():
            return Phi
    h_all = np.full(cnt, h)
    return affine_steps(M, D, K, None, h_all, s, order)[0]


def large_product(system, steps: int, stages: int, check: bool = True) -> Product:
    """The monodromy of ``system`` at ``steps`` steps (equal between its breakpoints) by
    the steps of this module, DOF group by DOF group, with what it saw (a
    :class:`Product`: the running product's largest norm, the roughness)."""
    c = gauss_tableau(stages)[2]
    n, order, m = system.n, system.order, system.states
    X, peak2 = np.eye(m), float(m)
    meter = RoughnessMeter(1, n, c)
    width = 3 * n * n + n
    chunk = max(1, SAMPLE_BYTES // (8 * stages * width))
    for run in system.runs(steps):
        for lo in range(0, run.count, chunk):
            cnt = min(chunk, run.count - lo)
            t = run.node_times(c, lo, cnt)
            coef = system.evaluate(t)
            flat = coef.flat if coef.flat is not None else np.concatenate(
                [a.reshape(t.size, -1) for a in (coef.M, coef.D, coef.K, coef.F)], axis=1)
            if check:
                check_samples(flat, n, t, np.zeros(t.size, dtype=np.int64))
            peaks = segment_peaks(flat, [t.size], n)
            maps = []
            for g in segment_groups(flat, [t.size], n, peaks)[0]:
                idx = np.asarray(g)
                rows = idx if order == 1 else np.concatenate([idx, n + idx])
                maps.append((rows, _group_steps(flat, n, idx, cnt, run.h, stages, order)))
            for k in range(cnt):
                for rows, Phi in maps:
                    X[rows] = Phi[k] @ X[rows]
                peak2 = max(peak2, float(np.vdot(X, X)))
            if not np.isfinite(X).all():
                raise ModelError("Gauss-Legendre step matrices (or their product) are not "
                                 "finite")
            meter.feed(flat, [(0, cnt, lo > 0)], peaks.reshape(1, 3, n * n).max(axis=2))
    return Product(X, math.sqrt(peak2), float(meter.roughness()[0]))


def is_large(flat: np.ndarray, n: int, rows: int, stages: int) -> bool:
    """True when the largest DOF group on these samples has :data:`LARGE_STAGE_SIZE`
    stage unknowns or more."""
    if stages * n < LARGE_STAGE_SIZE:
        return False
    groups = segment_groups(flat, [rows], n)[0]
    return stages * max(len(g) for g in groups) >= LARGE_STAGE_SIZE
