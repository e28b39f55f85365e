"""From a validated mapping to a :class:`Problem`: the analysis spec, the plant (engine,
mounts, loads at the operating point) and the checks that need more than one key
(``l < l2``, the paper formulation's layout, physical inertias).

Structure and types are checked by the pydantic models of
:mod:`enginemount.problem.schema` and :mod:`enginemount.problem.analysis`; physics by
:mod:`enginemount.plant.checks`. Every failure is one :class:`ProblemError` naming the
key path. The format is documented in ``docs/problem-format.md``.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, replace

import numpy as np
from pydantic import BaseModel

from enginemount.errors import ProblemError
from enginemount.models import FORMULATIONS
from enginemount.plant.checks import check_plant
from enginemount.plant.engine import (
    Crankshaft,
    Cylinder,
    Direction3,
    Engine,
    ForceLoad,
    Frame,
    Inertia,
    MomentLoad,
    Plant,
    Rotor,
    Vector3,
)
from enginemount.problem.analysis import ANALYSIS_KINDS, LoadCaseSpec
from enginemount.problem.excitation import cylinder_gas, rotor_unbalance
from enginemount.problem.limits import LimitsSpec, check_points
from enginemount.problem.messages import in_typed_units
from enginemount.problem.messages import validate as _validate
from enginemount.problem.mounting import (
    check_design_bounds,
    check_design_parameter,
    is_hysteretic,
    load_case_specs,
    operating_point_name,
    plant_mounts,
)
from enginemount.problem.schema import (
    EngineSpec,
    LoadSpec,
    MountSpec,
    SdofSpec,
    SymmetricMountsSpec,
)
from enginemount.problem.units import to_si

__all__ = ["Problem", "parse_problem", "TOP_KEYS"]

FORMULATION_NAMES = tuple(FORMULATIONS)

TOP_KEYS = ("name", "description", "formulation", "engine", "mounts", "sdof", "gravity", "limits",
            "geometric_stiffness", "loads", "analysis", "load_cases", "operating_point")


@dataclass(frozen=True)
class Problem:
    """A validated problem.

    Attributes
    ----------
    name : str
        Result folder name.
    formulation : str
    analysis : pydantic model
        One of :data:`ANALYSIS_KINDS`' specs.
    plant : Plant or None
        Engine, mounts and operating point (``speed_hz`` from the analysis, or 1 Hz
        as a placeholder when the analysis gives the speeds).
    sdof : SdofSpec or None
        Set instead of ``plant`` for the eq 29 system.
    allow_nonphysical : frozenset of str
        Bodies whose inertia may break the triangle inequality.
    description : str
    source : dict
        The raw mapping read, for echoing in results.
    geometric_stiffness : bool
    limits : LimitsSpec
        Work and memory budgets (``limits:``).
    revolutions : int
        Crank revolutions of the engine cycle (``engine.cycle``): 1 for two-stroke, 2 for
        four-stroke. The forced problems' period; the Floquet problem keeps one
        revolution.
    load_cases : tuple of LoadCaseSpec
        The problem-level ``load_cases`` (``kind: static`` solves them unless its
        ``analysis.load_cases`` are given; ``operating_point`` names one).
    operating_point : str or None
        The load case whose equilibrium the mounts are linearised at (None: gravity
        alone).
    """

    name: str
    formulation: str
    analysis: BaseModel
    plant: Plant | None
    sdof: SdofSpec | None
    allow_nonphysical: frozenset
    description: str
    source: dict
    geometric_stiffness: bool = False
    limits: LimitsSpec = LimitsSpec()
    revolutions: int = 1
    load_cases: tuple = ()
    operating_point: str | None = None

    @property
    def kind(self) -> str:
        return self.analysis.kind



def _cylinder_length(engine: EngineSpec, i: int, key: str) -> float:
    value = getattr(engine.cylinders[i], key)
    if value is None:
        value = getattr(engine, key)
    if value is None:
        raise ProblemError(f"engine.{key}", f"missing required key (or give "
                                            f"engine.cylinders[{i}].{key})")
    return value


def _check_cylinder_lengths(engine: EngineSpec) -> None:
    """``l < l2`` with the key path where the offending value was written."""
    for i, c in enumerate(engine.cylinders):
        for key in ("crank_radius", "conrod_length"):
            v = _cylinder_length(engine, i, key)
            if not v > 0:
                where = f"engine.cylinders[{i}].{key}" if getattr(c, key) is not None \
                    else f"engine.{key}"
                raise ProblemError(where, f"must be > 0, got {v:g}")
        l, l2 = _cylinder_length(engine, i, "crank_radius"), _cylinder_length(engine, i,
                                                                            "conrod_length")
        if l >= l2:
            where = (f"engine.cylinders[{i}].crank_radius" if c.crank_radius is not None
                     or c.conrod_length is not None else "engine.crank_radius")
            other = "conrod_length" if where.startswith("engine.cylinders") else \
                "engine.conrod_length"
            raise ProblemError(where, f"must be < {other} (l < l2), got {l:g} m >= {l2:g} m")


def _check_paper_layout(engine: EngineSpec) -> None:
    """The paper's closed forms cover vertical cylinders with lumped con-rods only."""
    for i, c in enumerate(engine.cylinders):
        if c.bank_deg != 0:
            raise ProblemError(f"engine.cylinders[{i}].bank_deg", "formulation paper has vertical "
                                                                  "cylinders only; use "
                                                                  "formulation: consistent")
        if c.conrod_mass != 0:
            raise ProblemError(f"engine.cylinders[{i}].conrod_mass", "formulation paper lumps the "
                               "con-rod into piston_mass and the crankshaft (set 0), or use "
                               "formulation: consistent")
    if engine.rotors:
        raise ProblemError("engine.rotors", "formulation paper has no further rotors; use "
                                            "formulation: consistent")


