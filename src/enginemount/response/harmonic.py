"""Forced periodic steady state by harmonic balance, with hysteretic mounts.

Over the forced period ``T`` (one revolution, or two for a four-stroke cycle),
``q(t) = sum_{l=-N..N} Q_l exp(i l W t)``, ``W = 2 pi / T``. The coefficients are
periodic too, ``A(t) = sum_m A_m exp(i m W t)`` for ``A = M, D, K``, with their Fourier
coefficients ``A_m`` from uniform samples (``S = max(8 N, 64)`` points over ``T``: every
``|m| <= 2 N`` that couples two retained harmonics, without aliasing from harmonics below
``S - 2 N``). Balancing each harmonic ``j`` gives Hill's system

    sum_l [ -(l W)^2 M_{j-l} + i l W D_{j-l} + K_{j-l} ] Q_l + Z_j Q_j = F_j,

where ``Z_l`` changes the time-domain mounts into the frequency-domain ones: for every
hysteretic mount (:class:`~enginemount.plant.elastomer.ElastomerMount`), ``T^T diag(k*(f_l)
- k) T - i l W T^T diag(c_eq) T``, with the complex stiffness ``k*(f) = k'(f) (1 + i eta(f)
sign f)`` and ``c_eq`` the time-domain stand-in that the model's ``D`` carries. For
viscous mounts ``Z = 0`` and the solution is that of collocation.

The truncation ``N`` starts at ``harmonics`` (default ``12 r`` for ``r`` revolutions: the
default order tables) and the solution is compared with ``2 N``; without ``harmonics``,
``N`` doubles until the difference (relative to ``max |x|``, ``x = [q; q']``, on the output
grid) is within ``accuracy`` or ``2 N`` reaches :data:`MAX_HARMONICS`. The ``2 N`` solution is
reported with that difference as its error estimate. An estimate above ``accuracy`` is
warned of only when ``harmonics`` was given below :data:`MAX_HARMONICS` (raising it is
the remedy); at the adaptive loop's cap or at the maximum the forcing's own slowly
decaying harmonics set it, no key changes it, and it stands in ``error_estimate``.
"""

from __future__ import annotations

import numpy as np

from enginemount.errors import ModelError
from enginemount.monodromy.driver import floquet
from enginemount.periodic.checks import check_mass
from enginemount.periodic.system import PeriodicSystem, check_system
from enginemount.periodic.validation import check_forced
from enginemount.plant.mounts import mount_element
from enginemount.response.periodic import PeriodicResponse, verdicts

__all__ = ["harmonic_balance", "harmonic_truncation", "hill_solve", "MAX_HARMONICS"]

#: The largest truncation the adaptive loop reaches, and the most `analysis.harmonics` may
#: give (harmonics of the forced period).
MAX_HARMONICS = 128


def _mount_corrections(mounts, n: int):
    """The hysteretic elements and their summed stand-in damping (n x n)."""
    hyst = [el for el in (mount_element(m) for m in mounts) if getattr(el, "hysteretic", False)]
    C_eq = np.zeros((n, n))
    for el in hyst:
        T = np.asarray(el.T(), dtype=float)
        C_eq += np.asarray(el.C(), dtype=float) - T.T @ (el.viscous_damping()[:, None] * T)
    return hyst, C_eq


def hill_solve(system: PeriodicSystem, N: int, mounts=()) -> np.ndarray:
    """The harmonics ``Q`` (n, 2 N + 1), ``l = -N..N``, of the periodic response of
    ``system`` over its period (of ``q``, or of ``x`` for a first-order system), with
    the hysteretic ``mounts`` in the frequency domain."""
    n, T = system.n, system.period
    S = max(8 * N, 64)
    c = system.evaluate(np.arange(S) * (T / S))
    check_mass(c)
    Mh, Dh, Kh = (np.fft.fft(a, axis=0) / S for a in (c.M, c.D, c.K))
    Fh = np.fft.fft(c.F, axis=0) / S
    ls = np.arange(-N, N + 1)
    W = 2 * np.pi / T
    idx = (ls[:, None] - ls[None, :]) % S                       # (L, L): j - l
    lw = (ls * W)[None, :, None, None]
    if system.order == 1:                                       # M x' + D x = F
        H = 1j * lw * Mh[idx] + Dh[idx]
    else:
        H = -lw**2 * Mh[idx] + 1j * lw * Dh[idx] + Kh[idx]      # (L, L, n, n)
    hyst, C_eq = _mount_corrections(mounts, n)
    f_hz = ls / T
    diag = np.zeros((ls.size, n, n), dtype=complex)
    for el in hyst:
        Tm = np.asarray(el.T(), dtype=float)
        dk = el.complex_stiffness(f_hz) - np.array([float(x) for x in
                                                    el.stiffness.as_list()])[:, None]
        diag += np.einsum("ai,al,aj->lij", Tm, dk, Tm)
    diag -= 1j * (ls * W)[:, None, None] * C_eq[None]
    H[np.arange(ls.size), np.arange(ls.size)] += diag
    A = H.transpose(0, 2, 1, 3).reshape(ls.size * n, ls.size * n)
    b = Fh[ls % S].reshape(-1)
    try:
        Q = np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        raise ModelError("the harmonic balance system is singular: the periodic response is "
                         "not unique (a free mode, or an undamped resonance)") from None
    return Q.reshape(ls.size, n).T


