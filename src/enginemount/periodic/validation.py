"""Checks of a user's periodic system at the boundary, each a one-line error naming the
argument (as scipy's ``solve_ivp`` does).

:class:`~enginemount.periodic.system.PeriodicSystem` runs :func:`check_coefficients` once
when it is built from the user's coefficients: at a few sampled times ``t`` each
coefficient must equal itself at ``t + T`` (periodic with the given period) and the mass
matrix must be positive definite. Systems that a model builds
(:meth:`~enginemount.periodic.system.PeriodicSystem.from_function`) are periodic by
construction and checked by the model.
"""

from __future__ import annotations

import warnings
from types import MappingProxyType, SimpleNamespace

import numpy as np

__all__ = ["check_coefficients", "check_forced", "system_options", "SYSTEM_OPTIONS",
           "PERIODIC_RTOL", "PERIODIC_WARN_RTOL", "CHECK_FRACTIONS"]

#: The keyword-only options of a periodic system's constructors and their defaults
#: (:class:`~enginemount.periodic.system.PeriodicSystem`, ``first_order``).
SYSTEM_OPTIONS = MappingProxyType({"time": None, "parameters": None,
                                   "parameter_values": None, "name": "system",
                                   "breakpoints": None})


def system_options(where: str, options: dict) -> dict:
    """``options`` over :data:`SYSTEM_OPTIONS`; a TypeError naming an option that is not
    one, as Python names an unexpected keyword argument."""
    for key in options:
        if key not in SYSTEM_OPTIONS:
            raise TypeError(f"{where}() got an unexpected keyword argument `{key}` (its "
                            f"options: {', '.join(SYSTEM_OPTIONS)})")
    return {**SYSTEM_OPTIONS, **options}

#: A coefficient that differs from itself one period later by more than this (relative to
#: its largest entry at the check times) is refused: the period is wrong.
PERIODIC_RTOL = 1e-6

#: Above this (and below :data:`PERIODIC_RTOL`) the difference is warned: a period given
#: to a few digits.
PERIODIC_WARN_RTOL = 1e-9

#: Fractions of the period where the coefficients are checked: generic points, so that a
#: coefficient switching at simple fractions of the period (0, 1/2, 1/3) is not sampled on
#: its switch, where ``t`` and ``t + T`` may round to opposite sides.
CHECK_FRACTIONS = (0.0917, 0.2718, 0.4142, 0.6180, 0.8571)


def _check_times(system) -> np.ndarray:
    """:data:`CHECK_FRACTIONS` of the period, each moved off a breakpoint."""
    T = system.period
    t = np.array(CHECK_FRACTIONS) * T
    for b in system.breakpoints:
        t = np.where(np.abs(t - b) < 1e-6 * T, t + 1e-3 * T, t)
    return t


def _samples(system, t: np.ndarray) -> SimpleNamespace:
    """``M, D, K`` (m, n, n) and ``F`` (m, n) at ``t``: the coefficient Function called
    directly (building its sampler here would cost a few ms per system, for ten
    samples), or the numpy backend's evaluation."""
    if system.backend != "casadi":
        c = system.evaluate(t)
        return SimpleNamespace(M=c.M, D=c.D, K=c.K, F=c.F)
    n, p = system.n, system.parameter_values
    out = [system.coefficients(ti, p) for ti in t]
    arr = [np.stack([np.asarray(o[k], dtype=float).reshape(n, -1) for o in out])
           for k in range(4)]
    return SimpleNamespace(M=arr[0], D=arr[1], K=arr[2], F=arr[3][..., 0])


def check_coefficients(system, keys: dict[str, str]) -> None:
    """Periodicity of every coefficient and a positive definite mass (module docstring).

    ``keys`` maps the coefficients' internal names to the names the user gave them
    (``{"M": "M", "D": "D", "K": "K", "F": "F"}``, or for a first-order system
    ``{"D": "A", "F": "f"}``); a missing key is not checked.
    """
    t = _check_times(system)
    here, later = _samples(system, t), _samples(system, t + system.period)
    worst = (0.0, "", 0.0, 0.0)
    for key, user in keys.items():
        a, b = getattr(here, key), getattr(later, key)
        if not (np.isfinite(a).all() and np.isfinite(b).all()):
            k = int(np.argmax(~np.isfinite(a.reshape(len(t), -1)).all(axis=1)))
            raise ValueError(f"`{user}` is not finite at t = {t[k]:.6g} s")
        scale = float(np.abs(a).max()) if a.size else 0.0
        if scale == 0.0:
            continue
        diff = np.abs(b - a).reshape(len(t), -1).max(axis=1) / scale
        k = int(np.argmax(diff))
        if diff[k] > worst[0]:
            worst = (float(diff[k]), user, float(t[k]), scale)
    rel, user, tk, scale = worst
    if rel > PERIODIC_RTOL:
        raise ValueError(f"`{user}` is not periodic with `period` = {system.period:.6g} s: "
                         f"{user}(t + period) differs from {user}(t) by {rel * scale:.3g} at "
                         f"t = {tk:.6g} s (its largest entry is {scale:.3g}); give the period "
                         f"of the coefficients")
    if rel > PERIODIC_WARN_RTOL:
        warnings.warn(f"`{user}` is periodic with `period` = {system.period:.9g} s only to "
                      f"{rel:.2g} relative (at t = {tk:.6g} s): give the period to more "
                      f"digits", UserWarning, stacklevel=4)
    if "M" in keys:
        _check_definite(here.M, t)


def _check_definite(M: np.ndarray, t: np.ndarray) -> None:
    """ValueError unless the symmetric part of each ``M`` is positive definite."""
    sym = 0.5 * (M + M.transpose(0, 2, 1))
    lam = np.linalg.eigvalsh(sym)
    big = np.abs(lam).max(axis=1)
    bad = lam[:, 0] <= 1e-14 * np.maximum(big, 1e-300)
    if bad.any():
        k = int(np.argmax(bad))
        if big[k] == 0:
            what = "a zero"
        elif lam[k, -1] < 0:
            what = "a negative"
        elif lam[k, 0] < 0:
            what = "an indefinite"
        else:
            what = "a singular"
        raise ValueError(f"`M` must be positive definite: at t = {t[k]:.6g} s its smallest "
                         f"eigenvalue is {lam[k, 0]:.6g} ({what} mass matrix)")


def check_forced(system, name: str = "system") -> None:
    """ValueError when ``system`` was built without forcing: its periodic response is
    zero."""
    if not system.forced:
        f = "f" if system.order == 1 else "F"
        raise ValueError(f"`{name}` has no forcing, so its periodic response is zero: give "
                         f"the forcing as `{f}=` when building the system")
