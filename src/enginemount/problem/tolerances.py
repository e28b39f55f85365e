"""The problem-level ``tolerances:`` expanded against the plant's parameters: one
:class:`Tolerance` per parameter, each drawing from one random input (its own, or its
group's), checked so that no draw can make a positive quantity zero or negative.

A row names parameters as design variables do, with two wildcards: ``[*]`` for any
index and ``*`` for any one key (``mounts[*].stiffness.*`` is every mount's three
rates). A parameter may be named by one row only, and ``speed_hz`` (the analysis'
grid) by none.

How a row draws, from a standard uniform ``u`` in (0, 1) (its input; the rows of one
``group`` share it, so a batch of mounts is one draw), with ``h`` the tolerance in the
parameter's unit (``relative * |value|`` or ``absolute``):

- ``uniform``: ``value + h (2 u - 1)``, the value +- h;
- ``normal``: ``value + (h / 3) z`` with ``z = Phi^-1(u)``: h is three standard
  deviations;
- ``lognormal``: ``value exp(s z / 3)`` with ``s = log(1 + h / |value|)``: the value is
  the median, ``value (1 + h/|value|)`` and ``value / (1 + h/|value|)`` its 3-sigma
  quantiles; it never changes sign (the value must be > 0).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from enginemount.errors import ProblemError
from enginemount.plant.parameters import flatten
from enginemount.problem.units import shown, shown_at, unit_of_parameter

__all__ = ["Tolerance", "expand_tolerances", "matching", "matching_some", "POSITIVE_KEYS"]

#: Keys of quantities that must stay > 0 (masses, rates, lengths of the crank train,
#: the diagonal of an inertia tensor) or >= 0 (damping) whatever the draw.
POSITIVE_KEYS = ("mass", "piston_mass", "conrod_mass", "stiffness", "crank_radius",
                 "conrod_length", "bore", "xx", "yy", "zz")
_NON_NEGATIVE_KEYS = ("damping", "unbalance_radius", "radius")


@dataclass(frozen=True)
class Tolerance:
    """One parameter's tolerance, SI.

    Attributes
    ----------
    parameter : str
    nominal : float
        The parameter's value in the problem.
    half_width : float
        ``h``: the +- of ``uniform``, 3 sigma of ``normal``, the 3-sigma factor
        ``1 + h / |nominal|`` of ``lognormal`` (module docstring), in the parameter's
        unit.
    distribution : str
    input : str
        The random input it draws from: its group's name, or the parameter's own.
    where : str
        The key of its row (``tolerances[2]``).
    relative : float or None
        The row's ``relative`` (a fraction), None for an ``absolute`` row: a robust
        optimisation scales ``h`` with the design's value (``analysis.robust``).
    """

    parameter: str
    nominal: float
    half_width: float
    distribution: str
    input: str
    where: str
    relative: float | None = None

    def bounds(self) -> tuple[float, float]:
        """The range that holds the draws: +- h (``uniform``), the 3-sigma range
        (``normal``, ``lognormal``)."""
        if self.distribution == "lognormal":
            f = 1 + self.half_width / abs(self.nominal)
            return self.nominal / f, self.nominal * f
        return self.nominal - self.half_width, self.nominal + self.half_width


def _regex(pattern: str) -> re.Pattern:
    out = ""
    for part in re.split(r"(\[\*\]|\*)", pattern):
        out += {"[*]": r"\[\d+\]", "*": r"[^.\[\]]+"}.get(part, re.escape(part))
    return re.compile(out)


def matching(pattern: str, names) -> list[str]:
    """The parameter names ``pattern`` (a name, or one with ``[*]`` and ``*``) matches,
    in the parameters' order."""
    rx = _regex(pattern)
    return [n for n in names if rx.fullmatch(n)]


