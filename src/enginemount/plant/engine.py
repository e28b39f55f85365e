"""Description of an engine on mounts: frozen dataclasses, SI units.

Leaves are numbers, or CasADi symbols after :func:`enginemount.params.rebuild`;
the model code in :mod:`enginemount.models` works on either.

Axes: e1 along the crankshaft, e3 vertical (up), e2 completing the right-handed
set; origin at the frame's mass centre A. Generalised co-ordinates
``q = [u1, u2, u3, phi1, phi2, phi3]`` (m, m, m, rad, rad, rad).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.plant.parameters import fixed, quantity

__all__ = ["Vector3", "Inertia", "Frame", "Crankshaft", "GasPressure", "GasTable", "Cylinder",
           "Counterweight", "Unbalance",
           "Rotor", "Engine", "Mount",
           "ForceLoad", "MomentLoad",
           "SymmetricMounts", "Plant", "DOF_NAMES", "DOF_UNITS", "table1_plant"]

DOF_NAMES = ("u1", "u2", "u3", "phi1", "phi2", "phi3")
DOF_UNITS = ("m", "m", "m", "rad", "rad", "rad")


@dataclass(frozen=True)
class Vector3:
    """Components along e1, e2, e3."""

    x: object = quantity("m")
    y: object = quantity("m")
    z: object = quantity("m")

    def as_list(self):
        return [self.x, self.y, self.z]


@dataclass(frozen=True)
class Stiffness3(Vector3):
    """Per-axis spring rates of a mount along e1, e2, e3, N/m."""

    x: object = quantity("N/m")
    y: object = quantity("N/m")
    z: object = quantity("N/m")


@dataclass(frozen=True)
class Damping3(Vector3):
    """Per-axis dashpot coefficients of a mount along e1, e2, e3, N s/m."""

    x: object = quantity("N*s/m")
    y: object = quantity("N*s/m")
    z: object = quantity("N*s/m")


@dataclass(frozen=True)
class Direction3(Vector3):
    """A direction (dimensionless components; normalised where used)."""

    x: object = quantity("1")
    y: object = quantity("1")
    z: object = quantity("1")


@dataclass(frozen=True)
class Inertia:
    """Symmetric inertia tensor, kg m^2 (``xx`` is the paper's J11, ``yz`` its J23...)."""

    xx: object = quantity("kg*m^2")
    yy: object = quantity("kg*m^2")
    zz: object = quantity("kg*m^2")
    xy: object = quantity("kg*m^2")
    xz: object = quantity("kg*m^2")
    yz: object = quantity("kg*m^2")

    @classmethod
    def from_matrix(cls, J) -> Inertia:
        J = np.asarray(J, dtype=float)
        return cls(J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2])

    def matrix(self) -> np.ndarray:
        return np.array([[self.xx, self.xy, self.xz],
                         [self.xy, self.yy, self.yz],
                         [self.xz, self.yz, self.zz]], dtype=object)


@dataclass(frozen=True)
class Frame:
    """Body A: everything that does not move relative to the block."""

    mass: object = quantity("kg", "mA")
    inertia: Inertia


@dataclass(frozen=True)
class Crankshaft:
    """Body B, spinning at the engine speed about an axis parallel to e1."""

    mass: object = quantity("kg", "mB")
    inertia: Inertia            # JB0, crank-fixed axes
    axis_offset: Vector3        # s = A -> D
    unbalance_radius: object = quantity("m", "r")
    initial_angle_deg: object = quantity("deg", "phi0")


@dataclass(frozen=True)
class GasTable:
    """One table of a pressure map: the pressure (Pa) at crank angles (deg after firing
    TDC) measured at ``speed_hz`` and ``load`` (in the map's own measure of load)."""

    speed_hz: float
    load: float
    crank_angle_deg: tuple
    pressure_Pa: tuple


