"""Checks of sampled coefficients: a regular, finite mass matrix at every sample.

:func:`check_mass` and :func:`check_mass_sign` test one set of samples and name the
failing time; :func:`check_samples` runs both on the rows of several systems, screened
first by the compiled twin of the test when there is one
(:func:`~enginemount.native.floquet_kernels.mass_screen_kernel`).
"""

from __future__ import annotations

import numpy as np

from enginemount.errors import ModelError
from enginemount.native.floquet_kernels import mass_screen_kernel
from enginemount.periodic.coefficients import Coefficients, split_flat

__all__ = ["check_mass", "check_mass_sign", "check_samples"]


def check_mass(c: Coefficients, rtol: float = 1e-12) -> None:
    """Raise :class:`ModelError` if ``M(t)`` is singular or not finite at a sample."""
    for key in ("M", "D", "K", "F"):
        arr = getattr(c, key)
        if not np.isfinite(arr).all():     # locate only on failure: this runs per chunk
            bad = ~np.isfinite(arr).reshape(arr.shape[0], -1).all(axis=1)
            raise ModelError(f"{key}(t) is not finite at t = {c.t[np.argmax(bad)]:.6g} s")
    Mt = c.M.transpose(0, 2, 1)
    # np.allclose(M, Mt, rtol=1e-12, atol=0) for finite arrays, without its overhead
    if (np.abs(c.M - Mt) <= 1e-12 * np.abs(Mt)).all():
        # Symmetric: one batched Cholesky factorisation settles positive definiteness.
        try:
            L = np.linalg.cholesky(c.M)
            d = np.abs(np.diagonal(L, axis1=1, axis2=2))
            if (d.min(axis=1) ** 2 > rtol * d.max() ** 2).all():
                return
        except np.linalg.LinAlgError:
            pass
    s = np.linalg.svd(c.M, compute_uv=False)
    scale = s[:, 0].max()
    ratio = s[:, -1] / scale if scale > 0 else np.zeros(len(s))
    if (ratio <= rtol).any():
        i = int(np.argmin(ratio))
        raise ModelError(f"mass matrix M(t) is singular at t = {c.t[i]:.6g} s "
                         f"(smallest/largest singular value {ratio[i]:.3g})")


def check_mass_sign(c: Coefficients, which: np.ndarray | None = None) -> None:
    """Raise :class:`ModelError` if ``det M(t)`` changes sign between samples of one
    system (``which`` labels the system of each sample): a continuous ``M(t)`` is then
    singular in between, although no sample need be. Samples of one system in time
    order."""
    sign = np.sign(np.linalg.det(c.M))
    if sign.size == 0:
        return
    which = np.zeros(len(sign), dtype=int) if which is None else np.asarray(which)
    order = np.argsort(which, kind="stable")
    w, sg = which[order], sign[order]
    starts = np.flatnonzero(np.r_[True, w[1:] != w[:-1]])
    mixed = (np.maximum.reduceat(sg, starts) > 0) & (np.minimum.reduceat(sg, starts) < 0)
    if mixed.any():
        idx = order[w == w[starts[np.argmax(mixed)]]]
        s = sign[idx]
        k = int(np.flatnonzero(s != s[0])[0])
        raise ModelError(f"mass matrix M(t) is singular between t = {c.t[idx[k - 1]]:.6g} s "
                         f"and t = {c.t[idx[k]]:.6g} s (det M changes sign)")


def check_samples(flat: np.ndarray, n: int, t: np.ndarray, which: np.ndarray) -> None:
    """:func:`check_mass` and :func:`check_mass_sign` on coefficient rows of several
    systems (``which``: the system of each row), naming the first failing system's sample;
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
