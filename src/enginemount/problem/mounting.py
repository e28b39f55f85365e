"""The mounts of a problem file, from specs to plant descriptions, and the problem-level
load cases with the operating point (``docs/mounts.md``).

A mount that writes only ``position``, ``stiffness`` and ``damping`` is the paper's
linear mount (:class:`~enginemount.plant.engine.Mount`, or the
:class:`~enginemount.plant.engine.SymmetricMounts` block), exactly as before. A mount
with a ``loss_factor``, ``dynamic`` tables or a ``curve`` is an
:class:`~enginemount.plant.elastomer.ElastomerMount`; a ``symmetric`` block with any of
them becomes four such mounts (parameters ``mounts[0..3].*``, in the order of
:meth:`~enginemount.plant.engine.SymmetricMounts.expand`).
"""

from __future__ import annotations

from enginemount.errors import ProblemError
from enginemount.plant.curves import DynamicTable, MountCurve
from enginemount.plant.elastomer import ElastomerMount, LossFactor3
from enginemount.plant.engine import Damping3, Mount, Stiffness3, SymmetricMounts, Vector3
from enginemount.problem.messages import validate
from enginemount.problem.mount_rules import (
    check_design_bounds,
    check_design_parameter,
    is_extended,
    is_hysteretic,
)
from enginemount.problem.schema import MountSpec, SymmetricMountsSpec

__all__ = ["plant_mounts", "is_hysteretic", "load_case_specs", "operating_point_name",
           "check_design_parameter", "check_design_bounds", "travel_limits"]

AXES = "xyz"


def _stiffness(spec, where: str) -> tuple[float, float, float]:
    """Per-axis stiffness, N/m; an axis with a curve takes the curve's tangent at 0 (the
    operating point replaces it before any analysis)."""
    curves = [getattr(spec.curve, a) if spec.curve is not None else None for a in AXES]
    given = spec.stiffness
    if given is None and not any(curves):
        raise ProblemError(f"{where}.stiffness", "missing required key")
    out = []
    for a, c in zip(AXES, curves, strict=True):
        k = getattr(given, a) if given is not None else None
        if c is not None and k is not None:
            raise ProblemError(f"{where}.curve.{a}", f"give either curve.{a} or stiffness.{a}, "
                                                     f"not both (the curve's tangent at the "
                                                     f"operating point is the stiffness)")
        if c is None and k is None:
            raise ProblemError(f"{where}.stiffness.{a}", f"missing required key (or give "
                                                         f"curve.{a})")
        out.append(float(MountCurve(tuple(c.deflection), tuple(c.force)).tangent(0.0))
                   if c is not None else float(k))
    return tuple(out)


def _tables(value) -> tuple:
    if value is None:
        return (None, None, None)
    if isinstance(value, list):
        return (tuple(value),) * 3
    return tuple(None if getattr(value, a) is None else tuple(getattr(value, a)) for a in AXES)


def _dynamic(spec, where: str):
    d = spec.dynamic
    if d is None:
        return None
    if d.stiffness is None and d.loss_factor is None:
        raise ProblemError(f"{where}.dynamic", "give a stiffness or a loss_factor table (or "
                                               "both) beside frequency_hz")
    loss = _tables(d.loss_factor)
    if spec.loss_factor is not None:
        for a, t in zip(AXES, loss, strict=True):
            if t is not None and getattr(spec.loss_factor, a) != 0:
                raise ProblemError(f"{where}.loss_factor.{a}", "the axis has a loss-factor "
                                                               "table in dynamic.loss_factor; "
                                                               "give one or the other")
    return DynamicTable(tuple(d.frequency_hz), _tables(d.stiffness), loss)


def _elastomer(spec, position: Vector3, where: str) -> ElastomerMount:
    lf = spec.loss_factor
    curves = tuple(None if spec.curve is None or getattr(spec.curve, a) is None
                   else MountCurve(tuple(getattr(spec.curve, a).deflection),
                                   tuple(getattr(spec.curve, a).force)) for a in AXES)
    return ElastomerMount(position, Stiffness3(*_stiffness(spec, where)),
                          Damping3(spec.damping.x, spec.damping.y, spec.damping.z),
                          LossFactor3(*(0.0, 0.0, 0.0) if lf is None else (lf.x, lf.y, lf.z)),
                          _dynamic(spec, where), curves)


