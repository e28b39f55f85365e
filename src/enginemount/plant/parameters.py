"""Named parameter vectors built from frozen description dataclasses.

A description (an engine, a mount layout) is a tree of frozen dataclasses whose
leaves are numbers. :func:`flatten` lists the leaves with their key paths and
units; :func:`rebuild` makes the same tree with other leaves, e.g. CasADi symbols,
so a model written once works on numbers and on symbols alike.

Units are declared per field with :func:`quantity`. A field declared with :func:`fixed`
(a mount's test-data table, say) is part of the description but not a parameter: it is
neither listed nor replaced.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from enginemount.errors import ProblemError
from enginemount.quantities import QuantityError, convert, is_quantity, unit_of_parameter

__all__ = ["quantity", "fixed", "flatten", "rebuild", "Parameter", "ParameterVector"]


def quantity(unit: str, doc: str = ""):
    """A dataclass field holding one number with a unit (``"kg"``, ``"m"``, ``"1"``)."""
    return field(metadata={"unit": unit, "doc": doc})


def fixed(default=None):
    """A dataclass field that is data, not a parameter (tables): skipped by
    :func:`flatten` and kept as is by :func:`rebuild`."""
    return field(default=default, metadata={"fixed": True})


def flatten(obj, path: str = "") -> list[tuple[str, object, str]]:
    """List ``(key_path, leaf, unit)`` of a description tree, depth first."""
    out: list[tuple[str, object, str]] = []
    if dataclasses.is_dataclass(obj):
        prefix = getattr(obj, "path_prefix", "")
        base = f"{path}.{prefix}" if prefix and path else (prefix or path)
        for f in dataclasses.fields(obj):
            if f.metadata.get("fixed"):
                continue
            value = getattr(obj, f.name)
            sub = f"{base}.{f.name}" if base else f.name
            if "unit" in f.metadata:
                out.append((sub, value, f.metadata["unit"]))
            else:
                out.extend(flatten(value, sub))
    elif isinstance(obj, tuple):
        for i, item in enumerate(obj):
            out.extend(flatten(item, f"{path}[{i}]"))
    elif obj is None:
        pass
    else:
        raise TypeError(f"{path}: cannot flatten {type(obj).__name__}")
    return out


def rebuild(obj, leaves):
    """Copy of ``obj`` with its leaves taken in order from the iterator ``leaves``."""
    if dataclasses.is_dataclass(obj):
        kwargs = {}
        for f in dataclasses.fields(obj):
            value = getattr(obj, f.name)
            if f.metadata.get("fixed"):
                kwargs[f.name] = value
            else:
                kwargs[f.name] = next(leaves) if "unit" in f.metadata else rebuild(value, leaves)
        return type(obj)(**kwargs)
    if isinstance(obj, tuple):
        return tuple(rebuild(item, leaves) for item in obj)
    return obj


@dataclass(frozen=True)
class Parameter:
    """One named scalar input of a model."""

    name: str
    value: float
    unit: str


class ParameterVector:
    """The ordered named parameters of a description tree, with CasADi symbols.

    Parameters
    ----------
    template : dataclass
        Description tree with numeric leaves.

    Examples
    --------
    >>> from enginemount.plant.engine import Vector3
    >>> pv = ParameterVector(Vector3(1.0, 2.0, 3.0))
    >>> pv.names
    ['x', 'y', 'z']
    >>> pv.values_with({"y": 5.0}).tolist()
    [1.0, 5.0, 3.0]
    """

    def __init__(self, template):
        items = flatten(template)
        self.template = template
        self.parameters = [Parameter(n, float(v), u) for n, v, u in items]
        self.names = [p.name for p in self.parameters]
        self._index = {n: i for i, n in enumerate(self.names)}
        self.values = np.array([p.value for p in self.parameters], dtype=float)
        self.symbols = ca.SX.sym("p", len(self.names))
        self.symbolic = rebuild(template, iter(ca.vertsplit(self.symbols)))

    def __len__(self) -> int:
        return len(self.names)

    def __getstate__(self):
        # SX symbols do not pickle on their own; they are rebuilt (fresh) on load.
        state = self.__dict__.copy()
        state.pop("symbols")
        state.pop("symbolic")
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.symbols = ca.SX.sym("p", len(self.names))
        self.symbolic = rebuild(self.template, iter(ca.vertsplit(self.symbols)))

    def index(self, name: str) -> int:
        """Position of ``name``; :class:`ProblemError` naming the closest keys if unknown."""
        try:
            return self._index[name]
        except KeyError:
            import difflib

            close = difflib.get_close_matches(name, self.names, n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise ProblemError(name, f"unknown parameter{hint}") from None

    def unit(self, name: str) -> str:
        return self.parameters[self.index(name)].unit

    def at(self, values, name: str, value: float) -> np.ndarray:
        """A copy of ``values`` with the parameter ``name`` set to ``value`` (the one
        "copy the values, set the speed" of every analysis)."""
        v = np.asarray(values, dtype=float).copy()
        v[self.index(name)] = float(value)
        return v

    def values_with(self, overrides: dict[str, float] | None = None) -> np.ndarray:
        """Values with some parameters replaced by name: numbers in the parameter's SI
        unit, or, as in a problem file, ``"VALUE UNIT"`` strings and pint quantities
        (``{"speed_hz": "1800 rpm"}``; a wrong unit is a :class:`ProblemError` naming the
        parameter)."""
        v = self.values.copy()
        for name, value in (overrides or {}).items():
            i = self.index(name)
            if isinstance(value, str) or is_quantity(value):
                unit = unit_of_parameter(name) or ("dimensionless", "dimensionless number")
                try:
                    value = convert(value, *unit)
                except QuantityError as exc:
                    raise ProblemError(name, str(exc)) from None
            v[i] = float(value)
        return v

    def describe(self, values) -> object:
        """Description tree with the given numeric values."""
        return rebuild(self.template, iter(float(x) for x in np.asarray(values).reshape(-1)))