def _plant(engine: EngineSpec, mounts, speed_hz: float, gravity: float) -> Plant:
    fr, cr = engine.frame, engine.crankshaft
    _check_cylinder_lengths(engine)
    cyls = tuple(Cylinder(c.piston_mass, c.offset, c.phase_deg,
                          _cylinder_length(engine, i, "crank_radius"),
                          _cylinder_length(engine, i, "conrod_length"),
                          c.bank_deg, c.conrod_mass, c.conrod_cg,
                          *cylinder_gas(engine, i, c, c.bank_deg))
                 for i, c in enumerate(engine.cylinders))
    rotors = tuple(Rotor(r.mass, Inertia.from_matrix(r.inertia), Vector3(*r.position),
                         Direction3(*r.axis), r.speed_ratio, r.phase_deg,
                         rotor_unbalance(r, i)) for i, r in enumerate(engine.rotors))
    eng = Engine(
        frame=Frame(fr.mass, Inertia.from_matrix(fr.inertia)),
        crankshaft=Crankshaft(cr.mass, Inertia.from_matrix(cr.inertia), Vector3(*cr.axis_offset),
                              cr.unbalance_radius, cr.initial_angle_deg),
        cylinders=cyls, rotors=rotors)
    return Plant(eng, plant_mounts(mounts), float(speed_hz), float(gravity))


#: Revolutions of the crank in one engine cycle.
REVOLUTIONS = {"two_stroke": 1, "four_stroke": 2}


def _check_order(order: float, cycle: str, where: str) -> None:
    """An engine order must repeat over the cycle: a multiple of 1 per revolution for a
    two-stroke cycle, of 0.5 for a four-stroke one (two revolutions)."""
    per = REVOLUTIONS[cycle]
    if abs(order * per - round(order * per)) > 1e-9 * max(1.0, order):
        step = "a whole number" if per == 1 else "a multiple of 0.5"
        hint = "" if per == 2 else " (half orders need engine.cycle: four_stroke)"
        raise ProblemError(where, f"must be {step} for a {cycle.replace('_', '-')} cycle, "
                                  f"got {order:g}{hint}")


def _require(data: dict, key: str, what: str = "") -> object:
    if key not in data:
        raise ProblemError(key, f"missing required key{what}")
    return data[key]


def parse_problem(data) -> Problem:
    """Validate a mapping read from YAML; return a :class:`Problem` (or raise, typed units)."""
    try:
        return _parse_problem(data)
    except ProblemError as exc:
        raise in_typed_units(exc, data) from None


