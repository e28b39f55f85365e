"""The problem file's plant part as pydantic models: engine, mounts, loads, the SDOF
equation. Every model rejects unknown keys and non-finite numbers; the messages are
made by :mod:`enginemount.problem.messages`. No numerics here: these are only the
shapes and types of the input.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator

__all__ = ["Spec", "Positive", "Vec3", "three", "Tensor", "FrameSpec", "CrankshaftSpec",
           "CylinderSpec", "RotorSpec", "EngineSpec", "AxesSpec", "SymmetricSpec",
           "SymmetricMountsSpec", "MountSpec", "SdofSpec", "LoadSpec"]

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
    cycle: Literal["two_stroke", "four_stroke"] = "two_stroke"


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



class LoadSpec(Spec):
    type: Literal["force", "moment"]
    amplitude: float
    order: Positive
    phase_deg: float = 0.0
    direction: Vec3
    point: Vec3 | None = None



