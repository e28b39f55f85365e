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
from enginemount.problem.context import (
    REVOLUTIONS,
    SpecContext,
    check_order,
    check_paper_layout,
)
from enginemount.problem.excitation import cylinder_gas, rotor_unbalance
from enginemount.problem.limits import LimitsSpec, check_points
from enginemount.problem.messages import in_typed_units
from enginemount.problem.messages import validate as _validate
from enginemount.problem.mounting import (
    load_case_specs,
    operating_point_name,
    plant_mounts,
)
from enginemount.problem.powertrain import cylinder_counterweight
from enginemount.problem.schema import (
    EngineSpec,
    LoadSpec,
    MountSpec,
    SdofSpec,
    SymmetricMountsSpec,
)
from enginemount.problem.spec_robust import ToleranceSpec
from enginemount.problem.tolerances import expand_tolerances
from enginemount.problem.units import to_si

__all__ = ["Problem", "parse_problem", "TOP_KEYS"]

FORMULATION_NAMES = tuple(FORMULATIONS)

TOP_KEYS = ("name", "description", "formulation", "engine", "mounts", "sdof", "gravity", "limits",
            "geometric_stiffness", "loads", "analysis", "load_cases", "operating_point",
            "tolerances")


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
    tolerances : tuple of Tolerance
        The problem-level ``tolerances``, one per parameter
        (:mod:`enginemount.problem.tolerances`).
    analysis_name : str or None
        The analysis' name in a study (``analyses[i].name``), None for a file with one
        ``analysis``.
    where : str
        Key path of the analysis in the file: ``analysis``, or ``analyses[i]`` in a
        study (whose ``source`` is then the single-analysis view of that analysis).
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
    tolerances: tuple = ()
    analysis_name: str | None = None
    where: str = "analysis"

    @property
    def kind(self) -> str:
        return self.analysis.kind

    @property
    def view_name(self) -> str:
        """The name of this analysis as a file of its own: ``name``, or
        ``<study>-<analysis>`` for one analysis of a study (its folder's
        ``problem.yaml``)."""
        return self.name if self.analysis_name is None else f"{self.name}-{self.analysis_name}"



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


def _plant(engine: EngineSpec, mounts, speed_hz: float, gravity: float) -> Plant:
    fr, cr = engine.frame, engine.crankshaft
    _check_cylinder_lengths(engine)
    cyls = []
    for i, c in enumerate(engine.cylinders):
        l, l2 = (_cylinder_length(engine, i, k) for k in ("crank_radius", "conrod_length"))
        cyls.append(Cylinder(c.piston_mass, c.offset, c.phase_deg, l, l2, c.bank_deg,
                             c.conrod_mass, c.conrod_cg, *cylinder_gas(engine, i, c, c.bank_deg),
                             cylinder_counterweight(c, i, l, l2)))
    rotors = tuple(Rotor(r.mass, Inertia.from_matrix(r.inertia), Vector3(*r.position),
                         Direction3(*r.axis), r.speed_ratio, r.phase_deg,
                         rotor_unbalance(r, i)) for i, r in enumerate(engine.rotors))
    eng = Engine(
        frame=Frame(fr.mass, Inertia.from_matrix(fr.inertia)),
        crankshaft=Crankshaft(cr.mass, Inertia.from_matrix(cr.inertia), Vector3(*cr.axis_offset),
                              cr.unbalance_radius, cr.initial_angle_deg),
        cylinders=tuple(cyls), rotors=rotors)
    return Plant(eng, plant_mounts(mounts), float(speed_hz), float(gravity))


def _mounts(raw):
    """The mount specs: a ``symmetric`` block or a list."""
    if isinstance(raw, dict):
        return _validate(SymmetricMountsSpec, raw, "mounts")
    if isinstance(raw, list):
        return [_validate(MountSpec, m, f"mounts[{i}]") for i, m in enumerate(raw)]
    raise ProblemError("mounts", "must be {symmetric: {...}} or a list of mounts")