def plant_mounts(mounts):
    """The plant's mounts of a validated ``mounts`` entry (the symmetric block or a list
    of mount specs)."""
    if isinstance(mounts, SymmetricMountsSpec):
        s = mounts.symmetric
        if not is_extended(s):
            k = _stiffness(s, "mounts.symmetric")
            return SymmetricMounts(s.half_length, s.half_width, s.height, Stiffness3(*k),
                                   Damping3(s.damping.x, s.damping.y, s.damping.z))
        block = SymmetricMounts(s.half_length, s.half_width, s.height, Stiffness3(1, 1, 1),
                                Damping3(0, 0, 0))
        return tuple(_elastomer(s, m.position, "mounts.symmetric") for m in block.expand())
    out = []
    for i, x in enumerate(mounts):
        where = f"mounts[{i}]"
        if is_extended(x):
            out.append(_elastomer(x, Vector3(*x.position), where))
        else:
            out.append(Mount(Vector3(*x.position), Stiffness3(*_stiffness(x, where)),
                             Damping3(x.damping.x, x.damping.y, x.damping.z)))
    return tuple(out)


def load_case_specs(data: dict, spec_model, engine=None, analysis=None) -> tuple:
    """The problem-level ``load_cases`` (validated, names unique). With the ``engine``
    spec, every load case of the problem and of the ``analysis`` spec that asks for
    ``drive_torque_Nm: mean_gas`` is checked to have gas forces to take it from."""
    raw = data.get("load_cases", [])
    if not isinstance(raw, list):
        raise ProblemError("load_cases", f"must be a list, got {type(raw).__name__}")
    cases = tuple(validate(spec_model, c, f"load_cases[{i}]") for i, c in enumerate(raw))
    names = [c.name for c in cases]
    for i, name in enumerate(names):
        if name in names[:i]:
            raise ProblemError(f"load_cases[{i}].name", f"{name!r} is given twice")
    if engine is not None:
        own = getattr(analysis, "load_cases", None) or ()
        _check_mean_gas(engine, [(f"load_cases[{i}]", c) for i, c in enumerate(cases)]
                        + [(f"analysis.load_cases[{i}]", c) for i, c in enumerate(own)])
    return cases


def _check_mean_gas(engine, cases) -> None:
    """``drive_torque_Nm: mean_gas`` needs an engine with gas forces."""
    if engine.gas is not None or any(c.gas is not None for c in engine.cylinders):
        return
    for where, c in cases:
        if c.drive_torque_Nm == "mean_gas":
            raise ProblemError(f"{where}.drive_torque_Nm",
                               "mean_gas is the mean torque of the gas forces, and the engine "
                               "has none (give engine.gas, or the torque in N m)")


def operating_point_name(data: dict, cases: tuple) -> str | None:
    """``operating_point``: the name of a problem-level load case, or None (gravity)."""
    name = data.get("operating_point")
    if name is None:
        return None
    names = [c.name for c in cases]
    if not isinstance(name, str):
        raise ProblemError("operating_point", f"must be the name of a load case, got {name!r}")
    if name not in names:
        known = ", ".join(repr(n) for n in names) if names else "none (add load_cases:)"
        raise ProblemError("operating_point", f"unknown load case {name!r}; the problem's "
                                              f"load_cases are {known}")
    return name



def travel_limits(source) -> tuple:
    """Per mount of the plant (a ``symmetric`` block's four alike), its travel limits:
    ``((lower, upper) or None)`` per axis in m, or None for a mount without ``travel``;
    ``()`` when no mount has one. ``source`` is the problem's raw mapping (validated)."""
    from enginemount.problem.units import to_si

    raw = to_si(source).get("mounts") if isinstance(source, dict) else None
    if isinstance(raw, dict):
        spec = validate(SymmetricMountsSpec, raw, "mounts").symmetric
        out = (None if spec.travel is None else spec.travel.limits(),) * 4
    elif isinstance(raw, list):
        out = tuple(None if (t := validate(MountSpec, m, f"mounts[{i}]").travel) is None
                    else t.limits() for i, m in enumerate(raw))
    else:
        return ()
    return out if any(t is not None for t in out) else ()
