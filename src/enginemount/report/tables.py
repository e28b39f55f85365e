"""Tables with units in their column names, and JSON-ready values: the plain data that
analysis results hand to the writers (no numerics, no plotting)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Table", "unit_suffix", "jsonable", "with_typed_speeds", "SPEED_FACTORS",
           "SPEED_COLUMNS"]

#: Speed units a table, a page or a figure's axis shows a speed in, as revolutions per
#: second (Hz) times a factor: the units a user types speeds in (speeds count
#: revolutions: 1 Hz = 60 rpm = 2 pi rad/s).
SPEED_FACTORS = {"rpm": 60.0, "RPM": 60.0, "rev/min": 60.0, "1/min": 60.0, "Hz": 1.0,
                 "rps": 1.0, "rev/s": 1.0, "rad/s": 2.0 * math.pi, "deg/s": 360.0}

#: The column a table adds for a speed typed in that unit (none where the factor is 1).
SPEED_COLUMNS = {60.0: "speed_rpm", 2.0 * math.pi: "speed_rad_per_s", 360.0: "speed_deg_per_s"}


def unit_suffix(unit: str) -> str:
    """Column-name form of a unit: ``kg*m^2 -> kg_m2``, ``N/m -> N_per_m``, ``1 -> dimless``."""
    if unit in ("1", ""):
        return "dimless"
    s = unit.replace("^", "").replace("*", "_").replace("/", "_per_")
    return "hz" if s == "Hz" else s


@dataclass(frozen=True)
class Table:
    """A CSV table: column names (with units) and rows."""

    columns: tuple
    rows: list


def jsonable(obj):
    """Convert numpy values (and complex numbers as [re, im]) for json."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, complex):
        return [obj.real, obj.imag]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if np.isfinite(v) else str(v)
    return obj


def with_typed_speeds(table: Table, unit: str | None) -> Table:
    """``table`` with its ``speed_hz`` column also in the unit the user typed the speeds
    in (``unit``, a key of :data:`SPEED_FACTORS`), as a last column named by
    :data:`SPEED_COLUMNS` (``speed_rpm``); else ``table`` itself. The Hz column stays
    where it was, and so does every other column: scripts read them by name or place."""
    factor = SPEED_FACTORS.get(unit or "Hz")
    name = SPEED_COLUMNS.get(factor)
    if name is None or "speed_hz" not in table.columns or name in table.columns:
        return table
    k = list(table.columns).index("speed_hz")
    rows = [[*row, _typed(row[k], factor)] for row in table.rows]
    return Table((*table.columns, name), rows)


def _typed(hz, factor: float):
    """A speed in Hz times ``factor``, to 12 significant digits (the Hz values of a grid
    carry 12 decimals: 13.333333333333 Hz is 800 rpm, not 799.99999999998); None for a
    cell that is not a number (a row without a speed)."""
    if isinstance(hz, bool) or not isinstance(hz, (int, float)):
        return None
    return float(f"{hz * factor:.12g}")
