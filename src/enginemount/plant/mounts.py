"""Mount elements, their registry, and the assembly of the mount stiffness and damping.

A mount acts at a frame point ``r`` (relative to A), which moves by
``u(r) = [u1, u2, u3] + phi x r = T(r) q`` for small rotations, with
``T(r) = [I, -skew(r)]`` (3 x 6). An element knows its generalised stiffness ``K()`` and
damping ``C()`` (6 x 6) and the force it exerts on the ground, ``force(q, qdot)`` (N,
along e1, e2, e3); the assembly only sums elements. Every method is written once and
runs on numbers (numpy) or on CasADi symbols: :func:`backend` picks the array
operations (:data:`NUMPY` or :data:`CASADI`) from the type of the leaves and arguments.

Mount types
-----------
:data:`MOUNT_TYPES` maps a type name to its element class; :func:`mount_element` turns a
plant description (``Plant.mount_list()`` entries) into elements. Adding a mount type
touches three files:

1. this module: a frozen dataclass subclassing :class:`MountElement` (its numeric fields
   declared with :func:`~enginemount.plant.parameters.quantity` or as ``Vector3``, so
   that they become named model parameters), decorated with :func:`register_mount`;
   the class is its own plant description (leave ``description`` unset), so
   ``Plant.mounts`` may list it directly;
2. ``problem/schema.py`` and ``problem/mounting.py``: the schema spec of the new YAML
   entry and its construction in ``plant_mounts``;
3. ``docs/problem-format.md``: the keys and their units.

The paper's mount (per-axis springs and dashpots, :class:`~enginemount.plant.engine.Mount`
described in ``plant/engine.py``) is :class:`LinearMount`. The elastomer mount (loss factor, dynamic
tables, force-deflection curves) is :class:`~enginemount.plant.elastomer.ElastomerMount`.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import casadi as ca
import numpy as np

from enginemount.plant.engine import Mount, Vector3

__all__ = ["MountElement", "LinearMount", "MOUNT_TYPES", "register_mount", "mount_element",
           "backend", "NUMPY", "CASADI", "displacement_map", "assemble", "mount_forces"]


def skew(r):
    """Cross-product matrix: ``skew(r) @ v = r x v`` (CasADi or numpy leaves)."""
    x, y, z = r
    return ca.vertcat(ca.horzcat(0, -z, y), ca.horzcat(z, 0, -x), ca.horzcat(-y, x, 0))


def displacement_map(position) -> ca.SX:
    """``T(r)``, 3 x 6 SX: displacement of the frame point ``r`` per unit ``q``."""
    r = position.as_list()
    return ca.horzcat(ca.SX.eye(3), -skew(r))


def _np_displacement_map(position) -> np.ndarray:
    """:func:`displacement_map` on numbers, built by numpy (the same values: every zero
    +0.0, as CasADi's structural zeros give; 2 us instead of 1 ms)."""
    x, y, z = (float(v) for v in position.as_list())
    return np.array([[1.0, 0.0, 0.0, 0.0, z, -y],
                     [0.0, 1.0, 0.0, -z, 0.0, x],
                     [0.0, 0.0, 1.0, y, -x, 0.0]]) + 0.0


def _np_vector(leaves) -> np.ndarray:
    return np.array([float(v) for v in leaves])


#: Array operations on numbers: ``diag(k) T x`` as ``k * (T @ x)`` (x may be (6, m)).
NUMPY = SimpleNamespace(
    name="numpy",
    vector=_np_vector,
    displacement_map=_np_displacement_map,
    matmul=lambda A, x: A @ x,
    scaled=lambda k, T, x: k[:, None] * (T @ x) if np.ndim(x) == 2 else k * (T @ x),
    congruence=lambda T, k: T.T @ (k[:, None] * T),
    cross=lambda r, f: np.cross(r[:, None], f, axis=0) if np.ndim(f) == 2 else np.cross(r, f),
)

#: Array operations on CasADi SX/MX: ``diag(k) T x`` as ``mtimes([diag(k), T, x])``.
CASADI = SimpleNamespace(
    name="casadi",
    vector=lambda leaves: ca.vertcat(*leaves),
    displacement_map=displacement_map,
    matmul=ca.mtimes,
    scaled=lambda k, T, x: ca.mtimes([ca.diag(k), T, x]),
    congruence=lambda T, k: ca.mtimes([T.T, ca.diag(k), T]),
    cross=lambda r, f: ca.cross(r, f),
)

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def backend(*items):
    """:data:`CASADI` if any item (or any element of a list/tuple item) is a CasADi
    matrix, else :data:`NUMPY`."""
    for x in items:
        if isinstance(x, _CASADI_TYPES):
            return CASADI
        if isinstance(x, (list, tuple)) and any(isinstance(v, _CASADI_TYPES) for v in x):
            return CASADI
    return NUMPY


class MountElement:
    """Base of the mount elements.

    Contract of a subclass:

    1. It is a frozen dataclass; its numeric leaves are model parameters (names from
       their key paths), numbers or CasADi symbols alike.
    2. ``position`` (:class:`~enginemount.plant.engine.Vector3`) is the frame point, m,
       relative to A, where it acts.
    3. ``K(ops=None)`` and ``C(ops=None)`` return its generalised stiffness (N/m...) and
       damping (N s/m...), 6 x 6; ``force(q, qdot, ops=None)`` the force it exerts on the
       ground, N, shape (3,) or (3, m) for ``q`` of shape (6,) or (6, m). ``ops`` is
       :data:`NUMPY` or :data:`CASADI`; ``None`` picks it with :func:`backend`.
    4. ``kind`` is its name in :data:`MOUNT_TYPES`. If the plant describes it by another
       class, ``description`` is that class and ``from_description`` converts; else the
       element is its own description.

    The base class derives ``T()``, ``displacement(q)`` and ``moment(force)`` from
    ``position``.
    """

    kind: str = ""
    description: type | None = None

    @classmethod
    def from_description(cls, description) -> MountElement:
        return description

    def leaves(self) -> list:
        return list(self.position.as_list())

    def ops(self, *args):
        return backend(self.leaves(), *args)

    def T(self, ops=None):
        """``T(r)``, 3 x 6."""
        ops = ops or self.ops()
        return ops.displacement_map(self.position)

    def displacement(self, q, ops=None):
        """Displacement of the mount point, m, ``T(r) q``."""
        ops = ops or self.ops(q)
        return ops.matmul(self.T(ops), q)

    def moment(self, force, ops=None):
        """Moment ``r x force`` of the mount's force about A's rest position, N m."""
        ops = ops or self.ops(force)
        return ops.cross(ops.vector(self.position.as_list()), force)

    def K(self, ops=None):
        raise NotImplementedError

    def C(self, ops=None):
        raise NotImplementedError

    def force(self, q, qdot, ops=None):
        raise NotImplementedError


#: Mount types by name (see the module docstring for adding one).
MOUNT_TYPES: dict[str, type[MountElement]] = {}


def register_mount(cls: type[MountElement]) -> type[MountElement]:
    """Class decorator: add ``cls`` to :data:`MOUNT_TYPES` under ``cls.kind``."""
    if not cls.kind or cls.kind in MOUNT_TYPES:
        raise ValueError(f"mount type `kind` must be new and non-empty, got {cls.kind!r}")
    MOUNT_TYPES[cls.kind] = cls
    return cls


@register_mount
@dataclass(frozen=True)
class LinearMount(MountElement):
    """Springs ``k = diag(kx, ky, kz)`` and dashpots ``c`` along e1, e2, e3 at a point.

    ``K = T^T k T``, ``C = T^T c T``, force on the ground ``k T q + c T q'``.

    Examples
    --------
    >>> import numpy as np
    >>> from enginemount.plant.engine import Vector3
    >>> m = LinearMount(Vector3(0.0, 0.0, -1.0), Vector3(2.0, 2.0, 5.0), Vector3(0.0, 0.0, 1.0))
    >>> m.force(np.array([0, 0, 0.1, 0, 0, 0]), np.zeros(6)).tolist()
    [0.0, 0.0, 0.5]
    >>> float(m.K()[3, 3])          # roll: k_y H^2
    2.0
    """

    kind = "linear"
    description = Mount

    position: Vector3
    stiffness: Vector3          # N/m
    damping: Vector3            # N s/m

    @classmethod
    def from_description(cls, m: Mount) -> LinearMount:
        return cls(m.position, m.stiffness, m.damping)

    def leaves(self) -> list:
        return [*self.position.as_list(), *self.stiffness.as_list(), *self.damping.as_list()]

    def K(self, ops=None):
        ops = ops or self.ops()
        return ops.congruence(self.T(ops), ops.vector(self.stiffness.as_list()))

    def C(self, ops=None):
        ops = ops or self.ops()
        return ops.congruence(self.T(ops), ops.vector(self.damping.as_list()))

    def force(self, q, qdot, ops=None):
        ops = ops or self.ops(q, qdot)
        T = self.T(ops)
        return (ops.scaled(ops.vector(self.stiffness.as_list()), T, q)
                + ops.scaled(ops.vector(self.damping.as_list()), T, qdot))


def mount_element(description) -> MountElement:
    """The element of a plant's mount description (an element is returned as is)."""
    if isinstance(description, MountElement):
        return description
    for cls in MOUNT_TYPES.values():
        if cls.description is not None and isinstance(description, cls.description):
            return cls.from_description(description)
    raise TypeError(f"no mount type for {type(description).__name__}; known: "
                    f"{sorted(MOUNT_TYPES)}")


def assemble(mounts) -> tuple[ca.SX, ca.SX]:
    """Stiffness and damping matrices (6 x 6 SX) of mount descriptions or elements.

    Leaves may be numbers or CasADi SX symbols; the result is SX (the model's build).
    """
    K = ca.SX.zeros(6, 6)
    C = ca.SX.zeros(6, 6)
    for m in mounts:
        el = mount_element(m)
        K += el.K(CASADI)
        C += el.C(CASADI)
    return K, C


def mount_forces(mount, q, qdot):
    """Force (N, along e1, e2, e3) that a mount exerts on the ground (see
    :meth:`MountElement.force`)."""
    return mount_element(mount).force(q, qdot)
