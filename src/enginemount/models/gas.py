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

A pressure map (tables by speed and load, :class:`~enginemount.plant.engine.GasTable`)
is read at its ``load`` and at the engine speed ``f``: between the two loads of the map
that bracket ``load`` linearly, and at each of them linearly in speed between the two
tables that bracket ``f`` (held at the end tables outside the map's speeds):
``P(theta, f) = sum_j w_j(f) P_j(theta)`` with weights that sum to 1. The ``P_j`` are
first resampled on the union of all the tables' angles (exact: each one's linear
interpolant has its breakpoints there), so ``P(., f)`` is one linear interpolant with
pressures that are expressions of the speed parameter: a swept response reads the map
at every speed of its grid.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.models.consistent import piston_travel
from enginemount.plant.engine import GasPressure, Plant, crank_angle

__all__ = ["periodic_breakpoints", "pressure_expr", "gas_force", "has_gas", "mean_gas_torque",
           "map_weights", "at_speed", "map_speed_range"]

DEG = np.pi / 180


def _extended(a, p, period: float):
    """Breakpoints extended by one period's wrap-around on both sides (``p`` may hold
    expressions)."""
    a = [float(x) for x in a]
    p = list(p)
    if len(a) > 1 and a[0] == 0.0 and a[-1] == period:     # both ends given: one point
        a, p = a[:-1], p[:-1]
    return np.r_[a[-1] - period, a, a[0] + period], [p[-1], *p, p[0]]


def periodic_breakpoints(gas: GasPressure) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints ``(angles_deg, pressures_Pa)`` of the table (a single table: see
    :func:`at_speed` for a map) extended by one period's wrap-around on both sides, so that
    linear interpolation on them is the periodic interpolation of the table on
    ``[0, period]``."""
    a, p = _extended(gas.crank_angle_deg, gas.pressure_Pa, float(gas.period_deg))
    return a, np.asarray(p, dtype=float)


def _union(gas: GasPressure) -> tuple[np.ndarray, np.ndarray]:
    """The map's tables on the union of their angles: ``(angles (n,), P (tables, n))``."""
    P = float(gas.period_deg)
    angles = np.unique(np.concatenate([np.asarray(t.crank_angle_deg, float) for t in gas.map]))
    rows = []
    for t in gas.map:
        a, p = _extended(t.crank_angle_deg, t.pressure_Pa, P)
        rows.append(np.interp(angles, a, np.asarray(p, dtype=float)))
    return angles, np.array(rows)


def _hats(speeds, f) -> list:
    """Weights of linear interpolation in ``f`` between the knots ``speeds`` (ascending),
    held at the end knots; ``f`` a number or an SX expression."""
    n = len(speeds)
    if n == 1:
        return [1.0]
    fc = ca.fmin(ca.fmax(f, speeds[0]), speeds[-1])
    out = []
    for j in range(n):
        up = 1.0 if j == 0 else (fc - speeds[j - 1]) / (speeds[j] - speeds[j - 1])
        down = 1.0 if j == n - 1 else (speeds[j + 1] - fc) / (speeds[j + 1] - speeds[j])
        out.append(ca.fmax(0.0, ca.fmin(up, down)))
    return out


def map_weights(gas: GasPressure, speed_hz) -> list:
    """``w_j``, one per table of ``gas.map``, at ``speed_hz`` (a number or an SX
    expression) and ``gas.load`` (module docstring)."""
    loads = sorted({t.load for t in gas.map})
    L = gas.load
    lo = max((x for x in loads if x <= L), default=loads[0])
    hi = min((x for x in loads if x >= L), default=loads[-1])
    beta = 0.0 if hi == lo else (L - lo) / (hi - lo)
    w = [0.0] * len(gas.map)
    for share, load in ((1.0 - beta, lo), (beta, hi)):
        if share == 0.0:
            continue
        group = sorted((t.speed_hz, j) for j, t in enumerate(gas.map) if t.load == load)
        for (_, j), h in zip(group, _hats([x for x, _ in group], speed_hz), strict=True):
            w[j] = w[j] + share * h
    return w


def at_speed(gas: GasPressure, speed_hz: float) -> GasPressure:
    """The single table of ``gas`` at ``speed_hz`` (numeric): ``gas`` itself without a
    map, else the map read there (module docstring)."""
    if not gas.map:
        return gas
    angles, P = _union(gas)
    w = np.array([float(x) for x in map_weights(gas, float(speed_hz))])
    return GasPressure(gas.bore, tuple(angles.tolist()), tuple((w @ P).tolist()),
                       gas.period_deg)


def map_speed_range(gas: GasPressure) -> tuple[float, float] | None:
    """Lowest and highest speed of the map's tables, Hz (None without a map)."""
    if not gas.map:
        return None
    speeds = [t.speed_hz for t in gas.map]
    return float(min(speeds)), float(max(speeds))


def pressure_expr(theta_deg, gas: GasPressure, speed_hz=None):
    """Pressure (Pa) at ``theta_deg`` after firing TDC: exact periodic linear
    interpolation, as an SX expression (a sum of ``if_else`` segments); a map is read at
    ``speed_hz`` (an SX expression: the speed parameter)."""
    P = float(gas.period_deg)
    if gas.map:
        angles, table = _union(gas)
        w = map_weights(gas, speed_hz)
        values = [sum(w[j] * float(table[j, k]) for j in range(len(w)) if not
                      (isinstance(w[j], float) and w[j] == 0.0)) for k in range(angles.size)]
        a, p = _extended(angles, values, P)
    else:
        a, p = periodic_breakpoints(gas)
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
        torque += pressure_expr(theta, cyl.gas, plant.speed_hz) * cyl.gas.area() * dx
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
    numeric; a pressure map is read at its speed.
    """
    nodes, weights = np.polynomial.legendre.leggauss(6)
    total = 0.0
    g = ca.SX.sym("gamma")
    for cyl in plant.engine.cylinders:
        if cyl.gas is None:
            continue
        gas = at_speed(cyl.gas, float(plant.speed_hz))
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
