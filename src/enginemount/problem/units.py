"""Units at the edges: ``"VALUE UNIT"`` strings in a problem file become SI numbers.

Any quantity may be written as a number in its key's SI unit, or as a string such as
``"1800 rpm"``, ``"150 N/mm"``, ``"12 mm"``, ``"1.2 t"``, ``"3 kg cm^2"`` or, for an angle
key (``*_deg``), ``"0.5 rad"``. Strings are parsed by pint (imported only when a file has
one). Inside, everything is SI, and outputs keep their unit suffixes.

Speeds count revolutions per second: ``"1800 rpm"`` is 30 Hz. pint counts a revolution
as 2 pi radians and so converts 1 rpm to 0.105 Hz; a speed whose unit involves an angle
(rpm, rps, revolution, turn, rad/s, deg/s) is therefore converted to revolutions per
second, and one without (Hz, 1/min) to Hz.

The expected dimension comes from the key (:data:`UNITS`); a parameter named as a value
(``analysis.design[i].parameter``, ``series[i].set``, chart axes) takes the unit of the
parameter's own key. A string of the wrong dimension is a :class:`ProblemError` naming
the key, the expected dimension and the given unit.
"""

from __future__ import annotations

import copy
import difflib
import math
import re

from enginemount.errors import ProblemError
from enginemount.quantities import ANGLE_WORDS as _ANGLE_WORDS
from enginemount.quantities import UNITS, QuantityError, convert, unit_of_parameter
from enginemount.quantities import registry as _registry

__all__ = ["UNITS", "to_si", "unit_of_parameter", "unit_text", "parse_quantity"]


def parse_quantity(text: str, unit: str, what: str, path: str) -> float:
    """The number of SI ``unit`` that ``text`` (``"VALUE UNIT"``) means, at key ``path``
    (:func:`enginemount.quantities.convert`, with the key named)."""
    try:
        return convert(text, unit, what)
    except QuantityError as exc:
        raise ProblemError(path, str(exc)) from None


def unit_text(unit: tuple[str, str] | None) -> str:
    """A :data:`UNITS` entry (or None) as written in messages: ``N/m``, ``dimensionless``."""
    return "dimensionless" if unit is None else unit[0].replace(" ", "")


def _convert(node, unit, path: str):
    if isinstance(node, str):
        return parse_quantity(node, *unit, path)
    if isinstance(node, list):
        return [_convert(v, unit, f"{path}[{i}]") for i, v in enumerate(node)]
    if isinstance(node, dict):
        return {k: _convert(v, unit, f"{path}.{k}") for k, v in node.items()}
    return node


def _walk(node, path: str):
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            sub = f"{path}.{k}" if path else str(k)
            key_unit = UNITS.get(k) if isinstance(k, str) else None
            if _is_mean_gas(k, v):
                out[k] = v          # a word, not a quantity (analysis.LoadCaseSpec)
            elif k == "drive_torque_Nm" and isinstance(v, str):
                try:
                    out[k] = _convert(v, key_unit, sub)
                except ProblemError as exc:
                    raise ProblemError(sub, f"{exc.message} (or mean_gas: the mean gas "
                                            f"torque)") from None
            elif key_unit is not None:
                out[k] = _convert(v, key_unit, sub)
            elif k == "acceleration_g" and _has_strings(v):
                raise ProblemError(sub, "is in g, multiples of the standard gravity "
                                        "9.80665 m/s^2, as plain numbers [x, y, z] (a "
                                        "string with a unit is not read here)")
            elif k == "amplitude" and isinstance(v, str):
                kind = node.get("type")
                out[k] = parse_quantity(v, *(("N", "force") if kind == "force"
                                             else ("N * m", "moment")), sub)
            elif k == "relative" and isinstance(v, str):
                out[k] = parse_quantity(v, "dimensionless", "fraction (0.1 or '10 %')", sub)
            elif k in ("lower", "upper", "start", "stop", "absolute") and isinstance(v, str) \
                    and (named := _named_parameter(node.get("parameter"), path)) is not None:
                out[k] = _parameter_value(v, named, sub, f"{path}.parameter")
            elif k == "set" and isinstance(v, dict):
                out[k] = {p: _parameter_value(x, p, f"{sub}.{p}", f"{sub}.{p}")
                          if isinstance(x, str) else x
                          for p, x in v.items()}
            else:
                out[k] = _walk(v, sub)
        return out
    if isinstance(node, list):
        return [_walk(v, f"{path}[{i}]") for i, v in enumerate(node)]
    return node


def _named_parameter(parameter, path: str) -> str | None:
    """The parameter whose unit a bound takes: ``parameter`` itself, or the first of a
    tied list, whose parameters must share one unit (else a :class:`ProblemError`; a
    parameter of no known unit is left to the analysis' check)."""
    if isinstance(parameter, str):
        return parameter
    if not (isinstance(parameter, list) and parameter
            and all(isinstance(q, str) for q in parameter)):
        return None
    units = {q: unit_of_parameter(q) for q in parameter}
    first = parameter[0]
    for q, u in units.items():
        # a name without a unit may be misspelt: the analysis' check names it (or the
        # clash with a dimensionless parameter) once the model is known
        if u is not None and units[first] is not None and u != units[first]:
            raise ProblemError(f"{path}.parameter", f"tied parameters must share one unit: "
                                                    f"{first!r} is {unit_text(units[first])}, "
                                                    f"{q!r} is {unit_text(u)}")
    return first


