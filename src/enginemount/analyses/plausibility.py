"""Plausibility warnings: inputs that run but are probably a slip (units, a speed in rpm,
a free-floating engine). The run goes on; each warning is printed and listed under
``warnings`` in ``summary.json``.

The rigid-body frequencies used here are those of the undamped engine on its mounts
with the mass matrix averaged over one revolution and no gyroscopic terms: the
linearisation about q = 0 in the documented Cardan chart.
"""

from __future__ import annotations

import numpy as np

from enginemount.analyses.excited import excited_orders, mean_piston_speed
from enginemount.analyses.gas_checks import gas_table_warnings
from enginemount.analyses.mount_checks import static_mount_warnings
from enginemount.models.averaged import mean_matrices, natural_frequencies
from enginemount.plant.mounts import mount_element
from enginemount.problem.build import Problem
from enginemount.problem.units import shown, speed_unit
from enginemount.response.static import free_dof

__all__ = ["warnings_for", "MAX_SPEED_HZ",
           "MAX_PISTON_SPEED",
           "SAG_RANGE_M", "MIN_MODE_HZ", "MAX_RHO"]

#: Speeds above this (Hz) are probably rpm typed as Hz (when typed as plain numbers).
MAX_SPEED_HZ = 400.0
#: A mean piston speed above this (m/s) is beyond any engine (racing engines reach
#: about 25 m/s): the speed or the crank radius is wrong.
MAX_PISTON_SPEED = 25.0
#: Static deflection under gravity outside this range (m) is probably a units slip.
SAG_RANGE_M = (1e-4, 0.05)
#: A rigid-body mode below this (Hz) means the engine is all but free.
MIN_MODE_HZ = 0.1


#: An optimisation's ``rho_max`` above this is warned of: growth of more than 1e-4 per
#: revolution, 100 times the 1 + 1e-6 that docs/optimisation.md advises for undamped mounts.
MAX_RHO = 1 + 1e-4


def _speeds(problem: Problem) -> list[float]:
    spec = problem.analysis
    if hasattr(spec, "speed_bounds"):
        return spec.speed_bounds()
    if problem.kind == "chart":
        for ax in (spec.x, spec.y):
            if ax.parameter == "speed_hz":
                return [min(ax.start, ax.stop), max(ax.start, ax.stop)]
    speed = getattr(spec, "speed_hz", None)
    return [] if speed is None else [speed]


def _layout(positions: np.ndarray) -> str | None:
    extent = np.ptp(positions, axis=0).max() if len(positions) else 0.0
    if len(positions) < 2 or extent == 0:
        return "all mounts are at one point"
    s = np.linalg.svd(positions - positions.mean(axis=0), compute_uv=False)
    if s[1] <= 1e-9 * s[0]:
        return "all mounts lie on one line"
    return None