@dataclass(frozen=True)
class GasPressure:
    """Cylinder pressure above the crankcase against the cylinder's own crank angle.

    ``pressure_Pa[k]`` (Pa) at ``crank_angle_deg[k]`` degrees after the cylinder's firing
    TDC, interpolated linearly and periodically with period ``period_deg`` (720 for a
    four-stroke cycle, 360 for a two-stroke one). Or, with ``map``, tables by speed and
    load, read at ``load`` and at the engine speed (:mod:`enginemount.models.gas`); the
    single table's fields are then empty. The tables are data, not parameters; the bore
    is a parameter.
    """

    bore: object = quantity("m", "cylinder bore")
    crank_angle_deg: tuple = fixed(())
    pressure_Pa: tuple = fixed(())
    period_deg: float = fixed(720.0)
    map: tuple = fixed(())
    load: float = fixed(0.0)

    def area(self):
        """Piston area ``pi bore^2 / 4``, m^2."""
        return np.pi * self.bore**2 / 4

    def all_pressures(self) -> tuple:
        """Every pressure of the table, or of every table of the map, Pa."""
        if self.map:
            return tuple(p for t in self.map for p in t.pressure_Pa)
        return tuple(self.pressure_Pa)


@dataclass(frozen=True)
class Counterweight:
    """A point mass on the crank opposite a cylinder's crank pin: ``radius`` from the crank
    axis at the pin's angle plus 180 deg, in the cylinder's plane (its axial offset)."""

    mass: object = quantity("kg")
    radius: object = quantity("m")


@dataclass(frozen=True)
class Cylinder:
    """One cylinder: a piston on a straight cylinder axis through the crank axis.

    The axis lies in the plane normal to e1 at ``offset`` from D, inclined by
    ``bank_deg`` from e3 towards e2 (0: vertical, as in the paper). The con-rod is split
    into a crank-pin mass ``m1`` and a piston mass ``m2`` with ``m1 L1 = m2 L2``,
    ``L1 = conrod_cg`` (crank pin to rod c.g.), ``L1 + L2 = conrod_length``.
    """

    piston_mass: object = quantity("kg", "mp_i")
    offset: object = quantity("m", "f_i")
    phase_deg: object = quantity("deg", "gamma_p0_i")
    crank_radius: object = quantity("m", "l")
    conrod_length: object = quantity("m", "l2")
    bank_deg: object = quantity("deg", "cylinder bank angle")
    conrod_mass: object = quantity("kg", "m_cr")
    conrod_cg: object = quantity("m", "L1")
    gas: GasPressure | None = None
    firing_tdc_deg: float = fixed(0.0)
    counterweight: Counterweight | None = None

    def rod_split(self):
        """``(m1, m2)``: crank-pin and piston shares of the con-rod mass, kg."""
        m2 = self.conrod_mass * self.conrod_cg / self.conrod_length
        return self.conrod_mass - m2, m2


@dataclass(frozen=True)
class Unbalance:
    """A point mass on a rotor, ``radius`` from its axis at angle ``phase_deg`` in the
    rotor's own angle (see :func:`enginemount.models.consistent.rotor_reference`), at
    ``axial`` along the axis from the rotor's ``position`` (two of them in two planes
    make a couple unbalance: a two-plane shaft)."""

    mass: object = quantity("kg")
    radius: object = quantity("m")
    phase_deg: object = quantity("deg")
    axial: object = quantity("m")


@dataclass(frozen=True)
class Rotor:
    """A further body spinning relative to the frame (balance shaft, flywheel...).

    Its body's centre of mass ``position`` (relative to A) lies on its ``axis``
    (frame-fixed unit vector); it turns by ``speed_ratio * gamma + phase`` about that
    axis. ``inertia`` is about its centre of mass, in axes that coincide with the
    frame's at zero angle. An ``unbalance`` adds a point mass off the axis, a tuple of
    them several (in several planes: :meth:`unbalances`).
    """

    mass: object = quantity("kg")
    inertia: Inertia
    position: Vector3
    axis: Vector3
    speed_ratio: object = quantity("1")
    phase_deg: object = quantity("deg")
    unbalance: Unbalance | tuple | None = None

    def unbalances(self) -> tuple:
        """The rotor's unbalance masses (none, one or several)."""
        if self.unbalance is None:
            return ()
        return tuple(self.unbalance) if isinstance(self.unbalance, tuple) else (self.unbalance,)


