"""Tables with units in their column names, and JSON-ready values: the plain data that
analysis results hand to the writers (no numerics, no plotting)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Table", "unit_suffix", "jsonable"]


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