def _parse_problem(data) -> Problem:
    if not isinstance(data, dict):
        raise ProblemError("", f"a problem file must be a mapping of keys, got "
                               f"{type(data).__name__}")
    source, data = data, to_si(data)
    for key in data:
        if key not in TOP_KEYS:
            close = difflib.get_close_matches(str(key), TOP_KEYS, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ProblemError(str(key), f"unknown key{hint}")
    name = _require(data, "name")
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name):
        raise ProblemError("name", f"must be a folder-safe string (letters, digits, '_', '-', "
                                   f"'.'), got {name!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ProblemError("description", "must be a string")
    formulation = data.get("formulation", "consistent")
    if formulation not in FORMULATION_NAMES:
        raise ProblemError("formulation", f"unknown formulation {formulation!r}; expected one "
                                          f"of {', '.join(FORMULATION_NAMES)}")
    analysis = _require(data, "analysis")
    if not isinstance(analysis, dict):
        raise ProblemError("analysis", f"must be a mapping, got {type(analysis).__name__}")
    if "kind" not in analysis:
        raise ProblemError("analysis.kind", "missing required key")
    kind = analysis["kind"]
    if not isinstance(kind, str) or kind not in ANALYSIS_KINDS:
        raise ProblemError("analysis.kind", f"unknown analysis kind {analysis['kind']!r}; "
                                            f"expected one of {', '.join(ANALYSIS_KINDS)}")
    spec = _validate(ANALYSIS_KINDS[kind], analysis, "analysis")
    if kind in ("sweep", "optimize") or (kind in ("compare", "response")
                                         and spec.speeds_hz is not None):
        try:
            spec.speed_count()
        except ValueError as exc:
            raise ProblemError("analysis.speeds_hz", str(exc).replace("`", "")) from None
    limits = _validate(LimitsSpec, data.get("limits", {}), "limits")
    check_points(spec, len(getattr(spec, "formulations", None) or [formulation]), limits)

    gravity = data.get("gravity", 9.81)
    if isinstance(gravity, bool) or not isinstance(gravity, (int, float)) \
            or not np.isfinite(gravity) or gravity < 0:
        raise ProblemError("gravity", f"must be a finite number >= 0, got {gravity!r}")

    geometric = data.get("geometric_stiffness", False)
    if not isinstance(geometric, bool):
        raise ProblemError("geometric_stiffness", f"must be true or false, got {geometric!r}")
    if geometric and (formulation != "consistent" or "sdof" in data):
        raise ProblemError("geometric_stiffness", "needs formulation: consistent and an engine")

    if "sdof" in data:
        for key in ("engine", "mounts"):
            if key in data:
                raise ProblemError(key, "give either `sdof` or `engine` with `mounts`, not both")
        for key in ("load_cases", "operating_point"):
            if key in data:
                raise ProblemError(key, "static load cases need an engine on mounts (the "
                                        "sdof system has none)")
        sdof = _validate(SdofSpec, data["sdof"] if data["sdof"] is not None else {}, "sdof")
        if kind in ("sweep", "response", "compare", "optimize", "modes", "static"):
            raise ProblemError("analysis.kind", f"analysis {kind!r} needs an engine (the sdof "
                                                f"system has no speed and no forcing)")
        return Problem(name, formulation, spec, None, sdof, frozenset(), description, source,
                       limits=limits)

    engine = _validate(EngineSpec, _require(data, "engine"), "engine")
    raw_mounts = _require(data, "mounts")
    if isinstance(raw_mounts, dict):
        mounts = _validate(SymmetricMountsSpec, raw_mounts, "mounts")
    elif isinstance(raw_mounts, list):
        mounts = [_validate(MountSpec, m, f"mounts[{i}]") for i, m in enumerate(raw_mounts)]
    else:
        raise ProblemError("mounts", "must be {symmetric: {...}} or a list of mounts")
    speed = getattr(spec, "speed_hz", None)
    if kind in ("multipliers", "time_history") and speed is None:
        raise ProblemError("analysis.speed_hz", "missing required key")
    if kind == "response":
        if speed is None and spec.speeds_hz is None:
            raise ProblemError("analysis.speed_hz", "missing required key (or give speeds_hz "
                                                    "for a swept response)")
        if speed is not None and spec.speeds_hz is not None:
            raise ProblemError("analysis.speeds_hz", "give either speed_hz (one speed) or "
                                                     "speeds_hz (a sweep), not both")
        speed = spec.speed_bounds()[0]
    if kind == "modes" and spec.gyroscopic and speed is None:
        raise ProblemError("analysis.speed_hz", "missing required key (gyroscopic modes are "
                                                "at a speed)")
    cases_top = load_case_specs(data, LoadCaseSpec, engine, spec)
    op_name = operating_point_name(data, cases_top)
    if kind == "static" and spec.load_cases is None and not cases_top:
        raise ProblemError("analysis.load_cases", "missing required key (or give load_cases "
                                                  "at the top level)")
    if kind == "static" and spec.load_cases is not None:
        cases = [c.name for c in spec.load_cases]
        for i, case in enumerate(cases):
            if case in cases[:i]:
                raise ProblemError(f"analysis.load_cases[{i}].name",
                                   f"{case!r} is given twice")
    if kind == "optimize":
        count = spec.speed_count()
        if spec.weights is not None and len(spec.weights) != count:
            raise ProblemError("analysis.weights", f"must have one weight per speed "
                                                   f"({count}), got {len(spec.weights)}")
        if spec.steps is not None and len(spec.steps) != count:
            raise ProblemError("analysis.steps", f"must have one step count per speed "
                                                 f"({count}), got {len(spec.steps)}")
        for i, d in enumerate(spec.design):
            check_design_bounds(d, f"analysis.design[{i}]", source)
            for param in [d.parameter] if isinstance(d.parameter, str) else d.parameter:
                if param == "speed_hz":
                    raise ProblemError(f"analysis.design[{i}].parameter",
                                       "speed_hz is the operating grid, not a design variable")
                check_design_parameter(param, mounts, f"analysis.design[{i}].parameter")
        for i, order in enumerate(spec.orders or []):
            _check_order(order, engine.cycle, f"analysis.orders[{i}]")
        speed = spec.speed_bounds()[0]
    if kind == "compare":
        if speed is None and spec.speeds_hz is None:
            raise ProblemError("analysis.speeds_hz", "missing required key (or give speed_hz)")
        speed = spec.speed_bounds()[0]
    raw_loads = data.get("loads", [])
    if not isinstance(raw_loads, list):
        raise ProblemError("loads", f"must be a list, got {type(raw_loads).__name__}")
    loads = []
    for i, raw in enumerate(raw_loads):
        ld = _validate(LoadSpec, raw, f"loads[{i}]")
        _check_order(ld.order, engine.cycle, f"loads[{i}].order")
        if np.linalg.norm(ld.direction) == 0:
            raise ProblemError(f"loads[{i}].direction", "must not be the zero vector")
        if ld.type == "force":
            if ld.point is None:
                raise ProblemError(f"loads[{i}].point", "missing required key (a force needs "
                                                        "its point of application)")
            loads.append(ForceLoad(ld.amplitude, ld.order, ld.phase_deg,
                                   Direction3(*ld.direction), Vector3(*ld.point)))
        else:
            if ld.point is not None:
                raise ProblemError(f"loads[{i}].point", "a moment has no point of application")
            loads.append(MomentLoad(ld.amplitude, ld.order, ld.phase_deg,
                                    Direction3(*ld.direction)))
    if kind == "chart" and speed is None and "speed_hz" not in (spec.x.parameter,
                                                                spec.y.parameter):
        raise ProblemError("analysis.speed_hz", "missing required key (neither chart axis "
                                                "is speed_hz)")
    placeholder = speed if speed is not None else 1.0
    if formulation == "paper":
        _check_paper_layout(engine)
    for i, fname in enumerate(getattr(spec, "formulations", None) or []):
        if fname not in FORMULATION_NAMES:
            raise ProblemError(f"analysis.formulations[{i}]", f"unknown formulation {fname!r}; "
                                                              f"expected one of "
                                                              f"{', '.join(FORMULATION_NAMES)}")
        if fname == "paper":
            _check_paper_layout(engine)
    spec = _response_method(spec, mounts, kind)
    plant = replace(_plant(engine, mounts, placeholder, gravity), loads=tuple(loads))
    allow = frozenset(f"engine.{b}" for b in ("frame", "crankshaft")
                      if getattr(engine, b).allow_nonphysical_inertia)
    check_plant(plant, allow)
    return Problem(name, formulation, spec, plant, None, allow, description, source, geometric,
                   limits, REVOLUTIONS[engine.cycle], cases_top, op_name)


def _response_method(spec, mounts, kind: str):
    """``harmonic_balance`` when a mount has a loss factor or dynamic tables and the
    method is not given; exit 2 when another method is asked for."""
    if kind not in ("response", "compare"):
        return spec
    specs = [mounts.symmetric] if isinstance(mounts, SymmetricMountsSpec) else list(mounts)
    where = ["mounts.symmetric"] if isinstance(mounts, SymmetricMountsSpec) else \
        [f"mounts[{i}]" for i in range(len(specs))]
    hyst = [w for w, m in zip(where, specs, strict=True) if is_hysteretic(m)]
    if not hyst:
        if spec.harmonics is not None and spec.method != "harmonic_balance":
            raise ProblemError("analysis.harmonics", f"is the truncation of method: "
                                                     f"harmonic_balance, not of {spec.method}")
        return spec
    if "method" in spec.model_fields_set and spec.method != "harmonic_balance":
        raise ProblemError("analysis.method", f"{spec.method} cannot represent the "
                                              f"hysteretic mount {hyst[0]} (loss factor or "
                                              f"dynamic tables); use harmonic_balance or "
                                              f"leave method out")
    return spec.model_copy(update={"method": "harmonic_balance"})