@dataclass(frozen=True)
class Engine:
    frame: Frame
    crankshaft: Crankshaft
    cylinders: tuple[Cylinder, ...]
    rotors: tuple[Rotor, ...] = ()


@dataclass(frozen=True)
class Mount:
    """A point of the frame (relative to A) with springs and dashpots along e1, e2, e3."""

    position: Vector3
    stiffness: Vector3
    damping: Vector3


@dataclass(frozen=True)
class SymmetricMounts:
    """The paper's four mounts at ``(+-A2, +-A1, -H)``, all with the same properties."""

    path_prefix = "symmetric"
    half_length: object = quantity("m", "A2")
    half_width: object = quantity("m", "A1")
    height: object = quantity("m", "H")
    stiffness: Vector3          # x: k3, y: k2, z: k1
    damping: Vector3

    def expand(self) -> tuple[Mount, ...]:
        """The four :class:`Mount` elements (leaves may be symbols)."""
        out = []
        for sx in (1, -1):
            for sy in (1, -1):
                pos = Vector3(sx * self.half_length, sy * self.half_width, -self.height)
                out.append(Mount(pos, self.stiffness, self.damping))
        return tuple(out)


@dataclass(frozen=True)
class ForceLoad:
    """A force on the frame at ``point``: ``amplitude cos(order gamma + phase)`` along
    ``direction`` (normalised), N."""

    amplitude: object = quantity("N")
    order: object = quantity("1")
    phase_deg: object = quantity("deg")
    direction: Vector3 = None
    point: Vector3 = None


@dataclass(frozen=True)
class MomentLoad:
    """A moment on the frame: ``amplitude cos(order gamma + phase)`` about ``direction``,
    N m (the roll torque of the gas forces, for instance)."""

    amplitude: object = quantity("N*m")
    order: object = quantity("1")
    phase_deg: object = quantity("deg")
    direction: Vector3 = None


@dataclass(frozen=True)
class Plant:
    """Engine, mounts and operating point: everything a model needs."""

    engine: Engine
    mounts: object              # SymmetricMounts or tuple[Mount, ...]
    speed_hz: object = quantity("Hz", "omega / 2 pi")
    gravity: object = quantity("m/s^2", "g")
    loads: tuple = ()           # ForceLoad / MomentLoad

    def mount_list(self) -> tuple[Mount, ...]:
        if isinstance(self.mounts, SymmetricMounts):
            return self.mounts.expand()
        return tuple(self.mounts)


def crank_angle(plant: Plant, t):
    """``gamma = omega t + phi0``, rad."""
    omega = 2 * np.pi * plant.speed_hz
    return omega * t + plant.engine.crankshaft.initial_angle_deg * (np.pi / 180)


def table1_plant(jb33: float = 8500.0, speed_hz: float = 5.5) -> Plant:
    """The paper's Table 1 engine on its four symmetric mounts (no damping).

    Examples
    --------
    >>> p = table1_plant()
    >>> len(p.engine.cylinders), p.engine.crankshaft.inertia.zz
    (6, 8500.0)
    """
    offsets = (1.6, 0.96, 0.32, -0.32, -0.96, -1.6)
    phases = (0.0, -120.0, -240.0, -240.0, -120.0, 0.0)
    engine = Engine(
        frame=Frame(12200.0, Inertia(12000.0, 17100.0, 17100.0, 0.0, 0.0, 0.0)),
        crankshaft=Crankshaft(4100.0, Inertia(300.0, 8500.0, jb33, 0.0, 0.0, 0.0),
                              Vector3(0.0, 0.0, 0.0), 0.0, 0.0),
        cylinders=tuple(Cylinder(81.0, f, g, 0.2286, 1.162, 0.0, 0.0, 0.0)
                        for f, g in zip(offsets, phases, strict=True)))
    k = 0.206e7
    mounts = SymmetricMounts(1.8, 0.72, 1.2, Stiffness3(k, k, k), Damping3(0.0, 0.0, 0.0))
    return Plant(engine, mounts, speed_hz, 9.81)
