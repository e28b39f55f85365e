"""Plausibility of the cylinder pressure tables (``engine.gas``, ``cylinders[i].gas``):
inputs that run but are probably a slip. Each is warned with its figure; the run goes
on (:mod:`enginemount.preparation.plausibility` collects the warnings).

- **Peak pressure** outside [:data:`MIN_PEAK_PA`, :data:`MAX_PEAK_PA`] (5 to 350 bar: a
  cylinder compresses its charge to more than 5 bar even motored, and no engine fires
  above 350 bar). A peak that would be plausible times 1e5 is named as bar typed as Pa,
  times 1e3 as kPa typed as Pa, divided by 1e3 as a table 1000 times too high.
- **IMEP against the displacement**: the indicated mean effective pressure
  ``IMEP = W / V_d`` with ``W = 2 pi r T_mean`` the gas work per cycle (``T_mean`` the
  mean gas torque, ``r`` the revolutions per cycle: ``W = sum_i oint p dV``) and ``V_d`` the
  swept volume of the cylinders with gas (``pi bore^2 / 4`` times the stroke
  ``2 crank_radius``). Above :data:`MAX_IMEP_PA` (40 bar, beyond any engine) or below
  :data:`MIN_IMEP_PA` (-2 bar: more negative work than a motored engine's pumping and
  compression losses, which points at a wrong firing TDC).
- **Resolution near firing TDC**: the largest step between the table's angles that
  reaches into [-30, +60] deg of firing TDC, where the pressure peaks; above
  :data:`MAX_TDC_STEP_DEG` the linear interpolant cuts the peak and shifts the mean
  torque and the orders (a 10-point table lowered a mean torque by 21 %).
"""

from __future__ import annotations

import numpy as np

from enginemount.models.gas import has_gas, map_speed_range, mean_gas_torque, periodic_breakpoints
from enginemount.plant.engine import GasPressure
from enginemount.problem.units import shown, speed_unit

__all__ = ["gas_table_warnings", "imep", "tdc_step_deg", "MIN_PEAK_PA", "MAX_PEAK_PA",
           "MAX_IMEP_PA", "MIN_IMEP_PA", "MAX_TDC_STEP_DEG", "TDC_WINDOW_DEG"]

#: Peak cylinder pressure above the crankcase, Pa: outside this range, a slip.
MIN_PEAK_PA = 5e5
MAX_PEAK_PA = 3.5e7
#: IMEP, Pa: above the most any engine gives, or below a motored engine's losses.
MAX_IMEP_PA = 4e6
MIN_IMEP_PA = -2e5
#: The window around firing TDC (deg after it) where the table must be fine, and the
#: largest step allowed there (deg).
TDC_WINDOW_DEG = (-30.0, 60.0)
MAX_TDC_STEP_DEG = 5.0


def _tables(problem, plant) -> dict:
    """Key path -> (the table, the cylinders using it)."""
    out: dict = {}
    raw = problem.source.get("engine", {}).get("cylinders", [])
    for i, cyl in enumerate(plant.engine.cylinders):
        if cyl.gas is None:
            continue
        own = i < len(raw) and isinstance(raw[i], dict) and "gas" in raw[i]
        key = f"engine.cylinders[{i}].gas" if own else "engine.gas"
        out.setdefault(key, (cyl.gas, []))[1].append(cyl)
    return out


def imep(plant) -> tuple[float, float, float]:
    """``(IMEP in Pa, swept volume in m^3, mean gas torque in N m)`` of the cylinders
    with gas (module docstring)."""
    cyls = [c for c in plant.engine.cylinders if c.gas is not None]
    volume = sum(float(c.gas.area()) * 2 * float(c.crank_radius) for c in cyls)
    torque = mean_gas_torque(plant)
    revolutions = float(cyls[0].gas.period_deg) / 360.0
    return 2 * np.pi * revolutions * torque / volume, volume, torque


def tdc_step_deg(gas) -> float:
    """The largest step (deg) between the table's angles, periodic, among the segments
    that reach into :data:`TDC_WINDOW_DEG` of firing TDC."""
    a, _ = periodic_breakpoints(gas)
    P = float(gas.period_deg)
    lo, hi = TDC_WINDOW_DEG
    steps = []
    for shift in (0.0, P):      # the window's part before TDC is at the end of the cycle
        for x0, x1 in zip(a[:-1], a[1:], strict=True):
            if x1 > lo + shift and x0 < hi + shift:
                steps.append(x1 - x0)
    return max(steps, default=0.0)


