"""Quantities with units, read the same way in a problem file and in Python.

The floor under every stage (like :mod:`enginemount.errors`, it imports nothing of ours):
:func:`convert` turns a number, a ``"VALUE UNIT"`` string (parsed by pint, imported only
when a string or quantity comes) or a pint quantity of any registry into a float in the
SI unit asked for. The problem file's reader (:mod:`enginemount.problem.units`) names the
key of a bad value; :func:`value_of` names a Python argument instead.

Speeds count revolutions per second: ``"1800 rpm"`` is 30 Hz. pint counts a revolution
as 2 pi radians and so converts 1 rpm to 0.105 Hz; a speed whose unit involves an angle
(rpm, rps, revolution, turn, rad/s, deg/s) is therefore converted to revolutions per
second, and one without (Hz, 1/min) to Hz.
"""

from __future__ import annotations

import math
import numbers
import re
from functools import cache

__all__ = ["UNITS", "QuantityError", "convert", "value_of", "values_of", "array_of",
           "unit_of_parameter", "is_quantity", "registry", "ANGLE_WORDS"]

#: Leaf key -> (SI unit for pint, what it is). Vector and matrix entries of a key take
#: its unit; ``stiffness``/``damping`` are the parents of ``x``, ``y``, ``z``.
UNITS = {
    "speed_hz": ("Hz", "speed"), "speeds_hz": ("Hz", "speed"),
    "response_speeds_hz": ("Hz", "speed"),
    "frequency_hz": ("Hz", "frequency"),
    "mass": ("kg", "mass"), "piston_mass": ("kg", "mass"), "conrod_mass": ("kg", "mass"),
    "inertia": ("kg * m ** 2", "moment of inertia"),
    "position": ("m", "length"), "axis_offset": ("m", "length"), "offset": ("m", "length"),
    "crank_radius": ("m", "length"), "conrod_length": ("m", "length"),
    "conrod_cg": ("m", "length"), "half_length": ("m", "length"),
    "half_width": ("m", "length"), "height": ("m", "length"),
    "unbalance_radius": ("m", "length"), "point": ("m", "length"),
    "max_static_deflection": ("m", "length"), "radius": ("m", "length"),
    "bore": ("m", "length"),
    "stiffness": ("N / m", "stiffness"), "damping": ("N * s / m", "damping coefficient"),
    "phase_deg": ("deg", "angle"), "bank_deg": ("deg", "angle"),
    "initial_angle_deg": ("deg", "angle"), "firing_tdc_deg": ("deg", "angle"),
    "duration_s": ("s", "time"), "gravity": ("m / s ** 2", "acceleration"),
    "drive_torque_Nm": ("N * m", "torque"), "moment_length": ("m", "length"),
    "max_deflection": ("m", "length"), "min_hz": ("Hz", "frequency"),
    "max_hz": ("Hz", "frequency"),
    "crank_angle_deg": ("deg", "angle"), "pressure_Pa": ("Pa", "pressure"),
    "deflection": ("m", "length"), "force": ("N", "force"),
    "natural_frequencies_hz": ("Hz", "frequency"), "edge_tolerance_hz": ("Hz", "frequency"),
    "travel": ("m", "length"), "axial": ("m", "length"),
}
#: Units whose speeds count angles: converted to revolutions per second.
ANGLE_WORDS = re.compile(r"rpm|rps|rev|turn|rad|deg|°|cycle", re.I)
_ANGLE_WORDS = ANGLE_WORDS


class QuantityError(ValueError):
    """A value that is not a quantity of the expected dimension (the message says why;
    the caller adds the key or argument)."""


def registry():
    """The pint registry of this package (made on first use)."""
    return _registry()


@cache
def _registry():
    import pint  # imported only when a value has a unit (0.2-0.4 s)

    return pint.UnitRegistry()


def is_quantity(value) -> bool:
    """True for a pint quantity (of any registry: duck-typed on ``to`` and ``units``)."""
    return hasattr(value, "to") and hasattr(value, "units") and hasattr(value, "magnitude")


def _example(unit: str) -> str:
    return {"Hz": "1800 rpm", "kg": "1.2 t", "m": "12 mm", "N / m": "150 N/mm",
            "deg": "0.5 rad", "N * m": "150 N m", "s": "20 ms"}.get(
        unit, f"1 {unit.replace(' ', '')}")


