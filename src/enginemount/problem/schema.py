"""The problem file's plant part as pydantic models: engine, mounts, loads, the SDOF
equation. Every model rejects unknown keys and non-finite numbers; the messages are
made by :mod:`enginemount.problem.messages`. No numerics here: these are only the
shapes and types of the input.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationInfo, field_validator

__all__ = ["Spec", "Positive", "Vec3", "three", "Tensor", "FrameSpec", "CrankshaftSpec",
           "PressureSpec", "GasSpec", "CylinderSpec", "UnbalanceSpec", "RotorSpec", "EngineSpec",
           "AxesSpec", "SymmetricSpec", "SymmetricMountsSpec", "MountSpec", "SdofSpec", "LoadSpec",
           "OptionalAxesSpec", "LossAxesSpec", "CurveSpec", "CurvesSpec", "AxisTablesSpec",
           "DynamicSpec", "TravelSpec"]

Positive = Annotated[float, Field(gt=0)]


class Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True,
                              defer_build=True)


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


def three(v):
    """A list of exactly three entries."""
    if len(v) != 3:
        raise ValueError(f"must have 3 entries [x, y, z], got {len(v)}")
    return v


#: A vector of three components (position, direction, offset).
Vec3 = Annotated[list[float], AfterValidator(three)]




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


class PressureSpec(Spec):
    """A cylinder pressure table; its cross-checks (lengths, order, range) are in
    :mod:`enginemount.problem.excitation`, which knows the cycle."""

    crank_angle_deg: Annotated[list[float], Field(min_length=2)]
    pressure_Pa: Annotated[list[float], Field(min_length=2)]


class GasSpec(Spec):
    bore: float
    pressure: PressureSpec


class CylinderSpec(Spec):
    piston_mass: float
    offset: float
    phase_deg: float
    crank_radius: float | None = None
    conrod_length: float | None = None
    bank_deg: float = 0.0
    conrod_mass: float = 0.0
    conrod_cg: float = 0.0
    gas: GasSpec | None = None
    firing_tdc_deg: float | None = None


class UnbalanceSpec(Spec):
    mass: float
    radius: float
    phase_deg: float = 0.0


class RotorSpec(Spec):
    mass: float
    inertia: Tensor
    position: Vec3
    axis: Vec3
    speed_ratio: float
    phase_deg: float = 0.0
    unbalance: UnbalanceSpec | None = None
    _m = field_validator("inertia")(lambda cls, v: _matrix3(v))



class EngineSpec(Spec):
    frame: FrameSpec
    crankshaft: CrankshaftSpec
    crank_radius: float | None = None
    conrod_length: float | None = None
    cylinders: list[CylinderSpec]
    rotors: list[RotorSpec] = []
    cycle: Literal["two_stroke", "four_stroke"] = "two_stroke"
    gas: GasSpec | None = None


class AxesSpec(Spec):
    x: float
    y: float
    z: float


ZERO_AXES = AxesSpec(x=0.0, y=0.0, z=0.0)


class OptionalAxesSpec(Spec):
    """Per-axis stiffness where an axis with a ``curve`` may leave its entry out (the
    build checks that every axis has exactly one of the two)."""

    x: float | None = None
    y: float | None = None
    z: float | None = None


NonNegative = Annotated[float, Field(ge=0)]


class LossAxesSpec(Spec):
    x: NonNegative = 0.0
    y: NonNegative = 0.0
    z: NonNegative = 0.0


def _increasing(v, what: str):
    d = np.diff(np.asarray(v, dtype=float))
    if d.size and not (d > 0).all():
        i = int(np.argmax(~(d > 0)))
        raise ValueError(f"{what} must be strictly increasing, got {v[i]:g} then {v[i + 1]:g}")
    return v


class CurveSpec(Spec):
    """A force-deflection curve of one axis: strictly increasing, through (0, 0)."""

    deflection: Annotated[list[float], Field(min_length=2)]
    force: Annotated[list[float], Field(min_length=2)]

    @field_validator("deflection")
    @classmethod
    def _deflection(cls, v):
        _increasing(v, "the deflections")
        if 0.0 not in v:
            raise ValueError("must contain the deflection 0 (the curve passes through "
                             "(0, 0): the mount at rest)")
        return v

    @field_validator("force")
    @classmethod
    def _force(cls, v, info: ValidationInfo):
        d = info.data.get("deflection")
        if d is None:
            return v
        if len(v) != len(d):
            raise ValueError(f"must have one force per deflection ({len(d)}), got {len(v)}")
        _increasing(v, "the forces")
        if v[d.index(0.0)] != 0.0:
            raise ValueError(f"must be 0 at deflection 0 (the curve passes through (0, 0)), "
                             f"got {v[d.index(0.0)]:g}")
        return v


class CurvesSpec(Spec):
    x: CurveSpec | None = None
    y: CurveSpec | None = None
    z: CurveSpec | None = None


class AxisTablesSpec(Spec):
    x: list[float] | None = None
    y: list[float] | None = None
    z: list[float] | None = None


def _table(v, info: ValidationInfo, what: str, positive: bool):
    freq = info.data.get("frequency_hz")
    if v is None or freq is None:
        return v
    tables = {"": v} if isinstance(v, list) else {f".{a}": getattr(v, a) for a in "xyz"}
    for axis, t in tables.items():
        if t is None:
            continue
        where = f"{axis[1:]}: " if axis else ""
        if len(t) != len(freq):
            raise ValueError(f"{where}must have one {what} per frequency ({len(freq)}), "
                             f"got {len(t)}")
        bad = [x for x in t if (x <= 0 if positive else x < 0)]
        if bad:
            raise ValueError(f"{where}every {what} must be {'> 0' if positive else '>= 0'}, "
                             f"got {bad[0]:g}")
    return v


class DynamicSpec(Spec):
    """Mount test data over frequency: storage stiffness and loss factor tables, one
    list for all axes or one per axis."""

    frequency_hz: Annotated[list[Positive], Field(min_length=1)]
    stiffness: list[float] | AxisTablesSpec | None = None
    loss_factor: list[float] | AxisTablesSpec | None = None

    @field_validator("frequency_hz")
    @classmethod
    def _frequencies(cls, v):
        return _increasing(v, "the frequencies")

    @field_validator("stiffness")
    @classmethod
    def _stiffness(cls, v, info: ValidationInfo):
        return _table(v, info, "stiffness", True)

    @field_validator("loss_factor")
    @classmethod
    def _loss(cls, v, info: ValidationInfo):
        return _table(v, info, "loss factor", False)


def _travel(v):
    """A travel limit: one length (the mount may deflect up to it either way) or
    ``[negative, positive]`` (lower below 0, upper above)."""
    if isinstance(v, list):
        if len(v) != 2 or not v[0] < 0 < v[1]:
            raise ValueError(f"must be one length > 0, or [lower, upper] with lower < 0 < "
                             f"upper, got {v}")
    elif not v > 0:
        raise ValueError(f"must be > 0 (or [lower, upper] with lower < 0 < upper), got {v}")
    return v


#: One axis's travel limit, m (``docs/mounts.md``, "Travel limits").
Travel = Annotated[float | list[float], AfterValidator(_travel)]


class TravelSpec(Spec):
    """Travel limits of a mount along e1, e2, e3 (an axis left out has none)."""

    x: Travel | None = None
    y: Travel | None = None
    z: Travel | None = None

    def limits(self) -> tuple:
        """``((lower, upper) or None)`` per axis, m."""
        out = []
        for a in "xyz":
            v = getattr(self, a)
            out.append(None if v is None else (float(v[0]), float(v[1]))
                       if isinstance(v, list) else (-float(v), float(v)))
        return tuple(out)


class SymmetricSpec(Spec):
    half_length: float
    half_width: float
    height: float
    stiffness: OptionalAxesSpec | None = None
    damping: AxesSpec = ZERO_AXES
    loss_factor: LossAxesSpec | None = None
    dynamic: DynamicSpec | None = None
    curve: CurvesSpec | None = None
    travel: TravelSpec | None = None


class SymmetricMountsSpec(Spec):
    symmetric: SymmetricSpec


class MountSpec(Spec):
    position: Vec3
    stiffness: OptionalAxesSpec | None = None
    damping: AxesSpec = ZERO_AXES
    loss_factor: LossAxesSpec | None = None
    dynamic: DynamicSpec | None = None
    curve: CurvesSpec | None = None
    travel: TravelSpec | None = None


class SdofSpec(Spec):
    delta: Positive = 1.0
    eps: float = 0.0

    @field_validator("eps")
    @classmethod
    def _eps(cls, v):
        if not v < 1:
            raise ValueError(f"must be < 1 (the mass 1 - eps sin^2 g vanishes), got {v}")
        return v



class LoadSpec(Spec):
    type: Literal["force", "moment"]
    amplitude: float
    order: Positive
    phase_deg: float = 0.0
    direction: Vec3
    point: Vec3 | None = None