def _series(Q: np.ndarray, period: float, t: np.ndarray):
    N = (Q.shape[1] - 1) // 2
    ls = np.arange(-N, N + 1)
    W = 2 * np.pi / period
    e = np.exp(1j * W * np.outer(ls, t))                        # (L, m)
    q = (Q @ e).real
    qd = ((Q * (1j * W * ls)[None, :]) @ e).real
    return q, qd


def _truncated(system, mounts, revolutions, harmonics, accuracy, t):
    """``(N, Q_2N, x_2N, error estimate)`` of the truncation loop (module docstring) on
    the output grid ``t``."""
    N = harmonics if harmonics is not None else 12 * revolutions
    Q1 = hill_solve(system, N, mounts)
    while True:
        Q2 = hill_solve(system, 2 * N, mounts)
        x1, x2 = np.vstack(_series(Q1, system.period, t)), np.vstack(_series(Q2, system.period, t))
        err = float(np.abs(x1 - x2).max() / max(np.abs(x2).max(), 1e-300))
        if harmonics is not None or err <= accuracy or 4 * N > MAX_HARMONICS:
            return N, Q2, x2, err
        N, Q1 = 2 * N, Q2


def harmonic_truncation(system: PeriodicSystem, mounts=(), revolutions: int = 1, *,
                        harmonics: int | None = None, samples: int = 256,
                        accuracy: float = 1e-8) -> int:
    """The number of harmonics ``2 N`` of the solution :func:`harmonic_balance` reports
    with these arguments (its truncation loop, without the multipliers)."""
    t = np.arange(samples) * (system.period / samples)
    return 2 * _truncated(system, mounts, revolutions, harmonics, accuracy, t)[0]


def harmonic_balance(system: PeriodicSystem, mounts=(), revolutions: int = 1, *,
                     harmonics: int | None = None,
                     samples: int = 256, multipliers=None,
                     accuracy: float = 1e-8) -> PeriodicResponse:
    """The periodic response of ``system`` over its period by harmonic balance.

    Parameters
    ----------
    system : PeriodicSystem
        With forcing ``F``, over the forced period (see
        :func:`~enginemount.response.forced.over_revolutions`); its ``D`` holds the
        mounts' time-domain stand-in, which is taken out again for hysteretic mounts.
        Any size ``n``; a first-order system ``x' = A x + f`` too (``q`` is then ``x``,
        ``qdot`` its derivative, ``harmonics`` those of ``x``).
    mounts : sequence of mount descriptions or elements
        Numeric mounts of the model (second-order systems of the mounts' 6 DOFs).
    revolutions : int
        Crank revolutions in the period (sets the default truncation).
    harmonics : int, optional
        Truncation ``N`` (compared with ``2 N``). Default: adaptive from 12 per
        revolution of the period.
    samples : int
        Points of the output grid over the period.
    multipliers : array
        Floquet multipliers of the time-domain system (the verdicts).
    accuracy : float
        Target of the adaptive truncation (relative to ``max |x|``).

    Returns
    -------
    PeriodicResponse
        ``method = "harmonic_balance"``, ``resolution = {"harmonics": 2 N}``,
        ``harmonics`` the ``2 N`` harmonics.
    """
    check_system(system)
    check_forced(system)
    if mounts and system.order == 1:
        raise ValueError("`mounts` apply to second-order systems (M, D, K), not to a "
                         "first-order one")
    if multipliers is None:
        multipliers = floquet(system, accuracy=accuracy).multipliers
    multipliers, cond, stable, warnings = verdicts(multipliers)
    t = np.arange(samples) * (system.period / samples)
    N, Q2, x2, err = _truncated(system, mounts, revolutions, harmonics, accuracy, t)
    if err > accuracy and harmonics is not None and harmonics < MAX_HARMONICS:
        # Warned only where the user can act: their own truncation set the estimate. The
        # adaptive loop's cap, or analysis.harmonics at its maximum, leaves the estimate
        # to the forcing's slowly decaying harmonics (a pressure table's kinks decay as
        # 1/l^2), which no key changes; the estimate is reported (error_estimate) as is.
        warnings.append(f"harmonic balance: truncation error estimate {err:.2e} above the "
                        f"requested accuracy {accuracy:.0e} at {2 * N} harmonics "
                        f"(analysis.harmonics = {harmonics} set the truncation; give more, "
                        f"at most {MAX_HARMONICS})")
    warnings += _table_warnings(mounts, Q2, system.period)
    n = system.n
    return PeriodicResponse(t, x2[:n], x2[n:], "harmonic_balance", err, system.period,
                            {"harmonics": 2 * N}, multipliers, stable, cond, tuple(warnings),
                            Q2, order=system.order)


def _table_warnings(mounts, Q: np.ndarray, period: float) -> list[str]:
    """Where a mount's response has content (> 1e-3 of its largest harmonic) at
    frequencies outside its dynamic table."""
    out = []
    N = (Q.shape[1] - 1) // 2
    f = np.arange(1, N + 1) / period
    for i, m in enumerate(mounts):
        el = mount_element(m)
        table = getattr(el, "dynamic", None)
        if table is None:
            continue
        u = np.abs(np.asarray(el.T(), dtype=float) @ Q[:, N + 1:]).max(axis=0)
        used = f[u > 1e-3 * max(u.max(), 1e-300)]
        bad = table.outside(used)
        if bad.size:
            out.append(f"mounts[{i}].dynamic: the response has content at {bad.min():.4g} to "
                       f"{bad.max():.4g} Hz, outside the table ({table.frequency_hz[0]:g} to "
                       f"{table.frequency_hz[-1]:g} Hz): the table's end values are used")
    return out
