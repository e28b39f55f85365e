"""Gauss-Legendre steps with forcing: ``x_{k+1} = Phi_k x_k + psi_k``.

The steps of :mod:`~enginemount.monodromy.integrators.gauss_steps` with right-hand sides
for the forcing: for ``M q'' + D q' + K q = F`` the stage accelerations solve

    M_i a_i + sum_k (h A_ik D_i + h^2 (A^2)_ik K_i) a_k = -K_i q0 - (h c_i K_i + D_i) v0 + F_i,

and for a first-order system ``M x' + D x = F`` the stage derivatives
``M_i k_i + sum_k h A_ik D_i k_k = -D_i x0 + F_i``; the forcing's columns give ``psi``.
Each step has its own length (a step may be a fraction of a grid step: the simulation's
output times), and several forcings can share one factorisation (the periods of a long
simulation, whose stage matrices repeat while their forcing does not). numpy (LAPACK)
throughout: these steps are taken once per simulation, not per ladder level.
"""

from __future__ import annotations

import numpy as np

from enginemount.errors import ModelError
from enginemount.monodromy.integrators.gauss_tableau import gauss_tableau

__all__ = ["affine_steps", "STAGE_BYTES"]

#: Bytes of stage matrices per batched solve (steps are solved in chunks of this size).
STAGE_BYTES = 32 * 2**20


def affine_steps(M, D, K, F, h, stages: int, order: int = 2):
    """Step maps of ``B`` steps from the coefficients at their Gauss nodes.

    Parameters
    ----------
    M, D, K : ndarray, shape (B, s, n, n)
        Coefficients at the ``s`` nodes of each step (``K`` unused for ``order`` 1).
    F : ndarray, shape (B, s, n, P) or None
        ``P`` forcings at the nodes (None: none).
    h : ndarray, shape (B,)
        Step lengths, s.
    stages : int
        ``s``.
    order : {1, 2}

    Returns
    -------
    Phi : ndarray, shape (B, m, m)
        ``m = 2 n`` (state ``[q; q']``) or ``n``.
    psi : ndarray, shape (B, m, P) or None
    """
    A, b, c = gauss_tableau(stages)
    B, s, n, _ = M.shape
    h = np.asarray(h, dtype=float).reshape(B)
    P = 0 if F is None else F.shape[-1]
    chunk = max(1, STAGE_BYTES // (8 * (s * n) ** 2))
    m = n if order == 1 else 2 * n
    Phi = np.empty((B, m, m))
    psi = None if F is None else np.empty((B, m, P))
    for lo in range(0, B, chunk):
        sl = slice(lo, min(B, lo + chunk))
        Fc = None if F is None else F[sl]
        ph, ps = _chunk(M[sl], D[sl], K[sl], Fc, h[sl], (A, b, c), order)
        Phi[sl] = ph
        if psi is not None:
            psi[sl] = ps
    return Phi, psi


def _chunk(M, D, K, F, h, tableau, order):
    A, b, c = tableau
    B, s, n, _ = M.shape
    hA = h[:, None, None] * A[None]                                   # (B, s, s)
    G = hA[:, :, None, :, None] * D[:, :, :, None, :]
    if order == 2:
        hA2 = (h * h)[:, None, None] * (A @ A)[None]
        G = G + hA2[:, :, None, :, None] * K[:, :, :, None, :]
    for i in range(s):
        G[:, i, :, i, :] += M[:, i]
    cols = [-D] if order == 1 else [-K, -(D + (h[:, None] * c[None])[:, :, None, None] * K)]
    if F is not None:
        cols.append(F)
    R = np.concatenate(cols, axis=-1)
    try:
        acc = np.linalg.solve(G.reshape(B, s * n, s * n), R.reshape(B, s * n, R.shape[-1]))
    except np.linalg.LinAlgError as exc:
        raise ModelError(f"Gauss-Legendre stage system is singular ({exc})") from None
    acc = acc.reshape(B, s, n, -1)
    wv = h[:, None] * b[None]                                         # (B, s)
    vel = np.einsum("bi,bipq->bpq", wv, acc)
    m = n if order == 1 else 2 * n
    out = np.zeros((B, m, acc.shape[-1]))
    if order == 1:
        out[:, :, :n] = np.eye(n)
        out += vel
    else:
        wq = (h * h)[:, None] * (b @ A)[None]
        out[:, :n, :n] = np.eye(n)
        out[:, :n, n:2 * n] = h[:, None, None] * np.eye(n)
        out[:, n:, n:2 * n] = np.eye(n)
        out[:, :n] += np.einsum("bi,bipq->bpq", wq, acc)
        out[:, n:] += vel
    if not np.isfinite(out).all():
        raise ModelError("Gauss-Legendre step matrices are not finite")
    return out[:, :, :m], (out[:, :, m:] if F is not None else None)
