"""Engine parts whose checks need more than one key or the cycle: the gas pressure
tables (``engine.gas``, ``cylinders[i].gas``), the firing TDCs and the rotor unbalances.
Each failure is one :class:`ProblemError` naming the key path. The format is documented
in ``docs/problem-format.md``, the physics in ``docs/forced-response.md``.
"""

from __future__ import annotations

import math

from enginemount.errors import ProblemError
from enginemount.plant.engine import GasPressure, GasTable, Unbalance
from enginemount.problem.schema import CylinderSpec, EngineSpec, GasSpec, RotorSpec

__all__ = ["MIN_PRESSURE_PA", "TDC_TOLERANCE_DEG", "cylinder_tdcs", "cylinder_gas",
           "rotor_unbalance"]

#: Lowest pressure above the crankcase, Pa: a throttled intake stroke may be below the
#: crankcase pressure, but not below a vacuum under an atmospheric crankcase (-1 bar).
MIN_PRESSURE_PA = -1.0e5

#: How far (deg) a firing TDC may be from the cylinder's geometric TDC.
TDC_TOLERANCE_DEG = 1e-6


def cylinder_tdcs(phase_deg: float, bank_deg: float, period_deg: float) -> list[float]:
    """Crank angles (deg, in ``[0, period)``) where the piston is farthest from the crank
    axis: ``gamma + phase + bank = 90 deg`` (mod 360), once or twice per cycle."""
    base = (90.0 - phase_deg - bank_deg) % 360.0
    return [base + 360.0 * k for k in range(round(period_deg / 360.0))]


def _check_pressures(table, where: str, period: float) -> None:
    """A pressure table's angles and pressures (``table``: a PressureSpec or a map
    entry), errors at ``where.crank_angle_deg[k]`` / ``where.pressure_Pa[k]``."""
    a, p = table.crank_angle_deg, table.pressure_Pa
    if len(p) != len(a):
        raise ProblemError(f"{where}.pressure_Pa", f"must have one entry per crank angle "
                                                   f"({len(a)}), got {len(p)}")
    for k, x in enumerate(a):
        if not 0.0 <= x <= period:
            raise ProblemError(f"{where}.crank_angle_deg[{k}]",
                               f"must lie in [0, {period:g}] deg (the cycle), got {x:g}")
        if k and not x > a[k - 1]:
            raise ProblemError(f"{where}.crank_angle_deg[{k}]",
                               f"must be > the previous angle ({a[k - 1]:g} deg): the angles "
                               f"increase strictly, got {x:g}")
    for k, x in enumerate(p):
        if x < MIN_PRESSURE_PA:
            raise ProblemError(f"{where}.pressure_Pa[{k}]",
                               f"must be >= {MIN_PRESSURE_PA:g} Pa (a vacuum under an "
                               f"atmospheric crankcase), got {x:g}")
    if a[0] == 0.0 and a[-1] == period and p[0] != p[-1]:
        raise ProblemError(f"{where}.pressure_Pa[{len(p) - 1}]",
                           f"must equal pressure_Pa[0] ({p[0]:g} Pa): 0 and {period:g} deg are "
                           f"the same point of the cycle, got {p[-1]:g}")


def _check_table(gas: GasSpec, path: str, period: float) -> None:
    if gas.pressure is None and gas.map is None:
        raise ProblemError(f"{path}.pressure", "missing required key (or give map: tables by "
                                               "speed and load)")
    if gas.pressure is not None and gas.map is not None:
        raise ProblemError(f"{path}.map", "give either pressure (one table) or map (tables "
                                          "by speed and load), not both")
    if gas.pressure is not None:
        _check_pressures(gas.pressure, f"{path}.pressure", period)
        if gas.load is not None:
            raise ProblemError(f"{path}.load", "is where a map is read; a single pressure "
                                               "table has no load")
        tables = [gas.pressure]
    else:
        _check_map(gas, path, period)
        tables = gas.map
    if not gas.bore > 0:
        raise ProblemError(f"{path}.bore", f"must be > 0, got {gas.bore:g}")
    top = max(abs(x) for t in tables for x in t.pressure_Pa)
    if not math.isfinite(math.pi / 4 * gas.bore * gas.bore * top):
        raise ProblemError(f"{path}.bore", f"is too large: the gas force p A is not a finite "
                                           f"number, got {gas.bore:g}")