def matching_some(pattern: str, names, key: str, note: str = "") -> list[str]:
    """:func:`matching`, or a :class:`ProblemError` at ``key`` where ``pattern`` matches
    nothing, naming up to three close names (``note``: what the message adds after
    "matches no parameter")."""
    hits = matching(pattern, names)
    if not hits:
        import difflib  # only for this message

        close = difflib.get_close_matches(pattern, names, n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        raise ProblemError(key, f"{pattern!r} matches no parameter{note}{hint}")
    return hits


def _key(name: str) -> str:
    return name.rsplit(".", 1)[-1]


def _check_sign(t: Tolerance, key: str, amount: str, si: str) -> None:
    """A draw never makes a positive quantity <= 0 (or a damping < 0)."""
    leaf = _key(t.parameter)
    parent = t.parameter.rsplit(".", 2)[-2] if t.parameter.count(".") else ""
    positive = leaf in POSITIVE_KEYS or parent in ("stiffness",) or leaf == "mass"
    non_negative = parent == "damping" or leaf in _NON_NEGATIVE_KEYS
    if t.distribution == "lognormal":
        if not t.nominal > 0:
            raise ProblemError(f"{t.where}.distribution", f"lognormal needs a value > 0; "
                                                          f"{t.parameter} is "
                                                          f"{shown(t.nominal, None, si)}")
        return
    if not (positive or non_negative) or t.nominal <= 0:
        return
    # normal: the value must stay > 0 to six standard deviations (a chance below 1e-9 per
    # draw), so h (3 sigma) below half the value
    reach = t.half_width * (2 if t.distribution == "normal" else 1)
    limit = t.nominal if positive else t.nominal + 1e-300
    if reach >= limit:
        how = "to 6 sigma " if t.distribution == "normal" else ""
        raise ProblemError(key, f"takes {t.parameter} ({shown(t.nominal, None, si)}) to "
                                f"{'0 or below' if positive else 'below 0'} {how}within "
                                f"+-{amount}; use a smaller "
                                f"tolerance or distribution: lognormal")


def _row_parameters(spec, i: int, names, prefix: str = "tolerances") -> list[str]:
    where = f"{prefix}[{i}].parameter"
    found = []
    for j, pattern in enumerate(spec.patterns()):
        key = where if isinstance(spec.parameter, str) else f"{where}[{j}]"
        hits = matching_some(pattern, names, key)
        if "speed_hz" in hits:
            raise ProblemError(key, "speed_hz is the analysis' grid, not a tolerance")
        found += [h for h in hits if h not in found]
    return found


def expand_tolerances(specs, plant, source,
                      prefix: str = "tolerances") -> tuple[Tolerance, ...]:
    """One :class:`Tolerance` per parameter the rows ``specs`` (``ToleranceSpec``) name,
    in the order of the plant's parameters within each row (``prefix``: the key of the
    list, ``analysis.robust.tolerances`` for a robust optimisation's own); a
    :class:`~enginemount.errors.ProblemError` naming the key for a pattern that matches
    nothing, a parameter named twice, an absolute tolerance over parameters of several
    units, or a tolerance that a draw could take through zero."""
    values = {n: float(v) for n, v, _ in flatten(plant)}
    names = list(values)
    seen: dict[str, int] = {}
    groups: dict[str, str] = {}
    out = []
    for i, spec in enumerate(specs):
        params = _row_parameters(spec, i, names, prefix)
        units = {unit_of_parameter(p) for p in params}
        if spec.absolute is not None and len(units) > 1:
            raise ProblemError(f"{prefix}[{i}].absolute", f"is in one unit, but the row "
                                                            f"names parameters of "
                                                            f"{len(units)} units; give "
                                                            f"relative or split the row")
        if spec.group is not None:
            first = groups.setdefault(spec.group, spec.distribution)
            if first != spec.distribution:
                raise ProblemError(f"{prefix}[{i}].group", f"the rows of group "
                                                             f"{spec.group!r} must share one "
                                                             f"distribution ({first})")
        for p in params:
            if p in seen:
                raise ProblemError(f"{prefix}[{i}].parameter", f"{p} is given twice, by "
                                                                 f"{prefix}[{seen[p]}] "
                                                                 f"too")
            seen[p] = i
            unit = unit_of_parameter(p)
            si = "" if unit is None else unit[0]
            nominal = values[p]
            h = spec.absolute if spec.absolute is not None else spec.relative * abs(nominal)
            key = f"{prefix}[{i}].{'absolute' if spec.absolute is not None else 'relative'}"
            t = Tolerance(p, nominal, float(h), spec.distribution, spec.group or p,
                          f"{prefix}[{i}]", spec.relative)
            amount = (shown_at(source, key, h, si) if spec.absolute is not None
                      else f"{100 * spec.relative:g} %")
            _check_sign(t, key, amount, si)
            out.append(t)
    return tuple(out)
