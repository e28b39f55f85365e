"""Static load cases: the one place where static loads are assembled and their
equilibrium on the mounts is solved.

A load case combines gravity (the model's ``F_static``: the gravity load averaged over
one revolution), a drive torque ``T`` (the crank turns positively about e1 and delivers
``T`` to the driveline, so the frame receives ``-T`` about e1) and a steady vehicle
acceleration ``a`` in g along e1, e2, e3 (the engine receives ``-m a`` at its centre of
mass averaged over one revolution: the generalised force ``-M_bar [a; 0]`` with
``M_bar`` the mean mass matrix). 1 g is standard gravity, 9.80665 m/s^2.

The mounts are linear here: ``K_mounts q = Q``; each mount's deflection is
``T(r) q`` and the force it transmits to its support its element's force at rest
(``k * deflection`` per axis for a linear mount).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.errors import ModelError
from enginemount.plant.mounts import mount_element

__all__ = ["LoadCase", "StaticEquilibrium", "static_load", "static_equilibrium",
           "STANDARD_GRAVITY"]

#: 1 g, m/s^2.
STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class LoadCase:
    """A named static load case (see the module docstring)."""

    name: str
    gravity: bool = True
    drive_torque_Nm: float = 0.0
    acceleration_g: tuple = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class StaticEquilibrium:
    """Static equilibrium of one load case.

    Attributes
    ----------
    case : LoadCase
    load : ndarray, shape (6,)
        Generalised load on the frame, N and N m.
    q : ndarray, shape (6,)
        Displacement of the frame, m and rad.
    deflection : ndarray, shape (n_mounts, 3)
        Deflection of each mount point, m.
    force : ndarray, shape (n_mounts, 3)
        Force each mount transmits to its support, N.
    """

    case: LoadCase
    load: np.ndarray
    q: np.ndarray
    deflection: np.ndarray
    force: np.ndarray


def static_load(case: LoadCase, F_static: np.ndarray, M_bar: np.ndarray) -> np.ndarray:
    """The generalised load (6,) of a load case."""
    Q = np.zeros(6)
    if case.gravity:
        Q += np.asarray(F_static, dtype=float).ravel()
    Q[3] -= case.drive_torque_Nm
    a = STANDARD_GRAVITY * np.asarray(case.acceleration_g, dtype=float)
    Q -= M_bar @ np.r_[a, 0.0, 0.0, 0.0]
    return Q


def static_equilibrium(case: LoadCase, K_mounts: np.ndarray, F_static: np.ndarray,
                       M_bar: np.ndarray, mounts) -> StaticEquilibrium:
    """Equilibrium of ``case`` on linear mounts.

    Parameters
    ----------
    case : LoadCase
    K_mounts : ndarray, shape (6, 6)
    F_static : ndarray, shape (6,)
        Gravity load averaged over one revolution.
    M_bar : ndarray, shape (6, 6)
        Mass matrix averaged over one revolution.
    mounts : sequence of mount descriptions or elements
        Numeric mounts (see :mod:`enginemount.plant.mounts`).
    """
    Q = static_load(case, F_static, M_bar)
    try:
        q = np.linalg.solve(K_mounts, Q)
    except np.linalg.LinAlgError:
        raise ModelError("the mount stiffness matrix is singular: no static equilibrium "
                         "(the engine floats free in some direction)") from None
    elements = [mount_element(m) for m in mounts]
    defl = np.array([el.displacement(q) for el in elements], dtype=float)
    force = np.array([el.force(q, np.zeros(6)) for el in elements], dtype=float)
    return StaticEquilibrium(case, Q, q, defl, force)
