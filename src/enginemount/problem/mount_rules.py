"""Rules about mount specs that the analysis specs check against (no plant built, no
numerics imported): which mounts are hysteretic, which parameters may be designed."""

from __future__ import annotations

import re

from enginemount.errors import ProblemError
from enginemount.problem.schema import SymmetricMountsSpec
from enginemount.problem.units import shown_at, unit_of_parameter

__all__ = ["is_hysteretic", "is_extended", "check_design_parameter", "check_design_bounds"]

AXES = "xyz"


def is_hysteretic(spec) -> bool:
    """Whether a mount spec needs the frequency domain (loss factor or dynamic tables)."""
    lf = spec.loss_factor
    return spec.dynamic is not None or (lf is not None and any(getattr(lf, a) for a in AXES))


def is_extended(spec) -> bool:
    """Whether a mount spec has more than rates and dampers: a loss factor, a dynamic
    stiffness table or a force-deflection curve."""
    return spec.loss_factor is not None or spec.dynamic is not None or spec.curve is not None


def check_design_parameter(name: str, mounts, where: str) -> None:
    """A mount parameter the optimiser may vary must be one it can write back into
    ``optimized.yaml`` and that the forced response sees: not the stiffness of an axis
    set by its curve or by a dynamic stiffness table, and not a mount of a ``symmetric``
    block expanded for its elastomer keys."""
    if name.startswith("mounts.symmetric.") and isinstance(mounts, SymmetricMountsSpec) \
            and is_extended(mounts.symmetric):
        raise ProblemError(where, f"unknown parameter {name!r}: this symmetric block has "
                                  "elastomer keys, so it is four mounts, mounts[0] to "
                                  "mounts[3] (+x+y, +x-y, -x+y, -x-y), which cannot be "
                                  "designed separately either; list the mounts "
                                  "(mounts: [...]) to design them")
    m = re.fullmatch(r"mounts\[(\d+)\]\.(\w+)\.([xyz])", name)
    if m is None:
        return
    i, field, axis = int(m.group(1)), m.group(2), m.group(3)
    if isinstance(mounts, SymmetricMountsSpec):
        if not is_extended(mounts.symmetric):
            return
        raise ProblemError(where, "the symmetric block with elastomer keys is four mounts "
                                  "that cannot be written back separately; list the mounts "
                                  "(mounts: [...]) to design one of them")
    if i < len(mounts) and field == "stiffness" and mounts[i].curve is not None \
            and getattr(mounts[i].curve, axis) is not None:
        raise ProblemError(where, f"mounts[{i}].curve.{axis} sets this stiffness (its tangent "
                                  f"at the operating point); it is not a design variable")
    dynamic = None if i >= len(mounts) else mounts[i].dynamic
    table = None if dynamic is None or field not in ("stiffness", "loss_factor") \
        else getattr(dynamic, field)
    if table is not None and (isinstance(table, list) or getattr(table, axis) is not None):
        held = (f"the static stiffness.{axis} only holds the static load" if
                field == "stiffness" else f"loss_factor.{axis} is not used")
        raise ProblemError(where, f"mounts[{i}].dynamic.{field} sets this axis's {field} at "
                                  f"every vibration frequency ({held}), so the forced "
                                  "response would not see the design; it is not a design "
                                  "variable")


def check_design_bounds(d, where: str, source) -> None:
    """``lower < upper`` and ``lower <= start <= upper`` of a design variable ``d`` at
    ``where``, with the numbers in the unit the user typed at each key."""
    first = d.parameter if isinstance(d.parameter, str) else d.parameter[0]
    unit = unit_of_parameter(first) if isinstance(first, str) else None
    si = "" if unit is None else unit[0]

    def typed(key):
        return shown_at(source, f"{where}.{key}", getattr(d, key), si)
    if not d.lower < d.upper:
        raise ProblemError(f"{where}.upper", f"must be > lower ({typed('lower')}), got "
                                             f"{typed('upper')}")
    if not d.lower <= d.start <= d.upper:
        raise ProblemError(f"{where}.start", f"must lie in [{typed('lower')}, "
                                             f"{typed('upper')}], got {typed('start')}")
