"""Static load cases: the one place where static loads are assembled and their
equilibrium on the mounts is solved.

A load case combines gravity (the model's ``F_static``: the gravity load averaged over
one revolution), a drive torque ``T`` (the crank turns positively about e1 and delivers
``T`` to the driveline, so the frame receives ``-T`` about e1) and a steady vehicle
acceleration ``a`` in g along e1, e2, e3 (the engine receives ``-m a`` at its centre of
mass averaged over one revolution: the generalised force ``-M_bar [a; 0]`` with
``M_bar`` the mean mass matrix). 1 g is standard gravity, 9.80665 m/s^2.

On linear mounts the equilibrium is ``K_mounts q = Q``; each mount's deflection is
``T(r) q`` and the force it transmits to its support its element's force at rest
(``k * deflection`` per axis for a linear mount). When a mount has a force-deflection
curve on some axis (:class:`~enginemount.plant.elastomer.ElastomerMount`), the
equilibrium ``sum_m T_m^T f_m(T_m q) = Q`` is solved by Newton's method from the linear
solution, with the tangent stiffness ``sum_m T_m^T diag(f_m') T_m`` and a backtracking
line search on the residual; a failure, or an equilibrium outside a curve's table, is a
:class:`~enginemount.errors.ModelError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.errors import ModelError
from enginemount.plant.mounts import mount_element

__all__ = ["LoadCase", "load_case", "StaticEquilibrium", "static_load", "static_equilibrium",
           "STANDARD_GRAVITY", "NEWTON_MAX_ITER", "free_dof"]

#: 1 g, m/s^2.
STANDARD_GRAVITY = 9.80665
#: Newton iterations on the mount curves before giving up.
NEWTON_MAX_ITER = 100


@dataclass(frozen=True)
class LoadCase:
    """A named static load case (see the module docstring)."""

    name: str
    gravity: bool = True
    drive_torque_Nm: float = 0.0
    acceleration_g: tuple = (0.0, 0.0, 0.0)


def load_case(spec, mean_gas_torque_Nm: float = 0.0) -> LoadCase:
    """The :class:`LoadCase` of a load-case spec (``name``, ``gravity``,
    ``drive_torque_Nm``, ``acceleration_g``): it holds what it names, its
    ``drive_torque_Nm`` (0 when left out), or ``mean_gas_torque_Nm`` (N m) where it says
    ``mean_gas``."""
    torque = (mean_gas_torque_Nm if spec.drive_torque_Nm == "mean_gas"
              else spec.drive_torque_Nm)
    return LoadCase(spec.name, spec.gravity, float(torque), tuple(spec.acceleration_g))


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


def free_dof(K: np.ndarray) -> int | None:
    """None if the mount stiffness ``K`` holds the engine in every direction; else the
    DOF that dominates a direction it does not hold (its rank, at a tolerance of 1e-12
    times its largest entry, is below full)."""
    scale = np.abs(K).max()
    if scale > 0 and np.linalg.matrix_rank(K, tol=1e-12 * scale) == K.shape[0]:
        return None
    return int(np.argmax(np.abs(np.linalg.svd(K)[2][-1])))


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
                       M_bar: np.ndarray, mounts, on_curves: bool = True
                       ) -> StaticEquilibrium:
    """Equilibrium of ``case`` on the mounts (linear, or on their curves by Newton).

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
    on_curves : bool
        Solve on the mounts' force-deflection curves where they have them (default);
        False: the linear equilibrium ``K_mounts q = Q`` whatever the mounts (with their
        tangent stiffness in ``K_mounts``, as the linear analyses and the optimiser pose
        it).
    """
    Q = static_load(case, F_static, M_bar)
    try:
        q = np.linalg.solve(K_mounts, Q)
    except np.linalg.LinAlgError:
        raise ModelError("the mount stiffness matrix is singular: no static equilibrium "
                         "(the engine floats free in some direction)") from None
    elements = [mount_element(m) for m in mounts]
    if on_curves and any(getattr(el, "nonlinear", False) for el in elements):
        return _on_curves(case, Q, q, elements)
    defl = np.array([el.displacement(q) for el in elements], dtype=float)
    force = np.array([el.force(q, np.zeros(6)) for el in elements], dtype=float)
    return StaticEquilibrium(case, Q, q, defl, force)


def _residual(q, Q, elements, Ts):
    """``sum_m T_m^T f_m(T_m q) - Q`` and the mount forces."""
    f = [np.asarray(el.static_force(T @ q), float) if getattr(el, "nonlinear", False)
         else np.asarray(el.force(q, np.zeros(6)), float) for el, T in zip(elements, Ts,
                                                                            strict=True)]
    return sum(T.T @ fm for T, fm in zip(Ts, f, strict=True)) - Q, np.array(f)


def _jacobian(q, elements, Ts):
    J = np.zeros((6, 6))
    for el, T in zip(elements, Ts, strict=True):
        if getattr(el, "nonlinear", False):
            J += T.T @ (el.tangent(T @ q)[:, None] * T)
        else:
            J += np.asarray(el.K(), dtype=float)
    return J


def _on_curves(case: LoadCase, Q, q, elements) -> StaticEquilibrium:
    """Newton's method with backtracking from the linear solution ``q``."""
    Ts = [np.asarray(el.T(), dtype=float) for el in elements]
    r, f = _residual(q, Q, elements, Ts)
    scale = max(np.abs(Q).max(), np.abs(f).max(), 1e-300)
    for _ in range(NEWTON_MAX_ITER):
        if np.abs(r).max() <= 1e-11 * scale:
            break
        try:
            dq = np.linalg.solve(_jacobian(q, elements, Ts), -r)
        except np.linalg.LinAlgError:
            raise ModelError(f"load case {case.name!r}: the tangent stiffness of the mounts "
                             f"is singular on their curves (a flat curve?): no static "
                             f"equilibrium") from None
        alpha, norm = 1.0, np.abs(r).max()
        while alpha > 1e-8:
            r_new, f_new = _residual(q + alpha * dq, Q, elements, Ts)
            if np.abs(r_new).max() < (1 - 1e-4 * alpha) * norm:
                break
            alpha *= 0.5
        else:
            raise ModelError(f"load case {case.name!r}: Newton's method on the mount curves "
                             f"found no descent (residual {norm:.3e} N): no static "
                             f"equilibrium found")
        q, r, f = q + alpha * dq, r_new, f_new
    else:
        raise ModelError(f"load case {case.name!r}: Newton's method on the mount curves did "
                         f"not converge in {NEWTON_MAX_ITER} iterations (residual "
                         f"{np.abs(r).max():.3e} N)")
    defl = np.array([T @ q for T in Ts])
    for i, (el, d) in enumerate(zip(elements, defl, strict=True)):
        for a, c in enumerate(getattr(el, "curves", (None, None, None))):
            if c is not None and not c.contains(d[a]):
                lo, hi = c.span
                raise ModelError(f"load case {case.name!r}: the deflection of mounts[{i}] "
                                 f"along {'xyz'[a]} is {1e3 * d[a]:.4g} mm, outside its "
                                 f"curve's table [{1e3 * lo:.4g}, {1e3 * hi:.4g}] mm: extend "
                                 f"mounts[{i}].curve.{'xyz'[a]}")
    return StaticEquilibrium(case, Q, q, defl, f)
