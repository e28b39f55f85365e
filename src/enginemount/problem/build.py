"""Problem files: YAML in, validated frozen specs out.

Structure and types are checked by pydantic models that reject unknown keys and
non-finite numbers; physics (positive masses, inertia tensors, ``l < l2``) by
:mod:`enginemount.checks`. Every failure is one :class:`ProblemError` naming the
key path. The format is documented in ``docs/problem-format.md``.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, field_validator

from enginemount.plant.checks import check_plant
from enginemount.plant.engine import (
    Crankshaft,
    Cylinder,
    Damping3,
    Direction3,
    Engine,
    ForceLoad,
    Frame,
    Inertia,
    MomentLoad,
    Mount,
    Plant,
    Rotor,
    Stiffness3,
    SymmetricMounts,
    Vector3,
)
from enginemount.errors import ProblemError

__all__ = ["Problem", "load_problem", "parse_problem", "ANALYSIS_KINDS", "FORMULATION_NAMES"]

FORMULATION_NAMES = ("consistent", "paper")

Positive = Annotated[float, Field(gt=0)]


class Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


def _matrix3(v):
    if (not isinstance(v, list) or len(v) != 3
            or any(not isinstance(row, list) or len(row) != 3 for row in v)):
        raise ValueError("must be a 3 x 3 list of lists")
    M = np.array(v, dtype=float)
    if not np.isfinite(M).all():
        raise ValueError("must be finite")
    scale = max(np.abs(M).max(), 1e-300)
    if np.abs(M - M.T).max() > 1e-9 * scale:
        raise ValueError("must be symmetric")
    return v


Tensor = Annotated[list[list[float]], Field()]


def _three(v):
    if len(v) != 3:
        raise ValueError(f"must have 3 entries [x, y, z], got {len(v)}")
    return v


#: A vector of three components (position, direction, offset).
Vec3 = Annotated[list[float], AfterValidator(_three)]


def _integrator(v):
    from enginemount.monodromy.integrators import check_method as parse_method

    parse_method(v)
    return v


#: Floquet integrator name: ``rk4`` or ``gauss<order>``.
Integrator = Annotated[str, AfterValidator(_integrator)]


class FrameSpec(Spec):
    mass: float
    inertia: Tensor
    allow_nonphysical_inertia: bool = False
    _m = field_validator("inertia")(lambda cls, v: _matrix3(v))


class CrankshaftSpec(Spec):
    mass: float
    inertia: Tensor
    axis_offset: Vec3 = [0.0, 0.0, 0.0]
    unbalance_radius: float = 0.0
    initial_angle_deg: float = 0.0
    allow_nonphysical_inertia: bool = False
    _m = field_validator("inertia")(lambda cls, v: _matrix3(v))



class CylinderSpec(Spec):
    piston_mass: float
    offset: float
    phase_deg: float
    crank_radius: float | None = None
    conrod_length: float | None = None
    bank_deg: float = 0.0
    conrod_mass: float = 0.0
    conrod_cg: float = 0.0


class RotorSpec(Spec):
    mass: float
    inertia: Tensor
    position: Vec3
    axis: Vec3
    speed_ratio: float
    phase_deg: float = 0.0
    _m = field_validator("inertia")(lambda cls, v: _matrix3(v))



class EngineSpec(Spec):
    frame: FrameSpec
    crankshaft: CrankshaftSpec
    crank_radius: float | None = None
    conrod_length: float | None = None
    cylinders: list[CylinderSpec]
    rotors: list[RotorSpec] = []


class AxesSpec(Spec):
    x: float
    y: float
    z: float


ZERO_AXES = AxesSpec(x=0.0, y=0.0, z=0.0)


class SymmetricSpec(Spec):
    half_length: float
    half_width: float
    height: float
    stiffness: AxesSpec
    damping: AxesSpec = ZERO_AXES


class SymmetricMountsSpec(Spec):
    symmetric: SymmetricSpec


class MountSpec(Spec):
    position: Vec3
    stiffness: AxesSpec
    damping: AxesSpec = ZERO_AXES



class SdofSpec(Spec):
    delta: Positive = 1.0
    eps: float = 0.0

    @field_validator("eps")
    @classmethod
    def _eps(cls, v):
        if not v < 1:
            raise ValueError(f"must be < 1 (the mass 1 - eps sin^2 g vanishes), got {v}")
        return v


class RangeSpec(Spec):
    start: Positive
    stop: Positive
    step: Positive

    def values(self) -> np.ndarray:
        if self.stop < self.start:
            raise ValueError("`stop` must be >= `start`")
        n = int(np.floor((self.stop - self.start) / self.step + 1e-9)) + 1
        return np.round(self.start + self.step * np.arange(n), 12)


class SeriesSpec(Spec):
    label: str
    set: dict[str, float] = {}


class MultipliersSpec(Spec):
    kind: Literal["multipliers"]
    formulations: list[str] | None = None
    speed_hz: Positive | None = None
    accuracy: Positive = 1e-8
    steps: Annotated[int, Field(ge=1)] | None = None
    integrator: Integrator = "gauss16"


class SweepSpec(Spec):
    kind: Literal["sweep"]
    formulations: list[str] | None = None
    speeds_hz: RangeSpec | list[Positive]
    series: list[SeriesSpec] = []
    accuracy: Positive = 1e-6
    steps: Annotated[int, Field(ge=1)] | None = None
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None
    integrator: Integrator = "gauss16"

    def speeds(self) -> np.ndarray:
        if isinstance(self.speeds_hz, RangeSpec):
            return self.speeds_hz.values()
        return np.array(self.speeds_hz, dtype=float)


class AxisSpec(Spec):
    parameter: str
    start: float
    stop: float
    num: Annotated[int, Field(ge=2, le=2000)]

    def values(self) -> np.ndarray:
        return np.linspace(self.start, self.stop, self.num)


class ChartSpec(Spec):
    kind: Literal["chart"]
    x: AxisSpec
    y: AxisSpec
    speed_hz: Positive | None = None
    accuracy: Positive = 1e-6
    steps: Annotated[int, Field(ge=1)] | None = None
    workers: Annotated[int, Field(ge=1)] | None = None
    scheduler: str | None = None
    integrator: Integrator = "gauss16"


class InitialSpec(Spec):
    q: list[float] | None = None
    qdot: list[float] | None = None


class TimeHistorySpec(Spec):
    kind: Literal["time_history"]
    speed_hz: Positive | None = None
    initial: InitialSpec = InitialSpec()
    duration_s: Positive | None = None
    periods: Annotated[int, Field(ge=1, le=100000)] | None = None
    accuracy: Positive = 1e-8
    steps: Annotated[int, Field(ge=1)] | None = None


class ResponseOptions(Spec):
    speed_hz: Positive | None = None
    method: Literal["collocation", "shooting"] = "collocation"
    intervals: Annotated[int, Field(ge=2, le=4096)] = 64
    degree: Annotated[int, Field(ge=1, le=9)] = 4
    scheme: Literal["legendre", "radau"] = "legendre"
    steps: Annotated[int, Field(ge=4)] | None = None
    samples: Annotated[int, Field(ge=16, le=65536)] = 256
    orders: Annotated[int, Field(ge=1, le=100)] = 12


class ResponseSpec(ResponseOptions):
    kind: Literal["response"]


class CompareSpec(ResponseOptions):
    kind: Literal["compare"]
    speeds_hz: RangeSpec | list[Positive] | None = None

    def speeds(self) -> np.ndarray:
        if isinstance(self.speeds_hz, RangeSpec):
            return self.speeds_hz.values()
        if self.speeds_hz is not None:
            return np.array(self.speeds_hz, dtype=float)
        return np.array([self.speed_hz], dtype=float)


class DesignSpec(Spec):
    parameter: str
    lower: float
    upper: float
    start: float


class FrequencyBoundsSpec(Spec):
    min: Positive | None = None
    max: Positive | None = None


class OptimizeSpec(Spec):
    kind: Literal["optimize"]
    design: Annotated[list[DesignSpec], Field(min_length=1)]
    speeds_hz: RangeSpec | list[Positive]
    weights: list[Positive] | None = None
    objective: Literal["total_mean_square", "mount_rms_sum"] = "total_mean_square"
    moment_length: Positive = 1.0
    rho_max: Positive = 0.999
    max_static_deflection: Positive | None = None
    natural_frequencies_hz: FrequencyBoundsSpec | None = None
    intervals: Annotated[int, Field(ge=2, le=512)] = 16
    degree: Annotated[int, Field(ge=1, le=9)] = 4
    steps: list[Annotated[int, Field(ge=4)]] | None = None
    max_iter: Annotated[int, Field(ge=1, le=10000)] = 100

    def speeds(self) -> np.ndarray:
        if isinstance(self.speeds_hz, RangeSpec):
            return self.speeds_hz.values()
        return np.array(self.speeds_hz, dtype=float)


class LoadSpec(Spec):
    type: Literal["force", "moment"]
    amplitude: float
    order: Positive
    phase_deg: float = 0.0
    direction: Vec3
    point: Vec3 | None = None



ANALYSIS_KINDS = {"multipliers": MultipliersSpec, "sweep": SweepSpec, "chart": ChartSpec,
                  "time_history": TimeHistorySpec, "response": ResponseSpec,
                  "compare": CompareSpec, "optimize": OptimizeSpec}

TOP_KEYS = ("name", "description", "formulation", "engine", "mounts", "sdof", "gravity",
            "geometric_stiffness", "loads", "analysis")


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

    @property
    def kind(self) -> str:
        return self.analysis.kind


# ---------------------------------------------------------------- YAML reading
class _Loader(yaml.SafeLoader):
    """Safe loader with YAML 1.2 floats (``2.06e6``) and duplicate-key detection."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?
                |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _construct_mapping(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise ProblemError("", f"duplicate key {key!r} at line {key_node.start_mark.line + 1}")
        seen[key] = True
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _int_or_float(loader, node):
    value = loader.construct_scalar(node)
    if re.fullmatch(r"[-+]?[0-9_]+", value):
        return int(value.replace("_", ""))
    return float(value.replace("_", ""))


_Loader.add_constructor("tag:yaml.org,2002:float", _int_or_float)


def load_problem(path: str | Path) -> Problem:
    """Read and validate a problem file; :class:`ProblemError` on any mistake."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ProblemError("", f"cannot read {path}: {exc.strerror}") from None
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        raise ProblemError("", f"{path} is not valid YAML{where}: "
                               f"{getattr(exc, 'problem', exc)}") from None
    return parse_problem(data)


# ---------------------------------------------------------------- validation
def _loc(prefix: str, loc) -> str:
    out = prefix
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif "[" in part or part.endswith("Spec"):   # pydantic's union-member tags
            continue
        else:
            out += f".{part}" if out else str(part)
    return out


def _message(err, model) -> str:
    kind, value = err["type"], err.get("input")
    ctx = err.get("ctx", {})
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "missing required key"
    if kind in ("float_type", "int_type", "int_from_float"):
        want = "an integer" if kind.startswith("int") else "a number"
        return f"must be {want}, got {type(value).__name__} {value!r}"
    if kind == "finite_number":
        return f"must be finite, got {value}"
    if kind in ("greater_than", "greater_than_equal", "less_than_equal", "less_than"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[kind]
        bound = next(iter(ctx.values()))
        return f"must be {op} {bound}, got {value!r}"
    if kind == "literal_error":
        return f"must be {ctx.get('expected')}, got {value!r}"
    if kind in ("list_type", "dict_type", "model_type", "model_attributes_type"):
        want = "a list" if kind == "list_type" else "a mapping"
        return f"must be {want}, got {type(value).__name__}"
    if kind == "string_type":
        return f"must be a string, got {type(value).__name__} {value!r}"
    if kind == "bool_type":
        return f"must be true or false, got {value!r}"
    if kind == "value_error":
        return str(ctx.get("error", err["msg"]))
    return err["msg"]


def _suggest(path: str, model) -> str:
    key = path.rsplit(".", 1)[-1]
    fields = list(getattr(model, "model_fields", {}))
    close = difflib.get_close_matches(key, fields, n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def _validate(model, data, prefix: str):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        # Prefer the most specific error in a union (the deepest location).
        err = max(errors, key=lambda e: len(e["loc"]))
        if any(e["type"] == "extra_forbidden" for e in errors):
            err = next(e for e in errors if e["type"] == "extra_forbidden")
        path = _loc(prefix, err["loc"])
        msg = _message(err, model)
        if err["type"] == "extra_forbidden":
            sub = model
            for part in err["loc"][:-1]:
                ann = getattr(sub, "model_fields", {}).get(part)
                sub = getattr(ann, "annotation", None) if ann else sub
                sub = getattr(sub, "__args__", [sub])[0] if hasattr(sub, "__args__") else sub
            msg += _suggest(path, sub)
        raise ProblemError(path, msg) from None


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
                          c.bank_deg, c.conrod_mass, c.conrod_cg)
                 for i, c in enumerate(engine.cylinders))
    rotors = tuple(Rotor(r.mass, Inertia.from_matrix(r.inertia), Vector3(*r.position),
                         Direction3(*r.axis), r.speed_ratio, r.phase_deg) for r in engine.rotors)
    eng = Engine(
        frame=Frame(fr.mass, Inertia.from_matrix(fr.inertia)),
        crankshaft=Crankshaft(cr.mass, Inertia.from_matrix(cr.inertia), Vector3(*cr.axis_offset),
                              cr.unbalance_radius, cr.initial_angle_deg),
        cylinders=cyls, rotors=rotors)
    if isinstance(mounts, SymmetricMountsSpec):
        s = mounts.symmetric
        m = SymmetricMounts(s.half_length, s.half_width, s.height,
                            Stiffness3(s.stiffness.x, s.stiffness.y, s.stiffness.z),
                            Damping3(s.damping.x, s.damping.y, s.damping.z))
    else:
        m = tuple(Mount(Vector3(*x.position), Stiffness3(x.stiffness.x, x.stiffness.y,
                                                         x.stiffness.z),
                        Damping3(x.damping.x, x.damping.y, x.damping.z)) for x in mounts)
    return Plant(eng, m, float(speed_hz), float(gravity))


def _require(data: dict, key: str, what: str = "") -> object:
    if key not in data:
        raise ProblemError(key, f"missing required key{what}")
    return data[key]


def parse_problem(data) -> Problem:
    """Validate a mapping read from YAML; return a :class:`Problem`."""
    if not isinstance(data, dict):
        raise ProblemError("", f"a problem file must be a mapping of keys, got "
                               f"{type(data).__name__}")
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
    if kind == "sweep":
        try:
            spec.speeds()
        except ValueError as exc:
            raise ProblemError("analysis.speeds_hz", str(exc).replace("`", "")) from None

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
        sdof = _validate(SdofSpec, data["sdof"] if data["sdof"] is not None else {}, "sdof")
        if kind in ("sweep", "response", "compare", "optimize"):
            raise ProblemError("analysis.kind", f"analysis {kind!r} needs an engine (the sdof "
                                                f"system has no speed and no forcing)")
        return Problem(name, formulation, spec, None, sdof, frozenset(), description, data)

    engine = _validate(EngineSpec, _require(data, "engine"), "engine")
    raw_mounts = _require(data, "mounts")
    if isinstance(raw_mounts, dict):
        mounts = _validate(SymmetricMountsSpec, raw_mounts, "mounts")
    elif isinstance(raw_mounts, list):
        mounts = [_validate(MountSpec, m, f"mounts[{i}]") for i, m in enumerate(raw_mounts)]
    else:
        raise ProblemError("mounts", "must be {symmetric: {...}} or a list of mounts")
    speed = getattr(spec, "speed_hz", None)
    if kind in ("multipliers", "time_history", "response") and speed is None:
        raise ProblemError("analysis.speed_hz", "missing required key")
    if kind == "optimize":
        try:
            sp = spec.speeds()
        except ValueError as exc:
            raise ProblemError("analysis.speeds_hz", str(exc).replace("`", "")) from None
        if spec.weights is not None and len(spec.weights) != sp.size:
            raise ProblemError("analysis.weights", f"must have one weight per speed "
                                                   f"({sp.size}), got {len(spec.weights)}")
        if spec.steps is not None and len(spec.steps) != sp.size:
            raise ProblemError("analysis.steps", f"must have one step count per speed "
                                                 f"({sp.size}), got {len(spec.steps)}")
        for i, d in enumerate(spec.design):
            if not d.lower < d.upper:
                raise ProblemError(f"analysis.design[{i}].upper",
                                   f"must be > lower ({d.lower:g}), got {d.upper:g}")
            if not d.lower <= d.start <= d.upper:
                raise ProblemError(f"analysis.design[{i}].start",
                                   f"must lie in [{d.lower:g}, {d.upper:g}], got {d.start:g}")
            if d.parameter == "speed_hz":
                raise ProblemError(f"analysis.design[{i}].parameter",
                                   "speed_hz is the operating grid, not a design variable")
        speed = float(sp.min())
    if kind == "compare":
        if speed is None and spec.speeds_hz is None:
            raise ProblemError("analysis.speeds_hz", "missing required key (or give speed_hz)")
        try:
            speed = float(spec.speeds().min())
        except ValueError as exc:
            raise ProblemError("analysis.speeds_hz", str(exc).replace("`", "")) from None
    raw_loads = data.get("loads", [])
    if not isinstance(raw_loads, list):
        raise ProblemError("loads", f"must be a list, got {type(raw_loads).__name__}")
    loads = []
    for i, raw in enumerate(raw_loads):
        ld = _validate(LoadSpec, raw, f"loads[{i}]")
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
    plant = replace(_plant(engine, mounts, placeholder, gravity), loads=tuple(loads))
    allow = frozenset(f"engine.{b}" for b in ("frame", "crankshaft")
                      if getattr(engine, b).allow_nonphysical_inertia)
    check_plant(plant, allow)
    return Problem(name, formulation, spec, plant, None, allow, description, data, geometric)
