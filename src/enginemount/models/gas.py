"""Gas forces: the reaction of the gas torque on the frame, from each cylinder's pressure.

Physics (``docs/forced-response.md``, "Gas forces"). The pressure ``p`` above the
crankcase pushes the piston towards the crank axis with ``p A`` and the cylinder head
(part of the frame) away from it with ``p A``: the pair is internal to the engine and
cancels in the frame. Through the con-rod the piston force puts the torque
``T = -p A dx/dgamma`` on the crank (virtual work: ``T dgamma = -p A dx``), where ``x``
is the piston's distance from the crank axis along its cylinder axis (the exact
slider-crank ``x(gamma)`` of :func:`enginemount.models.consistent.piston_travel`) and
``A = pi bore^2 / 4``. The crank speed is held constant by the load, which acts on the
crank from outside, through the driveline, with ``-T``; with the crank angle relative
to the frame prescribed, that external torque about the shaft axis is the generalised
force on the frame's roll ``phi1``::

    Q_gas = [0, 0, 0, sum_i p_i A_i dx_i/dgamma, 0, 0]

i.e. the frame receives ``-T = +p A dx/dgamma`` about e1 per cylinder: the convention of
:mod:`enginemount.response.static` (the crank delivers ``T`` to the driveline, the frame
receives ``-T`` about e1). In the power stroke ``x`` decreases, so the frame's torque is
negative and the crank's positive. ``Q_gas`` depends on ``t`` only (a pure forcing); the
tilt of the shaft axis with the frame would multiply it by ``q``, a term of second order
that is left out, so the homogeneous (Floquet) problem is unchanged.

Cylinder ``i`` is at ``theta_i = gamma - firing_tdc_i`` degrees after its firing TDC;
``p_i = P(theta_i mod period)`` with ``P`` the linear interpolant of its table, periodic
with the cycle's period (720 deg four-stroke, 360 deg two-stroke).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.models.consistent import piston_travel
from enginemount.plant.engine import GasPressure, Plant, crank_angle

__all__ = ["periodic_breakpoints", "pressure_expr", "gas_force", "has_gas", "mean_gas_torque"]

DEG = np.pi / 180


def periodic_breakpoints(gas: GasPressure) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints ``(angles_deg, pressures_Pa)`` of the table extended by one period's
    wrap-around on both sides, so that linear interpolation on them is the periodic
    interpolation of the table on ``[0, period]``."""
    a = np.asarray(gas.crank_angle_deg, dtype=float)
    p = np.asarray(gas.pressure_Pa, dtype=float)
    P = float(gas.period_deg)
    if a.size > 1 and a[0] == 0.0 and a[-1] == P:     # both ends given: one point
        a, p = a[:-1], p[:-1]
    return np.r_[a[-1] - P, a, a[0] + P], np.r_[p[-1], p, p[0]]


def pressure_expr(theta_deg, gas: GasPressure):
    """Pressure (Pa) at ``theta_deg`` after firing TDC: exact periodic linear
    interpolation, as an SX expression (a sum of ``if_else`` segments)."""
    a, p = periodic_breakpoints(gas)
    P = float(gas.period_deg)
    theta = theta_deg - P * ca.floor(theta_deg / P)     # in [0, P]
    out = 0
    last = a.size - 2
    for k in range(a.size - 1):
        slope = (p[k + 1] - p[k]) / (a[k + 1] - a[k])
        value = p[k] + slope * (theta - a[k])
        # The outer segments are open-ended: theta rounded to P (or 0) stays covered.
        if k == 0:
            inside = theta < a[1]
        elif k == last:
            inside = theta >= a[k]
        else:
            inside = ca.logic_and(theta >= a[k], theta < a[k + 1])
        out += ca.if_else(inside, value, 0)
    return out


def has_gas(plant: Plant) -> bool:
    """Whether any cylinder has a pressure table."""
    return any(c.gas is not None for c in plant.engine.cylinders)


def _frame_torque(plant: Plant, gamma):
    """``sum_i p_i A_i dx_i/dgamma`` (N m) as an SX expression of the symbol ``gamma``."""
    torque = 0
    for cyl in plant.engine.cylinders:
        if cyl.gas is None:
            continue
        _, x, _ = piston_travel(cyl, gamma)
        dx = ca.jacobian(x, gamma)
        theta = gamma / DEG - cyl.firing_tdc_deg
        torque += pressure_expr(theta, cyl.gas) * cyl.gas.area() * dx
    return torque


def gas_force(plant: Plant, t) -> ca.SX:
    """Generalised force (6,) of the gas forces on the frame at time ``t`` (SX): the
    reaction ``+p A dx/dgamma`` of every cylinder's gas torque about e1."""
    Q = ca.SX.zeros(6, 1)
    if not has_gas(plant):
        return Q
    g = ca.SX.sym("gamma")
    Q[3] = ca.substitute(_frame_torque(plant, g), g, crank_angle(plant, t))
    return Q


def mean_gas_torque(plant: Plant, max_step_deg: float = 2.0) -> float:
    """Mean (indicated) torque the gas puts on the crank, N m: the mean over the cycle of
    ``T = -sum_i p_i A_i dx_i/dgamma``. Zero without gas.

    Integrated by 6-point Gauss-Legendre on every piece of at most ``max_step_deg`` of
    each table segment (the integrand is linear times smooth there). ``plant`` is
    numeric.
    """
    nodes, weights = np.polynomial.legendre.leggauss(6)
    total = 0.0
    g = ca.SX.sym("gamma")
    for cyl in plant.engine.cylinders:
        gas = cyl.gas
        if gas is None:
            continue
        _, x, _ = piston_travel(cyl, g)
        dxdg = ca.Function("dxdg", [g], [ca.jacobian(x, g)])
        a, p = periodic_breakpoints(gas)
        P = float(gas.period_deg)
        edges = np.unique(np.clip(a, 0.0, P))
        integral = 0.0      # of p dx/dtheta over theta in degrees
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            n = max(1, int(np.ceil((hi - lo) / max_step_deg)))
            cuts = np.linspace(lo, hi, n + 1)
            mid, half = (cuts[1:] + cuts[:-1]) / 2, (cuts[1:] - cuts[:-1]) / 2
            theta = (mid[:, None] + half[:, None] * nodes[None, :]).ravel()
            w = (half[:, None] * weights[None, :]).ravel()
            pr = np.interp(theta, a, p)
            dx = np.array(dxdg(DEG * (theta + cyl.firing_tdc_deg))).ravel()
            integral += float(np.sum(w * pr * dx))
        total += -float(gas.area()) * integral / P      # mean over the period
    return total