def _parse(text: str, unit: str):
    ureg = _registry()
    try:
        q = ureg.Quantity(text.strip())
    except Exception:   # pint raises many types (tokenizer, undefined unit, syntax)
        q = None
    if q is None or not isinstance(q, ureg.Quantity) \
            or not isinstance(q.magnitude, (int, float)):
        raise QuantityError(f"must be a number, or 'VALUE UNIT' such as "
                            f"'{_example(unit)}'; cannot read {text!r}")
    return q


def convert(value, unit: str, what: str) -> float:
    """``value`` (a number, ``"VALUE UNIT"`` or a pint quantity) as a float in ``unit``.

    A plain number is taken to be in ``unit`` already. :class:`QuantityError` for text
    that pint cannot read or a unit of another dimension.

    >>> convert("1800 rpm", "Hz", "speed"), convert("20 ms", "s", "time"), convert(3, "s", "t")
    (30.0, 0.02, 3.0)
    """
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, str):
        q, shown = _parse(value, unit), repr(value)
    elif is_quantity(value):
        q, shown = value, repr(str(value))
    else:
        raise QuantityError(f"must be a number, or 'VALUE UNIT' such as '{_example(unit)}', "
                            f"got {type(value).__name__}")
    try:
        target = q._REGISTRY.Unit(unit)
    except AttributeError:                 # a quantity without its registry attached
        target = _registry().Unit(unit)
    units = str(q.units)
    if unit == "Hz" and q.dimensionality == target.dimensionality \
            and _ANGLE_WORDS.search(units):
        out = q.to_root_units().magnitude / (2 * math.pi)     # rad/s -> rev/s
    elif unit == "deg" and q.dimensionless:
        out = q.to("deg").magnitude
    else:
        if q.dimensionality != target.dimensionality:
            got = "dimensionless" if q.dimensionless else str(q.dimensionality)
            article = "an" if what[0] in "aeiou" else "a"
            raise QuantityError(f"expected {article} {what} ({unit.replace(' ', '')}), "
                                f"got {shown}, which is {got}")
        out = q.to(target).magnitude
    try:
        out = float(out)
    except TypeError:
        raise QuantityError(f"must be one {what}, got {shown}") from None
    if not math.isfinite(out):
        raise QuantityError(f"must be finite, got {shown}")
    return out


def value_of(value, unit: str, what: str, name: str) -> float:
    """:func:`convert` for a Python argument: ValueError naming ```name```."""
    try:
        return convert(value, unit, what)
    except QuantityError as exc:
        raise ValueError(f"`{name}` {exc}") from None


def values_of(values, unit: str, what: str, name: str) -> list[float]:
    """:func:`value_of` of each entry of a sequence (or of one pint quantity holding an
    array); entry ``i`` is named ```name[i]```."""
    if is_quantity(values) and not isinstance(values.magnitude, numbers.Real):
        try:
            return [float(x) for x in values.to(unit).magnitude]
        except Exception:    # pint's DimensionalityError, or a unit it cannot read
            raise ValueError(f"`{name}` expected a {what} ({unit.replace(' ', '')}), got "
                             f"{str(values)!r}") from None
    if isinstance(values, (str, numbers.Real)) or is_quantity(values):
        return [value_of(values, unit, what, name)]
    return [value_of(v, unit, what, f"{name}[{i}]") for i, v in enumerate(values)]


def array_of(values, unit: str, what: str, name: str):
    """``values`` as a float ndarray in ``unit``: plain numbers as they are (no copy of a
    float array), strings and pint quantities converted (:func:`values_of`). A scalar
    stays a 0-d array."""
    import numpy as np  # numpy only where arrays are asked for

    if not is_quantity(values):
        try:
            return np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            pass          # strings or quantities among the entries
    if isinstance(values, str) or (is_quantity(values)
                                   and isinstance(values.magnitude, numbers.Real)):
        return np.asarray(value_of(values, unit, what, name))
    return np.asarray(values_of(values, unit, what, name), dtype=float)


def unit_of_parameter(name: str) -> tuple[str, str] | None:
    """The unit of a parameter named by its path (``mounts[0].stiffness.z``,
    ``engine.crankshaft.inertia.zz``, ``speed_hz``), or None (dimensionless)."""
    parts = [re.sub(r"\[\d+\]$", "", p) for p in name.split(".")]
    for key in reversed(parts):
        if key in UNITS:
            return UNITS[key]
    return None
