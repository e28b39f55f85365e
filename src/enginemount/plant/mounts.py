"""Mount elements and the assembly of the stiffness and damping matrices.

A mount at the frame point ``r`` (relative to A) moves by
``u(r) = [u1, u2, u3] + phi x r = T(r) q`` for small rotations, with
``T(r) = [I, -skew(r)]`` (3 x 6). A mount with per-axis spring rates
``k = diag(kx, ky, kz)`` and dashpots ``c`` adds ``T^T k T`` to K and ``T^T c T`` to C.
"""

from __future__ import annotations

import casadi as ca

from enginemount.plant.engine import Mount, skew

__all__ = ["displacement_map", "assemble", "mount_forces"]


def displacement_map(position) -> ca.SX:
    """``T(r)``, 3 x 6: displacement of the frame point ``r`` per unit ``q``."""
    r = position.as_list()
    return ca.horzcat(ca.SX.eye(3), -skew(r))


def assemble(mounts: tuple[Mount, ...]) -> tuple[ca.SX, ca.SX]:
    """Stiffness and damping matrices (6 x 6) of a list of mounts.

    Leaves may be numbers or CasADi SX symbols; the result is SX.
    """
    K = ca.SX.zeros(6, 6)
    C = ca.SX.zeros(6, 6)
    for m in mounts:
        T = displacement_map(m.position)
        K += ca.mtimes([T.T, ca.diag(ca.vertcat(*m.stiffness.as_list())), T])
        C += ca.mtimes([T.T, ca.diag(ca.vertcat(*m.damping.as_list())), T])
    return K, C


def mount_forces(mount: Mount, q, qdot) -> ca.SX:
    """Force (N, along e1, e2, e3) that the mount exerts on the ground:
    ``k u + c u'`` with ``u = T(r) q``."""
    T = displacement_map(mount.position)
    k = ca.diag(ca.vertcat(*mount.stiffness.as_list()))
    c = ca.diag(ca.vertcat(*mount.damping.as_list()))
    return ca.mtimes([k, T, q]) + ca.mtimes([c, T, qdot])
