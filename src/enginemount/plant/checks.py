"""Physical checks of a numeric plant description, shared by the YAML reader and by
parameter overrides (sweep series, chart axes). Each failure names its key path."""

from __future__ import annotations

import numpy as np

from enginemount.errors import ProblemError
from enginemount.plant.engine import Inertia, Plant, SymmetricMounts
from enginemount.plant.parameters import flatten

__all__ = ["check_inertia", "check_plant"]

_POSITIVE = ("mass", "piston_mass", "crank_radius", "conrod_length", "half_length",
             "half_width", "height", "speed_hz", "bore")
_NONNEGATIVE = ("unbalance_radius", "gravity", "conrod_mass", "radius")


def check_inertia(path: str, J: Inertia, allow_nonphysical: bool = False) -> None:
    """Symmetric (by construction) positive definite, principal moments satisfying the
    triangle inequality ``I1 + I2 >= I3`` (true of every rigid body)."""
    M = np.array(J.matrix(), dtype=float)
    w = np.linalg.eigvalsh(M)
    if w[0] <= 0:
        raise ProblemError(path, f"must be positive definite, principal moments "
                                 f"{', '.join(f'{x:.6g}' for x in w)} kg m^2")
    if not allow_nonphysical and w[0] + w[1] < w[2] * (1 - 1e-12):
        raise ProblemError(path, f"principal moments {w[0]:.6g}, {w[1]:.6g}, {w[2]:.6g} kg m^2 "
                                 f"break the triangle inequality ({w[0]:.6g} + {w[1]:.6g} < "
                                 f"{w[2]:.6g}): no rigid body has them; set "
                                 f"allow_nonphysical_inertia: true beside it to analyse anyway")


def check_plant(plant: Plant, allow_nonphysical: frozenset[str] = frozenset(),
                prefix: str = "") -> None:
    """Raise :class:`ProblemError` at the first non-physical input of ``plant``.

    Parameters
    ----------
    plant : Plant
        Numeric description.
    allow_nonphysical : set of str
        Body paths (``engine.frame``, ``engine.crankshaft``) whose inertia may break
        the triangle inequality.
    prefix : str
        Prepended to the key path in messages (e.g. the chart axis being checked).
    """
    pre = f"{prefix}: " if prefix else ""
    for name, value, _unit in flatten(plant):
        v = float(value)
        leaf = name.rsplit(".", 1)[-1]
        if not np.isfinite(v):
            raise ProblemError(pre + name, f"must be finite, got {v}")
        if leaf in _POSITIVE and v <= 0:
            raise ProblemError(pre + name, f"must be > 0, got {v:g}")
        if leaf in _NONNEGATIVE and v < 0:
            raise ProblemError(pre + name, f"must be >= 0, got {v:g}")
        if (".stiffness." in name or ".damping." in name or ".loss_factor." in name) \
                and v < 0:
            raise ProblemError(pre + name, f"must be >= 0, got {v:g}")
    e = plant.engine
    for body in ("frame", "crankshaft"):
        path = f"engine.{body}"
        check_inertia(pre + path + ".inertia", getattr(e, body).inertia,
                      path in allow_nonphysical)
    for i, c in enumerate(e.cylinders):
        if c.crank_radius >= c.conrod_length:
            raise ProblemError(pre + f"engine.cylinders[{i}].crank_radius",
                               f"must be < conrod_length (l < l2), got {c.crank_radius:g} m "
                               f">= {c.conrod_length:g} m")
        if not 0 <= c.conrod_cg <= c.conrod_length:
            raise ProblemError(pre + f"engine.cylinders[{i}].conrod_cg",
                               f"must lie between the crank pin (0) and the piston pin "
                               f"({c.conrod_length:g} m), got {c.conrod_cg:g} m")
        if c.gas is not None:
            tdc = (90.0 - c.phase_deg - c.bank_deg) % 360.0
            off = abs(c.firing_tdc_deg % 360.0 - tdc)
            if min(off, 360.0 - off) > 1e-6:
                raise ProblemError(pre + f"engine.cylinders[{i}].phase_deg",
                                   f"must keep the firing TDC ({c.firing_tdc_deg:g} deg) a TDC "
                                   f"of the cylinder with gas forces (phase_deg + bank_deg = "
                                   f"90 - firing_tdc_deg mod 360), got {c.phase_deg:g}")
    for i, r in enumerate(e.rotors):
        check_inertia(pre + f"engine.rotors[{i}].inertia", r.inertia)
        if r.unbalance is not None and abs(r.speed_ratio - round(r.speed_ratio)) > 1e-9:
            raise ProblemError(pre + f"engine.rotors[{i}].speed_ratio",
                               f"must be a whole number for a rotor with an unbalance, got "
                               f"{r.speed_ratio:g}")
        if np.linalg.norm(r.axis.as_list()) < 1e-12:
            raise ProblemError(pre + f"engine.rotors[{i}].axis", "must not be the zero vector")
    if not e.cylinders:
        raise ProblemError(pre + "engine.cylinders", "must list at least one cylinder")
    mounts = plant.mounts
    if not isinstance(mounts, SymmetricMounts) and not mounts:
        raise ProblemError(pre + "mounts", "must list at least one mount")