def warnings_for(problem: Problem, model, values=None, found: bool = False) -> list[str]:
    """The plausibility warnings of a problem (empty for the SDOF equation), of its own
    parameter values or of ``values``: the start design of an optimisation, or, with
    ``found``, a design the run found (whose sag is then not put down to a units slip)."""
    if problem.sdof is not None:
        return []
    # The mounts' time-domain stand-in (a note of the model) matters where damping does.
    out = [] if problem.kind in ("static", "modes") else list(getattr(model, "notes", ()))
    speeds = _speeds(problem)
    plant = model.parameters.describe(model.values() if values is None else values)
    out += _speed_warnings(problem, speeds, plant) + gas_table_warnings(problem, plant)
    rho = getattr(problem.analysis, "rho_max", None) if problem.kind == "optimize" else None
    if rho is not None and rho > MAX_RHO:
        out.append(f"rho_max = {rho:g} lets a free vibration grow by {100 * (rho - 1):.3g} % "
                   f"per revolution: the optimum may be parametrically unstable (use "
                   f"rho_max < 1 with damped mounts, 1 + 1e-6 for undamped ones)")
    values = model.values() if values is None else values
    mounts = model.parameters.describe(values).mount_list()
    positions = np.array([[float(x) for x in m.position.as_list()] for m in mounts])
    layout = _layout(positions)
    if layout:
        out.append(f"{layout}: the engine is not held against some rotations")
    K_m = np.array(model.functions["K_mounts"](values), dtype=float)
    if free_dof(K_m) is not None:
        out.append("the mount stiffness matrix is singular: the engine floats free in some "
                   "direction (zero stiffness?)")
        return out
    M, K = mean_matrices(model, values)
    f = natural_frequencies(M, K)
    if f.min() < MIN_MODE_HZ:
        out.append(f"the lowest rigid-body mode is at {f.min():.3g} Hz (< {MIN_MODE_HZ} Hz): "
                   f"the engine is all but free on its mounts")
    F_s = np.array(model.functions["F_static"](values), dtype=float).ravel()
    if np.abs(F_s).max() > 0:
        q_s = np.linalg.solve(K_m, F_s)
        sag = np.array([np.linalg.norm(np.asarray(mount_element(m).displacement(q_s),
                                                  dtype=float)) for m in mounts])
        lo, hi = SAG_RANGE_M
        # A units slip is the likely cause in the user's own values, not in a found design.
        soft, stiff = (("a static_limits entry would bound it", "the mounts are all but rigid")
                       if found else ("stiffness in N/mm instead of N/m?",
                                      "stiffness far too high (units?)"))
        if sag.max() > hi:
            out.append(f"static deflection under gravity is {1e3 * sag.max():.3g} mm at a "
                       f"mount (> {1e3 * hi:g} mm): {soft}")
        elif sag.max() < lo:
            out.append(f"static deflection under gravity is {1e3 * sag.max():.3g} mm at most "
                       f"(< {1e3 * lo:g} mm): {stiff}")
    out += static_mount_warnings(problem, model, values)
    if problem.kind in ("response", "compare", "optimize") and speeds:
        out += _isolation(problem, model, values, f.max(), min(speeds), positions)
    return out


def _speed_warnings(problem: Problem, speeds, plant) -> list[str]:
    """A speed that looks like rpm typed as Hz (only where typed as a plain number: a
    speed written with its unit is what it says), and a mean piston speed beyond any
    engine's, with the figures in the unit the user typed."""
    if not speeds:
        return []
    top, unit = max(speeds), speed_unit(problem.source)
    out = []
    if top > MAX_SPEED_HZ and unit is None:
        out.append(f"speed {top:g} Hz is above {MAX_SPEED_HZ:g} Hz ({60 * top:g} rpm): was "
                   f"it meant in rpm? ({top:g} rpm = {top / 60:g} Hz; write '{top:g} rpm' "
                   f"to say so)")
    v = mean_piston_speed(plant, top)
    if v > MAX_PISTON_SPEED:
        stroke = 2 * max(float(c.crank_radius) for c in plant.engine.cylinders)
        out.append(f"mean piston speed {v:.3g} m/s at {shown(top, unit, 'Hz')} (stroke "
                   f"{1e3 * stroke:.4g} mm) is above {MAX_PISTON_SPEED:g} m/s, more than any "
                   f"engine reaches: is the speed or the crank radius right?")
    return out


def _isolation(problem: Problem, model, values, f_top: float, speed: float,
               positions) -> list[str]:
    """The highest rigid-body mode against the lowest excited order at the lowest
    speed: the mounts isolate only above their modes."""
    radius = float(np.linalg.norm(positions, axis=1).max()) if len(positions) else 1.0
    at = model.values({"speed_hz": speed}) if values is None else _at_speed(model, values,
                                                                            speed)
    orders = excited_orders(model, at, problem.revolutions, radius)
    if not orders.size or f_top <= orders[0] * speed:
        return []
    unit = speed_unit(problem.source)
    return [f"the highest rigid-body mode ({f_top:.3g} Hz) is above the lowest excited "
            f"order ({orders[0]:g} at the lowest speed {shown(speed, unit, 'Hz')}: "
            f"{orders[0] * speed:.4g} Hz): no isolation there"]


def _at_speed(model, values, speed: float):
    """``values`` with the speed set to ``speed``."""
    v = np.array(values, dtype=float).copy()
    v[model.parameters.index("speed_hz")] = speed
    return v

