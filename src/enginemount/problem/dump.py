"""Parameter values and the problem mapping as the user wrote it: writing values back
(for ``optimized.yaml``), and reading the unit a parameter was typed in
(:func:`parameter_unit`, the one rule by which every kind reports a parameter's value in
the unit the user typed)."""

from __future__ import annotations

import copy
import re

import yaml

from enginemount.problem.units import from_si, typed_unit, unit_of_parameter

__all__ = ["set_parameter", "dump_problem", "typed_like", "raw_parameter", "parameter_unit"]

_AXIS = {"x": 0, "y": 1, "z": 2}
_INERTIA = {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


def _segments(name: str):
    out = []
    for part in name.split("."):
        m = re.fullmatch(r"([A-Za-z_0-9]+)((?:\[\d+\])*)", part)
        out.append(m.group(1))
        out.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return out


def typed_like(old, value: float, si_unit: str | None):
    """``value`` (SI) as the user wrote the entry it replaces: ``"180 N/mm"`` where
    ``old`` was ``"150 N/mm"``, the plain number where ``old`` was a number (12
    significant digits, so that reading it back gives the value to 1e-12)."""
    unit = typed_unit(old)
    if unit is None or si_unit is None:
        return value
    try:
        return f"{from_si(value, si_unit, unit):.12g} {unit}"
    except Exception:   # pint raises many types; the SI number is still right
        return value


def set_parameter(data: dict, name: str, value: float) -> None:
    """Set the entry of the problem mapping that parameter ``name`` comes from, in the
    unit the user typed there (:func:`typed_like`)."""
    unit = unit_of_parameter(name)
    si = None if unit is None else unit[0]
    seg = _segments(name)
    if len(seg) >= 2 and seg[-2] == "inertia" and seg[-1] in _INERTIA:
        d = data
        for s in seg[:-1]:
            d = d[s]
        i, j = _INERTIA[seg[-1]]
        d[i][j] = d[j][i] = typed_like(d[i][j], value, si)
        return
    if len(seg) >= 2 and seg[-2] in ("position", "axis", "axis_offset", "direction", "point") \
            and seg[-1] in _AXIS:
        d = data
        for s in seg[:-1]:
            d = d[s]
        d[_AXIS[seg[-1]]] = typed_like(d[_AXIS[seg[-1]]], value, si)
        return
    d = data
    for s in seg[:-1]:
        if s == "gas" and isinstance(d, dict) and "gas" not in d:
            # engine.cylinders[i].gas.bore of a cylinder using the engine's table: the
            # changed value becomes this cylinder's own table
            d["gas"] = copy.deepcopy(data["engine"]["gas"])
        d = d.setdefault(s, {}) if isinstance(d, dict) else d[s]   # a key left at its default
    d[seg[-1]] = typed_like(d.get(seg[-1]) if isinstance(d, dict) else d[seg[-1]], value, si)


def raw_parameter(data, name: str):
    """The entry of the problem mapping ``data`` (as read) that parameter ``name`` comes
    from, as the user wrote it (``"150 N/mm"``, a number), or None where it was left at
    its default or is not a key of the file (the mounts of a ``symmetric`` block)."""
    seg = _segments(name)
    if len(seg) >= 2 and seg[-2] == "inertia" and seg[-1] in _INERTIA:
        seg = seg[:-1] + list(_INERTIA[seg[-1]])
    elif len(seg) >= 2 and seg[-2] in ("position", "axis", "axis_offset", "direction",
                                       "point") and seg[-1] in _AXIS:
        seg = seg[:-1] + [_AXIS[seg[-1]]]
    d = data
    for s in seg:
        if isinstance(s, int) and isinstance(d, list) and s < len(d):
            d = d[s]
        elif isinstance(s, str) and isinstance(d, dict) and s in d:
            d = d[s]
        else:
            return None
    return d


def parameter_unit(data, name: str) -> tuple[str, float]:
    """The unit parameter ``name`` is reported in, and the factor from SI to it.

    The unit is the one the user typed at the parameter's key of the problem mapping
    ``data`` (as read: ``"150 N/mm"`` gives ``N/mm``), else the parameter's SI unit
    (``N/m``; ``1`` for a dimensionless one), written without spaces. The factor ``c``
    gives ``value_typed = c * value_SI``: every quantity key's unit is a plain multiple
    of its SI unit (no offset), so ``c`` also converts a tolerance's half-width, a
    derivative (``dy/dp_typed = (dy/dp_SI) / c``) or a drawn sample. A unit pint cannot
    read back gives SI (factor 1).

    Examples
    --------
    >>> parameter_unit({"mounts": [{"stiffness": {"z": "150 N/mm"}}]},
    ...                "mounts[0].stiffness.z")
    ('N/mm', 0.001)
    >>> parameter_unit({"mounts": [{"stiffness": {"z": 1.5e5}}]}, "mounts[0].stiffness.z")
    ('N/m', 1.0)
    """
    unit = unit_of_parameter(name)
    si = "1" if unit is None else unit[0]
    typed = typed_unit(raw_parameter(data, name))
    if typed is not None and unit is not None:
        try:
            return typed, from_si(1.0, si, typed)
        except Exception:   # pint raises many types; SI is still right
            pass
    return si.replace(" ", ""), 1.0


def dump_problem(data: dict, header: str = "") -> str:
    """YAML text of a problem mapping (plain floats, keys in order)."""
    clean = copy.deepcopy(data)
    text = yaml.safe_dump(clean, sort_keys=False, default_flow_style=None, width=100)
    return header + text
