"""Tables with units in their column names, and JSON-ready values: the plain data that
analysis results hand to the writers (no numerics, no plotting)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Table", "unit_suffix", "jsonable", "with_typed_speeds", "SPEED_FACTORS"]

#: Speed units a table or a figure's axis can show besides Hz, as revolutions per second
#: times a factor.
SPEED_FACTORS = {"rpm": 60.0, "RPM": 60.0, "rev/min": 60.0, "1/min": 60.0, "Hz": 1.0}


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
    """``table`` with a ``speed_rpm`` column after its ``speed_hz`` column where the user
    typed the speeds in revolutions per minute (``unit``: a key of
    :data:`SPEED_FACTORS` other than Hz); else ``table`` itself. The Hz column stays:
    scripts read it."""
    factor = SPEED_FACTORS.get(unit or "Hz")
    if factor in (None, 1.0) or "speed_hz" not in table.columns:
        return table
    k = list(table.columns).index("speed_hz") + 1
    rows = [[*row[:k], None if row[k - 1] is None else row[k - 1] * factor, *row[k:]]
            for row in table.rows]
    return Table((*table.columns[:k], "speed_rpm", *table.columns[k:]), rows)