def _check_map(gas: GasSpec, path: str, period: float) -> None:
    """Every table of ``gas.map``, each (speed, load) once, every table with a load or
    none, and ``gas.load`` within the map's loads."""
    given = [t.load is not None for t in gas.map]
    seen = {}
    for j, t in enumerate(gas.map):
        where = f"{path}.map[{j}]"
        _check_pressures(t, where, period)
        if any(given) and not given[j]:
            raise ProblemError(f"{where}.load", "missing required key (the other tables of "
                                                "the map give their load)")
        key = (t.speed_hz, t.load)
        if key in seen:
            raise ProblemError(f"{where}.speed_hz", f"the map has a table at this speed and "
                                                    f"load already (map[{seen[key]}])")
        seen[key] = j
    loads = sorted({t.load for t in gas.map if t.load is not None})
    if gas.load is None:
        if len(loads) > 1:
            raise ProblemError(f"{path}.load", f"missing required key (the load to read the "
                                               f"map at, from {loads[0]:g} to {loads[-1]:g})")
    elif not loads:
        raise ProblemError(f"{path}.load", "the map's tables give no load (give each its "
                                           "load, or leave this key out)")
    elif not loads[0] <= gas.load <= loads[-1]:
        span = f"{loads[0]:g}" if len(loads) == 1 else f"from {loads[0]:g} to {loads[-1]:g}"
        raise ProblemError(f"{path}.load", f"must lie within the map's loads ({span}: the map "
                                           f"is interpolated, not extrapolated), got "
                                           f"{gas.load:g}")


def _map_load(gas: GasSpec) -> float:
    """The load the map is read at: ``gas.load``, or the one load of its tables (0 when
    they give none)."""
    if gas.load is not None:
        return float(gas.load)
    loads = {t.load for t in gas.map if t.load is not None}
    return float(loads.pop()) if loads else 0.0


def cylinder_gas(engine: EngineSpec, i: int, cyl: CylinderSpec, bank_deg: float
                 ) -> tuple[GasPressure | None, float]:
    """The cylinder's pressure table (its own or ``engine.gas``) and firing TDC (deg).

    A two-stroke cycle's table covers 360 deg and its firing TDC defaults to the one TDC;
    a four-stroke cycle's covers 720 deg and needs ``firing_tdc_deg`` (one of two TDCs).
    """
    period = 720.0 if engine.cycle == "four_stroke" else 360.0
    own = cyl.gas is not None
    spec = cyl.gas if own else engine.gas
    path = f"engine.cylinders[{i}].gas" if own else "engine.gas"
    tdcs = cylinder_tdcs(cyl.phase_deg, bank_deg, period)
    key = f"engine.cylinders[{i}].firing_tdc_deg"
    tdc = cyl.firing_tdc_deg
    if tdc is not None:
        v = tdc % period
        if min(min(abs(v - c), period - abs(v - c)) for c in tdcs) > TDC_TOLERANCE_DEG:
            listed = " or ".join(f"{c:g}" for c in tdcs)
            raise ProblemError(key, f"must be a TDC of this cylinder, {listed} deg (mod "
                                    f"{period:g}: piston farthest from the crank axis at "
                                    f"gamma = 90 - phase_deg - bank_deg), got {tdc:g}")
    if spec is None:
        return None, 0.0 if tdc is None else tdc % period
    _check_table(spec, path, period)
    if tdc is None:
        if len(tdcs) > 1:
            listed = " or ".join(f"{c:g}" for c in tdcs)
            raise ProblemError(key, f"missing required key (the crank angle of this "
                                    f"cylinder's firing TDC with gas in a four-stroke cycle: "
                                    f"{listed} deg)")
        tdc = tdcs[0]
    if spec.map is not None:
        gas = GasPressure(spec.bore, (), (), period, tuple(
            GasTable(t.speed_hz, 0.0 if t.load is None else t.load, tuple(t.crank_angle_deg),
                     tuple(t.pressure_Pa)) for t in spec.map), _map_load(spec))
    else:
        gas = GasPressure(spec.bore, tuple(spec.pressure.crank_angle_deg),
                          tuple(spec.pressure.pressure_Pa), period)
    return gas, tdc % period


def rotor_unbalance(rotor: RotorSpec, i: int) -> Unbalance | tuple | None:
    """The rotor's unbalance (a tuple for a list of them); its speed ratio must then be a
    whole number (the unbalance repeats every revolution only then, and the Floquet
    problem's period is one)."""
    ub = rotor.unbalance
    if ub is None:
        return None
    r = rotor.speed_ratio
    if not math.isclose(r, round(r), rel_tol=0, abs_tol=1e-9):
        raise ProblemError(f"engine.rotors[{i}].speed_ratio",
                           f"must be a whole number for a rotor with an unbalance (its "
                           f"mass would repeat only after several revolutions; the Floquet "
                           f"problem's period is one), got {r:g}")
    many = isinstance(ub, list)
    out = []
    for k, u in enumerate(ub if many else [ub]):
        where = f"engine.rotors[{i}].unbalance" + (f"[{k}]" if many else "")
        for key in ("mass", "radius"):
            if getattr(u, key) < 0 or (key == "mass" and u.mass == 0):
                raise ProblemError(f"{where}.{key}",
                                   f"must be {'> 0' if key == 'mass' else '>= 0'}, got "
                                   f"{getattr(u, key):g}")
        out.append(Unbalance(u.mass, u.radius, u.phase_deg, u.axial))
    return tuple(out) if many else out[0]