def _parameter_value(text: str, parameter: str, path: str, name_path: str) -> float:
    """``text`` in the unit of ``parameter`` (named at ``name_path``). A unit given for a
    parameter of no known unit is first taken as a misspelt name, where a key of the
    name is close to a quantity's (``stifness``): that is the mistake to name."""
    unit = unit_of_parameter(parameter)
    if unit is not None:
        return parse_quantity(text, *unit, path)
    try:
        return parse_quantity(text, "dimensionless", "dimensionless number", path)
    except ProblemError:
        if "*" in parameter:
            raise ProblemError(path, f"is read in the unit of the parameters the row names, "
                                     f"but {parameter!r} names no one quantity: name them "
                                     f"so that the pattern ends at a quantity (e.g. "
                                     f"mounts[*].stiffness.*), or give a plain number in "
                                     f"SI, or relative") from None
        for key in (re.sub(r"\[\d+\]$", "", p) for p in parameter.split(".")):
            close = difflib.get_close_matches(key, UNITS, n=1, cutoff=0.8)
            if close and key not in UNITS:
                raise ProblemError(name_path, f"unknown parameter {parameter!r}: {key!r} is "
                                              f"not a key of a quantity; did you mean "
                                              f"{close[0]!r}?") from None
        raise


def to_si(data):
    """A copy of a problem mapping with every ``"VALUE UNIT"`` string in SI; the mapping
    itself when it has no string at a quantity's key (the common case: no copy, no
    pint)."""
    if not _has_strings(data):
        return data
    return _walk(copy.deepcopy(data), "")


def _is_mean_gas(key, value) -> bool:
    """``drive_torque_Nm: mean_gas``, the one word a quantity's key takes."""
    return key == "drive_torque_Nm" and value == "mean_gas"


def _has_strings(node) -> bool:
    if isinstance(node, dict):
        return any(_has_strings(v) for k, v in node.items()
                   if k not in ("name", "description", "label", "kind", "formulation",
                                "parameter", "type", "method", "scheme", "objective",
                                "integrator", "scheduler", "formulations", "distribution",
                                "group", "outputs", "parameters")
                   and not _is_mean_gas(k, v))
    if isinstance(node, list):
        return any(_has_strings(v) for v in node)
    return isinstance(node, str)


# --- Numbers back in the unit the user typed -------------------------------------------

_TYPED = re.compile(r"^\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?\s*(\S.*?)\s*$")


def typed_unit(raw) -> str | None:
    """The unit part of a ``"VALUE UNIT"`` string as the user wrote it (``"-40 rpm"`` ->
    ``"rpm"``), or None for a plain number (which is in its key's SI unit)."""
    if not isinstance(raw, str):
        return None
    m = _TYPED.match(raw)
    return m.group(1) if m else None


def from_si(value: float, si_unit: str, unit: str) -> float:
    """``value`` in ``si_unit`` (a :data:`UNITS` unit) expressed in the user's ``unit``;
    a speed in Hz counts revolutions per second, as :func:`parse_quantity` reads it.
    The same unit back needs no unit registry (pint, and with it scipy, stay unloaded)."""
    if unit.strip() == si_unit:
        return float(value)
    ureg = _registry()
    if si_unit == "Hz" and _ANGLE_WORDS.search(unit):
        return float(ureg.Quantity(value * 2 * math.pi, "rad / s").to(unit).magnitude)
    if si_unit == "deg" and unit == "rad":
        return math.radians(value)
    return float(ureg.Quantity(value, si_unit).to(unit).magnitude)


def shown(value: float, unit: str | None, si_unit: str) -> str:
    """``value`` (in ``si_unit``) as text in the user's ``unit`` where they typed one
    (``"-40 rpm"``), else in the SI unit (``"-0.666667 Hz"``); 6 significant digits."""
    if unit is not None:
        try:
            return f"{from_si(value, si_unit, unit):.6g} {unit}"
        except Exception:   # pint raises many types; the SI text is still right
            pass
    text = si_unit.replace(" ", "")
    return f"{value:.6g}" + ("" if text in ("", "1", "dimensionless") else f" {text}")


def raw_at(source, path: str):
    """The value the user wrote at key path ``path`` (``analysis.speeds_hz.step``,
    ``mounts[0].stiffness.z``) of the raw mapping ``source``, or None."""
    node = source
    for part in re.findall(r"[^.\[\]]+|\[\d+\]", path):
        if part.startswith("["):
            i = int(part[1:-1])
            if not isinstance(node, list) or i >= len(node):
                return None
            node = node[i]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return None
    return node


def shown_at(source, path: str, value: float, si_unit: str) -> str:
    """``value`` (SI) in the unit the user typed at ``path`` of ``source``
    (:func:`shown`)."""
    return shown(value, typed_unit(raw_at(source, path)), si_unit)


_SPEED_KEYS = ("speed_hz", "speeds_hz")


def speed_unit(source) -> str | None:
    """The unit the user typed for the analysis' speeds (``speed_hz``, ``speeds_hz``, a
    chart axis over ``speed_hz``), or None when they are plain numbers in Hz."""
    spec = source.get("analysis") if isinstance(source, dict) else None
    if not isinstance(spec, dict):
        return None
    found = [spec.get(k) for k in _SPEED_KEYS]
    found += [spec[a] for a in ("x", "y")
              if isinstance(spec.get(a), dict) and spec[a].get("parameter") == "speed_hz"]
    for node in found:
        for raw in _leaves(node):
            unit = typed_unit(raw)
            if unit is not None:
                return unit
    return None


def _leaves(node):
    if isinstance(node, dict):
        for v in node.values():
            yield from _leaves(v)
    elif isinstance(node, list):
        for v in node:
            yield from _leaves(v)
    else:
        yield node