def _peak(key: str, peak: float) -> str | None:
    bar = f"{peak / 1e5:.4g} bar"
    head = f"{key} peaks at {peak:.4g} Pa ({bar})"
    for factor, guess in ((1e5, "bar typed as Pa"), (1e3, "kPa typed as Pa")):
        if MIN_PEAK_PA <= peak * factor <= MAX_PEAK_PA:
            return (f"{head}, below any firing or motored cylinder's {MIN_PEAK_PA / 1e5:g} "
                    f"bar: {guess}? (pressure_Pa takes Pa: {peak:.4g} {guess.split()[0]} "
                    f"is {peak * factor:.4g} Pa)")
    if peak < MIN_PEAK_PA:
        return (f"{head}, below any firing or motored cylinder's {MIN_PEAK_PA / 1e5:g} bar: "
                f"is the table in Pa above the crankcase?")
    if peak > MAX_PEAK_PA:
        guess = (f" 1000 times too high? ({peak / 1e8:.4g} bar if so)"
                 if MIN_PEAK_PA <= peak / 1e3 <= MAX_PEAK_PA else " is the table in Pa?")
        return f"{head}, above the {MAX_PEAK_PA / 1e5:g} bar of any engine:{guess}"
    return None


def _each_table(key: str, gas) -> list:
    """``(key path, single table)`` of a table, or of every table of a map."""
    if not gas.map:
        return [(f"{key}.pressure", gas)]
    return [(f"{key}.map[{j}]", GasPressure(gas.bore, t.crank_angle_deg, t.pressure_Pa,
                                            gas.period_deg)) for j, t in enumerate(gas.map)]


def _map_range(problem, key: str, gas, speeds) -> str | None:
    """A warning when the analysis runs at speeds outside the map's tables."""
    span = map_speed_range(gas)
    if span is None or not speeds:
        return None
    unit = speed_unit(problem.source)
    lo, hi = min(speeds), max(speeds)
    out = [f"down to {shown(lo, unit, 'Hz')}, below" if lo < span[0] else None,
           f"up to {shown(hi, unit, 'Hz')}, above" if hi > span[1] else None]
    out = [x for x in out if x]
    if not out:
        return None
    return (f"the analysis runs {' and '.join(out)} the speeds of {key}.map "
            f"({shown(span[0], unit, 'Hz')} to {shown(span[1], unit, 'Hz')}), where the "
            f"map holds its end tables: add tables at those speeds")


def gas_table_warnings(problem, plant, speeds=()) -> list[str]:
    """The warnings of the pressure tables of a numeric ``plant`` (module docstring), and
    of a pressure map read outside its speeds (the analysis' ``speeds``, Hz)."""
    if not has_gas(plant):
        return []
    out = []
    for key, (gas, _) in _tables(problem, plant).items():
        for where, table in _each_table(key, gas):
            w = _peak(where, float(np.max(table.pressure_Pa)))
            if w:
                out.append(w)
            step = tdc_step_deg(table)
            if step > MAX_TDC_STEP_DEG:
                lo, hi = TDC_WINDOW_DEG
                out.append(f"{where} has points up to {step:.3g} deg apart near "
                           f"firing TDC ({lo:g} to {hi:+g} deg), where the pressure peaks: "
                           f"the straight lines between them cut the peak and shift the mean "
                           f"torque and the orders; give points at most "
                           f"{MAX_TDC_STEP_DEG:g} deg apart there")
        w = _map_range(problem, key, gas, speeds)
        if w:
            out.append(w)
    p, volume, torque = imep(plant)
    where = f"over the displacement {1e3 * volume:.4g} l (mean gas torque {torque:.4g} N m)"
    if p > MAX_IMEP_PA:
        out.append(f"the pressure tables give an IMEP of {p / 1e5:.4g} bar {where}: above "
                   f"the {MAX_IMEP_PA / 1e5:g} bar of any engine; is the table in Pa, and "
                   f"the bore and crank radius right?")
    elif p < MIN_IMEP_PA:
        out.append(f"the pressure tables give an IMEP of {p / 1e5:.4g} bar {where}: the gas "
                   f"takes more work than a motored engine loses; is firing_tdc_deg right "
                   f"(the table's 0 deg is firing TDC)?")
    return out