def _loads(data: dict, engine: EngineSpec) -> list:
    """The harmonic loads of ``loads:``."""
    raw_loads = data.get("loads", [])
    if not isinstance(raw_loads, list):
        raise ProblemError("loads", f"must be a list, got {type(raw_loads).__name__}")
    loads = []
    for i, raw in enumerate(raw_loads):
        ld = _validate(LoadSpec, raw, f"loads[{i}]")
        check_order(ld.order, engine.cycle, f"loads[{i}].order")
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
    return loads


def _spec_class(analysis: dict, where: str):
    """The spec class of ``analysis.kind`` (:data:`ANALYSIS_KINDS`)."""
    if "kind" not in analysis:
        raise ProblemError(f"{where}.kind", "missing required key")
    kind = analysis["kind"]
    if not isinstance(kind, str) or kind not in ANALYSIS_KINDS:
        raise ProblemError(f"{where}.kind", f"unknown analysis kind {analysis['kind']!r}; "
                                            f"expected one of {', '.join(ANALYSIS_KINDS)}")
    return ANALYSIS_KINDS[kind]


def _in_context(spec_class, analysis: dict, ctx: SpecContext, limits: LimitsSpec):
    """The spec validated again with the rest of the problem as context (its kind's
    ``check_against``, :mod:`enginemount.problem.context`), and its work against
    ``limits``."""
    spec = _validate(spec_class, analysis, ctx.where, context=ctx)
    check_points(spec, len(getattr(spec, "formulations", None) or [ctx.formulation]), limits,
                 ctx.where)
    return spec


def _tolerance_specs(data: dict) -> tuple:
    """The rows of ``tolerances:`` checked on their own keys (expanded once the plant is
    built, :func:`~enginemount.problem.tolerances.expand_tolerances`)."""
    raw = data.get("tolerances", [])
    if not isinstance(raw, list):
        raise ProblemError("tolerances", f"must be a list of rows, got {type(raw).__name__}")
    return tuple(_validate(ToleranceSpec, r, f"tolerances[{i}]") for i, r in enumerate(raw))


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
    if "analyses" in data:
        raise ProblemError("analyses", "a study (several analyses in one file): read it with "
                                       "enginemount.load_problem or "
                                       "enginemount.problem.study.parse_study")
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
    spec_class = _spec_class(analysis, "analysis")
    spec = _validate(spec_class, analysis, "analysis")      # its own keys first
    limits = _validate(LimitsSpec, data.get("limits", {}), "limits")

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
        for key in ("load_cases", "operating_point", "tolerances"):
            if key in data:
                raise ProblemError(key, "static load cases need an engine on mounts (the "
                                        "sdof system has none)")
        sdof = _validate(SdofSpec, data["sdof"] if data["sdof"] is not None else {}, "sdof")
        spec = _in_context(spec_class, analysis,
                           SpecContext(None, None, (), formulation, source=source), limits)
        return Problem(name, formulation, spec, None, sdof, frozenset(), description, source,
                       limits=limits)

    engine = _validate(EngineSpec, _require(data, "engine"), "engine")
    mounts = _mounts(_require(data, "mounts"))
    cases_top = load_case_specs(data, LoadCaseSpec, engine, spec)
    op_name = operating_point_name(data, cases_top)
    rows = _tolerance_specs(data)
    spec = _in_context(spec_class, analysis,
                       SpecContext(engine, mounts, cases_top, formulation, source=source,
                                   tolerances=rows), limits)
    speed = spec.nominal_speed()
    loads = _loads(data, engine)
    placeholder = speed if speed is not None else 1.0
    if formulation == "paper":
        check_paper_layout(engine)
    plant = replace(_plant(engine, mounts, placeholder, gravity), loads=tuple(loads))
    allow = frozenset(f"engine.{b}" for b in ("frame", "crankshaft")
                      if getattr(engine, b).allow_nonphysical_inertia)
    check_plant(plant, allow)
    tolerances = expand_tolerances(rows, plant, source)
    return Problem(name, formulation, spec, plant, None, allow, description, source, geometric,
                   limits, REVOLUTIONS[engine.cycle], cases_top, op_name, tolerances)
