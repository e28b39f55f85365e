"""The model seam: every formulation produces the same named CasADi Functions."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import casadi as ca
import numpy as np

from enginemount.errors import ProblemError
from enginemount.models.gas import gas_force
from enginemount.periodic.system import PeriodicSystem
from enginemount.plant.engine import DOF_NAMES, DOF_UNITS, ForceLoad, Plant, crank_angle
from enginemount.plant.mounts import assemble, displacement_map
from enginemount.plant.parameters import ParameterVector

__all__ = ["Formulation", "EngineModel", "build_model"]


class Formulation(Protocol):
    """A way of writing the inertial terms of the equations of motion.

    ``inertial_terms(plant, t)`` receives a plant whose leaves are SX symbols and the
    SX time symbol, and returns SX expressions ``M`` (6 x 6), ``D_inertial`` (6 x 6,
    the velocity matrix without mount damping), ``K_inertial`` (6 x 6, stiffness
    terms of inertial origin, zero in the paper), ``F`` (6,) periodic forcing and
    ``F_static`` (6,) constant load (gravity).
    """

    name: str

    def inertial_terms(self, plant: Plant, t: ca.SX) -> dict[str, ca.SX]: ...


@dataclass(frozen=True)
class EngineModel:
    """An engine-mount model frozen into CasADi Functions of ``(t, p)``.

    Attributes
    ----------
    formulation : str
    parameters : ParameterVector
        Names, units, default values and symbols of ``p``.
    coefficients : casadi.Function
        ``(t, p) -> (M, D, K, F)`` as consumed by :class:`PeriodicSystem`.
    functions : dict of str to casadi.Function
        ``M(t, p)``, ``D(t, p)``, ``K(p)``, ``C(p)``, ``F(t, p)``, ``F_static(p)``.
    dof_names, dof_units : tuple of str
    notes : tuple of str
        Warnings about how the model represents its inputs (the time-domain stand-in of
        hysteretic mounts), printed with the run's warnings.
    operating_point : dict or None
        Where the mounts were linearised (see :mod:`enginemount.response.operating`).
    """

    formulation: str
    parameters: ParameterVector
    coefficients: ca.Function
    functions: dict
    dof_names: tuple = DOF_NAMES
    dof_units: tuple = DOF_UNITS
    time_unit: str = "s"
    notes: tuple = ()
    operating_point: dict | None = None

    def values(self, overrides: dict[str, float] | None = None) -> np.ndarray:
        return self.parameters.values_with(overrides)

    def system(self, values=None, overrides: dict[str, float] | None = None) -> PeriodicSystem:
        """The :class:`PeriodicSystem` at parameter values (default: the template's)."""
        v = self.values(overrides) if values is None else np.asarray(values, dtype=float)
        speed = v[self.parameters.index("speed_hz")]
        if not (np.isfinite(speed) and speed > 0):
            raise ProblemError("speed_hz", f"must be > 0, got {speed}")
        return PeriodicSystem.from_function(self.coefficients, 1.0 / speed, v,
                                            name=self.formulation)


def user_loads(plant: Plant, t) -> ca.SX:
    """Generalised force (6,) of the user's Fourier loads on the frame."""
    gamma = crank_angle(plant, t)
    Q = ca.SX.zeros(6, 1)
    for load in plant.loads:
        d = ca.vertcat(*load.direction.as_list())
        d = d / ca.norm_2(d)
        value = load.amplitude * ca.cos(load.order * gamma + load.phase_deg * (np.pi / 180))
        if isinstance(load, ForceLoad):
            Q += ca.mtimes(displacement_map(load.point).T, value * d)
        else:
            Q += ca.vertcat(ca.SX.zeros(3, 1), value * d)
    return Q


def build_model(plant: Plant, formulation, balanced=None) -> EngineModel:
    """Freeze ``formulation`` applied to ``plant``'s structure into Functions.

    The numbers in ``plant`` are only the default parameter values; the structure
    (number of cylinders and mounts) fixes the Functions.

    Parameters
    ----------
    plant : Plant
    formulation : Formulation
    balanced : array_like, shape (6,), optional
        A constant generalised load (N, N m) that ``F`` carries but that the equilibrium
        the mounts are linearised about already balances (the operating point's drive
        torque held by the gas forcing's mean; see
        :func:`enginemount.preparation.model.balanced_forcing`): subtracted from ``F``, so
        that the response is the deviation from that equilibrium. None: nothing.
    """
    pv = ParameterVector(plant)
    sym = pv.symbolic
    t = ca.SX.sym("t")
    p = pv.symbols
    terms = formulation.inertial_terms(sym, t)
    K_m, C_m = assemble(sym.mount_list())
    M = terms["M"]
    D = terms["D_inertial"] + C_m
    K = terms["K_inertial"] + K_m
    # The forcing of every formulation: its inertial terms, the user's loads and the
    # reaction of the gas torque (zero without engine.gas).
    F = ca.reshape(terms["F"], 6, 1) + user_loads(sym, t) + gas_force(sym, t)
    if balanced is not None:
        F = F - ca.DM(np.asarray(balanced, dtype=float).reshape(6, 1))
    fs = {
        "M": ca.Function("M", [t, p], [M], ["t", "p"], ["M"]),
        "D": ca.Function("D", [t, p], [D], ["t", "p"], ["D"]),
        "K": ca.Function("K", [t, p], [K], ["t", "p"], ["K"]),
        "K_mounts": ca.Function("K_mounts", [p], [K_m], ["p"], ["K"]),
        "C_mounts": ca.Function("C_mounts", [p], [C_m], ["p"], ["C"]),
        "F": ca.Function("F", [t, p], [F], ["t", "p"], ["F"]),
        "F_static": ca.Function("F_static", [p], [ca.reshape(terms["F_static"], 6, 1)],
                                ["p"], ["F_static"]),
    }
    # Common subexpressions (many in a Hessian of an exact energy) cost evaluations:
    # on the consistent Table 1 model cse cuts 6076 instructions to 4014.
    M_, D_, K_, F_ = ca.cse([M, D, K, F])
    coeff = ca.Function("coefficients", [t, p], [M_, D_, K_, F_], ["t", "p"],
                        ["M", "D", "K", "F"])
    return EngineModel(formulation.name, pv, coeff, fs)
