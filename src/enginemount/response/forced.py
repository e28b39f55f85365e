"""Forced-response analyses: the periodic steady state with its mount forces, and the
time-varying model against the constant one (time-averaged M, time-invariant part of
D and K) on the same forcing."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from enginemount.models.averaged import mean_coefficients
from enginemount.monodromy.driver import floquet
from enginemount.monodromy.result import FloquetResult
from enginemount.periodic.system import PeriodicSystem
from enginemount.plant.mounts import mount_element
from enginemount.quantities import array_of, value_of
from enginemount.response.harmonic import harmonic_balance
from enginemount.response.periodic import PeriodicResponse, periodic_response
from enginemount.response.transmitted import (
    TransmittedForces,
    dynamic_part,
    static_deflection,
    transmitted_forces,
)

__all__ = ["ResponseResult", "CompareResult", "constant_system", "default_method",
           "forced_response", "over_revolutions", "response_at", "compare"]


@dataclass(frozen=True)
class ResponseResult:
    """Periodic forced response at one speed.

    Attributes
    ----------
    speed_hz : float
    response : PeriodicResponse
    forces : TransmittedForces
    floquet : FloquetResult
        Homogeneous system at the same speed.
    static_q : ndarray, shape (6,)
        Static equilibrium under gravity (m, rad), from the mount stiffness.
    static_deflection : ndarray, shape (n_mounts, 3)
        Static deflection of each mount point, m.
    """

    speed_hz: float
    response: PeriodicResponse
    forces: TransmittedForces
    floquet: FloquetResult
    static_q: np.ndarray
    static_deflection: np.ndarray


@dataclass(frozen=True)
class CompareResult:
    """Time-varying against constant model over speeds.

    Attributes
    ----------
    speeds_hz : ndarray, shape (s,)
    varying, constant : tuple of ResponseResult, length s
    dof_difference : ndarray, shape (s, n)
        RMS of (q_varying - q_constant) / RMS of q_varying, per degree of freedom, of
        the dynamic parts (orders > 0: each signal minus its mean over the period).
    mount_difference : ndarray, shape (s, n_mounts)
        Same for the mount force vectors (all three axes together).
    total_force_difference, total_moment_difference : ndarray, shape (s,)
    """

    speeds_hz: np.ndarray
    varying: tuple
    constant: tuple
    dof_difference: np.ndarray
    mount_difference: np.ndarray
    total_force_difference: np.ndarray
    total_moment_difference: np.ndarray


def default_method(mounts) -> str:
    """The periodic method of ``kind: response`` for numeric mounts when none is asked
    for: ``harmonic_balance`` if a mount is hysteretic (a loss factor or dynamic
    tables: the only method that represents it), else ``collocation``."""
    hysteretic = any(getattr(mount_element(m), "hysteretic", False) for m in mounts)
    return "harmonic_balance" if hysteretic else "collocation"


def constant_system(system: PeriodicSystem) -> PeriodicSystem:
    """The constant-coefficient model: ``M``, ``D``, ``K`` replaced by their means over
    the period (the time-invariant parts, :func:`~enginemount.models.averaged.
    mean_coefficients`), the same forcing ``F(t)``."""
    Mb, Db, Kb = mean_coefficients(system)
    if system.backend == "casadi":
        ts = ca.SX.sym("t")
        p = ca.SX.sym("p", system.parameter_values.size)
        F = system.coefficients(ts, p)[3]
        fun = ca.Function("coefficients", [ts, p], [ca.DM(Mb), ca.DM(Db), ca.DM(Kb), F],
                          ["t", "p"], ["M", "D", "K", "F"])
        return PeriodicSystem.from_function(fun, system.period, system.parameter_values,
                                            name=f"{system.name}-constant")
    return PeriodicSystem(M=Mb, D=Db, K=Kb, period=system.period,
                          F=lambda tt: system.evaluate([tt]).F[0], name=f"{system.name}-constant")


def forced_response(model, values, method: str = "collocation", orders: int = 12,
                    accuracy: float = 1e-8, *, system: PeriodicSystem | None = None,
                    revolutions: int = 1, floquet_result: FloquetResult | None = None,
                    **options) -> ResponseResult:
    """Periodic forced response of an engine model at parameter values, with the mount
    forces, the static deflection and the Floquet multipliers.

    Parameters
    ----------
    model : EngineModel
        Provides ``system(values)``, ``parameters`` and the Functions ``K_mounts``,
        ``F_static``.
    values : ndarray, shape (n_p,)
        Parameter values (SI); the speed is ``values[model.parameters.index("speed_hz")]``.
    method : {"collocation", "shooting", "harmonic_balance"}
        Periodic solver (:func:`~enginemount.response.periodic.periodic_response`, or
        :func:`~enginemount.response.harmonic.harmonic_balance`, the one that represents
        hysteretic mounts).
    orders : int
        Highest engine order of the force amplitude tables.
    accuracy : float
        Requested accuracy of the adaptive Floquet engine for the multipliers of the
        homogeneous system (``ResponseResult.floquet``, hence the verdicts ``stable``,
        ``condition`` and the warnings). It does not change the response or the forces,
        which are set by the solver ``options`` (harmonic balance: also the target of its
        adaptive truncation). Default 1e-8.
    system : PeriodicSystem, optional
        The system to solve (default ``model.system(values)``); :func:`compare` passes the
        constant-coefficient one.
    revolutions : int
        Crank revolutions of the forcing's period: 1, or 2 for a four-stroke cycle
        (half orders). The response is solved over that period; the multipliers stay
        those of one revolution (the coefficients' period), and the solver's
        conditioning uses their powers (``X(2T) = X(T)^2``).
    floquet_result : FloquetResult, optional
        The homogeneous system's Floquet result at these values if already computed
        (``floquet(system, accuracy=accuracy)``), so that two responses of one design
        share it; else computed here.
    **options
        Passed to :func:`~enginemount.response.periodic.periodic_response` (``intervals``,
        ``degree``, ``scheme``, ``steps``, ``samples``, ``estimate``).

    Returns
    -------
    ResponseResult
    """
    values = np.asarray(values, dtype=float)
    speed_hz = float(values[model.parameters.index("speed_hz")])
    if system is None:
        system = model.system(values)
    return _solve(model, system, values, speed_hz, method, options, orders, accuracy,
                  revolutions, floquet_result)


def over_revolutions(system: PeriodicSystem, revolutions: int) -> PeriodicSystem:
    """The same system over ``revolutions`` periods (its coefficients' period times
    ``revolutions``): the period of a forcing with half orders."""
    if revolutions == 1:
        return system
    if system.backend != "casadi":
        raise ValueError("a cycle of several revolutions needs a CasADi-backed system")
    return PeriodicSystem.from_function(system.coefficients, revolutions * system.period,
                                        system.parameter_values, name=system.name)


def _solve(model, system, values, speed, method, options, orders, accuracy,
           revolutions=1, fl: FloquetResult | None = None) -> ResponseResult:
    if fl is None:
        fl = floquet(system, accuracy=accuracy)
    mounts = model.parameters.describe(values).mount_list()
    if method == "harmonic_balance":
        resp = harmonic_balance(over_revolutions(system, revolutions), mounts, revolutions,
                                multipliers=fl.multipliers ** revolutions, accuracy=accuracy,
                                **options)
    else:
        resp = periodic_response(over_revolutions(system, revolutions), method,
                                 multipliers=fl.multipliers ** revolutions, **options)
    forces = transmitted_forces(mounts, resp, orders, revolutions)
    K = np.array(model.functions["K_mounts"](values))
    Fs = np.array(model.functions["F_static"](values)).ravel()
    q_s, dfl = static_deflection(K, Fs, mounts)
    return ResponseResult(speed, resp, forces, fl, q_s, dfl)


def response_at(model, speed_hz: float, method: str = "collocation", orders: int = 12,
                accuracy: float = 1e-8, revolutions: int = 1, **options) -> ResponseResult:
    """:func:`forced_response` at the model's default parameters with ``speed_hz``.

    Parameters are those of :func:`forced_response`; ``ResponseResult.speed_hz`` is
    ``speed_hz`` as given, in Hz (``"1800 rpm"`` is read as in a problem file).
    """
    speed_hz = value_of(speed_hz, "Hz", "speed", "speed_hz")
    values = model.values({"speed_hz": speed_hz})
    return _solve(model, model.system(values), values, speed_hz, method, options, orders,
                  accuracy, revolutions)


def _rel_rms(a: np.ndarray, b: np.ndarray, axis) -> np.ndarray:
    """RMS of ``a - b`` over RMS of ``a``, of their dynamic parts (orders > 0)."""
    a, b = dynamic_part(a), dynamic_part(b)
    num = np.sqrt(np.mean((a - b) ** 2, axis=axis))
    den = np.sqrt(np.mean(a**2, axis=axis))
    return np.where(den > 0, num / np.where(den > 0, den, 1), 0.0)


def compare(model, speeds_hz, method: str = "collocation", orders: int = 12,
            accuracy: float = 1e-8, revolutions: int = 1, **options) -> CompareResult:
    """Time-varying and constant models on the same forcing at each speed.

    Parameters
    ----------
    model : EngineModel
    speeds_hz : float or array_like
        Speeds, Hz; the other parameters are the model's defaults.
    method, orders, accuracy, revolutions, **options
        As in :func:`forced_response`, for both models (``accuracy``: the multipliers of
        the time-varying and of the constant system).

    Returns
    -------
    CompareResult
    """
    speeds = np.atleast_1d(array_of(speeds_hz, "Hz", "speed", "speeds_hz"))
    var, con = [], []
    for f in speeds:
        values = model.values({"speed_hz": f})
        s = model.system(values)
        var.append(_solve(model, s, values, f, method, options, orders, accuracy,
                          revolutions))
        con.append(_solve(model, constant_system(s), values, f, method, options, orders,
                          accuracy, revolutions))
    dof = np.array([_rel_rms(a.response.q, b.response.q, axis=1) for a, b in zip(var, con,
                                                                                 strict=True)])
    # the force differences of the dynamic parts (orders > 0), all three axes together
    mnt = np.array([_vector_rel_rms(a.forces.mount_force_dynamic,
                                    b.forces.mount_force_dynamic, axis=1)
                    for a, b in zip(var, con, strict=True)])
    tf, tm = (np.array([float(_vector_rel_rms(a.forces.dynamic_total()[i],
                                              b.forces.dynamic_total()[i], axis=0))
                        for a, b in zip(var, con, strict=True)]) for i in (0, 1))
    return CompareResult(speeds, tuple(var), tuple(con), dof, mnt, tf, tm)


def _vector_rel_rms(a: np.ndarray, b: np.ndarray, axis: int) -> np.ndarray:
    """RMS over time of ``|a - b|`` (the vector norm along ``axis``) over that of
    ``|a|``."""
    num = np.sqrt(np.mean(((a - b) ** 2).sum(axis=axis), axis=-1))
    return num / np.maximum(np.sqrt(np.mean((a**2).sum(axis=axis), axis=-1)), 1e-300)
