"""A user's family of periodic systems as the execution stage takes a model, and the
checks of what a sweep or a chart of it is given (:mod:`.family`).

A family is a callable of named parameters returning a
:class:`~enginemount.periodic.system.PeriodicSystem` (``lambda a, q: ...``), or a
:class:`PeriodicSystem` whose coefficients depend on a parameter vector (CasADi symbols
left free as ``parameters=``, or callables of ``(t, p)``), its parameters named by
its symbols (:attr:`~enginemount.periodic.system.PeriodicSystem.parameter_names`:
``a`` and ``q`` for ``parameters=ca.vertcat(a, q)``; ``p[0]``, ``p[1]``, ... for a
callable of ``(t, p)``). :class:`FamilyModel` holds either with the values of the
parameters not swept, and gives the system at a full vector of values,
``system(values)``: the one method :func:`~enginemount.execution.points.run_points`
asks of a model.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping

import numpy as np

from enginemount.periodic.system import PeriodicSystem

__all__ = ["FamilyModel", "family_model", "axis_values"]

#: Systems a :class:`FamilyModel` keeps, by value vector, the oldest dropped first: a
#: point's system is built once in this process for its Krein quantities and its period,
#: and reused by the point computed here (``workers=1``, or the parent's lane).
MEMO = 4096


class FamilyModel:
    """A family at full vectors of named values (see the module docstring).

    Parameters
    ----------
    family : callable or PeriodicSystem
    names : tuple of str
        The names of the entries of a value vector, in order.
    base : ndarray
        The value vector (of a system family: every parameter, the swept ones replaced;
        of a callable: the swept ones).
    fixed : dict, optional
        Keyword arguments of a callable family besides the swept ones, passed as given.
    """

    def __init__(self, family, names: tuple, base: np.ndarray, fixed: dict | None = None):
        self.family, self.names, self.base = family, tuple(names), np.asarray(base, float)
        self.fixed = {} if fixed is None else dict(fixed)
        self._memo: dict = {}

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_memo"] = {}
        return state

    def at(self, **values) -> np.ndarray:
        """The base vector with ``values`` (by name) replaced."""
        v = self.base.copy()
        for name, x in values.items():
            v[self.names.index(name)] = x
        return v

    def system(self, values) -> PeriodicSystem:
        """The family's system at the value vector ``values``."""
        key = tuple(float(x) for x in np.asarray(values, dtype=float).reshape(-1))
        got = self._memo.get(key)
        if got is not None:
            return got
        if isinstance(self.family, PeriodicSystem):
            got = self.family.with_parameters(np.array(key))
        else:
            point = dict(zip(self.names, key, strict=True))
            where = ", ".join(f"{k} = {v:g}" for k, v in point.items())
            try:
                got = self.family(**self.fixed, **point)
            except (TypeError, ValueError) as exc:    # the system's own one-line message
                raise type(exc)(f"`family` at {where}: {exc}") from None
            if not isinstance(got, PeriodicSystem):
                raise TypeError(f"`family` must return a PeriodicSystem, got "
                                f"{type(got).__name__} at {where}")
        if len(self._memo) >= MEMO:                 # the oldest first: used soonest after
            self._memo.pop(next(iter(self._memo)))
        self._memo[key] = got
        return got

    def forget(self) -> None:
        """Drop the systems kept (after a run)."""
        self._memo.clear()


def _named(family) -> tuple[tuple, dict, bool]:
    """The parameter names of ``family``, their defaults, and whether any name goes
    (``**kwargs``)."""
    if isinstance(family, PeriodicSystem):
        size = family.parameter_values.size
        if size == 0:
            raise ValueError("`family`: this PeriodicSystem has no parameters (give "
                             "`parameters=` symbols, or coefficients of (t, p))")
        names = tuple(getattr(family, "parameter_names", None)
                      or (f"p[{i}]" for i in range(size)))
        return names, dict(zip(names, family.parameter_values.tolist(), strict=True)), False
    if not callable(family):
        raise TypeError(f"`family` must be a callable of named parameters returning a "
                        f"PeriodicSystem, or a PeriodicSystem with parameters; got "
                        f"{type(family).__name__}")
    try:
        sig = inspect.signature(family)
    except (TypeError, ValueError):
        raise TypeError("`family`: cannot read the parameter names of this callable; "
                        "wrap it in a def with named parameters") from None
    kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    for n, p in sig.parameters.items():
        if p.kind == inspect.Parameter.POSITIONAL_ONLY and p.default is inspect.Parameter.empty:
            raise TypeError(f"`family`: its parameter {n!r} is positional-only; a family "
                            f"takes its parameters by name")
    names = tuple(n for n, p in sig.parameters.items() if p.kind in kinds)
    defaults = {n: p.default for n, p in sig.parameters.items()
                if p.kind in kinds and p.default is not inspect.Parameter.empty}
    open_ = any(p.kind == inspect.Parameter.VAR_KEYWORD for p in sig.parameters.values())
    return names, defaults, open_


def axis_values(values, argument: str, name: str) -> np.ndarray:
    """A swept parameter's values: finite numbers, sorted, repeats dropped."""
    try:
        xs = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise TypeError(f"`{argument}` must be a sequence of numbers (the values of "
                        f"{name!r}), got {type(values).__name__}") from None
    if xs.size == 0:
        raise ValueError(f"`{argument}` is empty: give at least one value of {name!r}")
    if not np.all(np.isfinite(xs)):
        raise ValueError(f"`{argument}` must be finite numbers, got {xs[~np.isfinite(xs)][0]}"
                         f" for {name!r}")
    return np.unique(xs)


def family_model(family, swept: Mapping[str, str], fixed) -> FamilyModel:
    """The :class:`FamilyModel` of ``family`` with the parameters ``swept`` (name ->
    the argument that names it, for the messages) and ``fixed`` (name -> value); a
    ValueError or TypeError naming the argument for a name the family does not have, a
    parameter given twice or one left without a value."""
    names, defaults, open_ = _named(family)
    fixed = {} if fixed is None else fixed
    if not isinstance(fixed, Mapping):
        raise TypeError(f"`fixed` must be a mapping of parameter names to values, got "
                        f"{type(fixed).__name__}")
    known = ", ".join(names) or "none"
    for name, argument in [*swept.items(), *((n, "fixed") for n in fixed)]:
        if not isinstance(name, str):
            raise TypeError(f"`{argument}` must name a parameter by a string, got "
                            f"{type(name).__name__}")
        if name not in names and not open_:
            raise ValueError(f"`{argument}`: {name!r} is not a parameter of the family "
                             f"(its parameters: {known})")
    for name in fixed:
        if name in swept:
            raise ValueError(f"`fixed`: {name!r} is swept (`{swept[name]}`), it cannot also "
                             f"be fixed")
    system = isinstance(family, PeriodicSystem)
    for name in names:
        if name not in swept and name not in fixed and name not in defaults:
            raise ValueError(f"`fixed`: the family's parameter {name!r} has no value: give "
                             f"it in `fixed` or sweep it")
    if not system:
        # a callable gets the values fixed as they were given (an int stays an int, an
        # array an array), its own defaults stay its own
        return FamilyModel(family, tuple(swept), np.zeros(len(swept)), dict(fixed))
    base = []
    for name in names:
        if name in fixed:
            try:
                base.append(float(fixed[name]))
            except (TypeError, ValueError):
                raise TypeError(f"`fixed`: {name!r} must be a number, got "
                                f"{type(fixed[name]).__name__}") from None
        else:
            base.append(float(defaults[name]))
    return FamilyModel(family, names, np.array(base))
