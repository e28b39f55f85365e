"""A consistent linearisation derived from the kinetic energy (``formulation: consistent``).

The kinetic energy of every body is written exactly, as a CasADi SX expression of
``q``, ``q'``, ``t`` and the parameters, and expanded to second order about
``q = q' = 0`` by automatic differentiation::

    T ~ T0(t) + T1 + T2,   T1 = a(t)^T q' + b(t)^T q,
    T2 = 1/2 q'^T M q' + q'^T N q + 1/2 q^T Kc q

Lagrange's equations of ``T2`` (and ``T1``) give, with the mounts' ``K`` and ``C``::

    M(t) q'' + (dM/dt + N - N^T + C) q' + (K_mounts + dN/dt - Kc) q = F(t),
    F(t) = b(t) - da/dt

No matrix entry is written by hand.

Kinematics and assumptions:

* frame A: rigid body, orientation ``R(phi) = Rx(phi1) Ry(phi2) Rz(phi3)`` (body-fixed
  x-y-z Cardan angles; to first order these are the small rotations about e1, e2, e3,
  the second-order terms fix the load-stiffness terms of a linearisation about q = 0);
* crankshaft B: rigid body turning at the prescribed angle ``gamma = omega t + phi0``
  about the frame-fixed shaft axis (through D, along ``R e1``): ``R_B = R Rx(gamma)``, so
  its angular velocity is the frame's plus ``omega R e1``. The speed is prescribed: the
  torque that keeps it constant against the inertia terms is internal; the gas torque is
  balanced by the load through the driveline, and its reaction on the frame is added to
  the forcing by :mod:`enginemount.models.gas`;
* pistons: point masses ``mp_i + m2_i`` on their cylinder axes (inclined by the bank
  angle in the plane normal to e1), at the exact slider-crank position;
* con-rods: split into the crank-pin mass ``m1_i`` (turning with the crank) and the piston
  mass ``m2_i``, with ``m1 L1 = m2 L2``;
* counterweights: point masses on the crank opposite a cylinder's crank pin, at their
  ``radius`` from the crank axis in the cylinder's plane;
* further rotors: rigid bodies turning at ``speed_ratio * gamma + phase`` about a
  frame-fixed axis through ``position``; an ``unbalance`` is a point mass ``radius``
  from that axis, at ``unbalance.phase_deg`` in the rotor's angle measured from
  :func:`rotor_reference` and ``axial`` along the axis from ``position`` (so it is in
  ``M(t)``, ``D(t)``, ``K`` and ``F``, and in the gravity load); several of them in
  several planes make a couple unbalance.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.plant.engine import Plant, crank_angle
from enginemount.plant.mounts import assemble, displacement_map

__all__ = ["ConsistentFormulation", "kinetic_energy", "rot_x", "rot_axis", "frame_rotation",
           "rotor_reference", "unbalance_offset", "counterweight_offset"]

DEG = np.pi / 180


def rot_x(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))


def _rot_y(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))


def _rot_z(a):
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def _skew(v):
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]),
                      ca.horzcat(-v[1], v[0], 0))


def rot_axis(axis, angle):
    """Rodrigues: rotation by ``angle`` about the unit vector ``axis``."""
    K = _skew(axis)
    return ca.SX.eye(3) + ca.sin(angle) * K + (1 - ca.cos(angle)) * ca.mtimes(K, K)


def frame_rotation(phi):
    """``R(phi) = Rx(phi1) Ry(phi2) Rz(phi3)``."""
    return ca.mtimes([rot_x(phi[0]), _rot_y(phi[1]), _rot_z(phi[2])])


def _inertia(J):
    return ca.vertcat(ca.horzcat(J.xx, J.xy, J.xz), ca.horzcat(J.xy, J.yy, J.yz),
                      ca.horzcat(J.xz, J.yz, J.zz))


def _vec(v):
    return ca.vertcat(*v.as_list())


def _time_derivative(expr, q, qd, t):
    """Total derivative along ``q' = qd``: ``d expr/dt = J_q qd + d expr/d t``."""
    e = ca.vec(expr)
    d = ca.mtimes(ca.jacobian(e, q), qd) + ca.jacobian(e, t)
    return ca.reshape(d, expr.shape[0], expr.shape[1])


def _angular_velocity(R, q, qd, t):
    """Space-frame angular velocity ``vee(R' R^T)``."""
    W = ca.mtimes(_time_derivative(R, q, qd, t), R.T)
    return ca.vertcat(W[2, 1], W[0, 2], W[1, 0])


def _rigid_body(mass, J_body, R, r_cm, q, qd, t):
    """``1/2 m |v|^2 + 1/2 w^T (R J R^T) w`` for a body of orientation R, c.g. r_cm."""
    v = _time_derivative(r_cm, q, qd, t)
    w = _angular_velocity(R, q, qd, t)
    J = ca.mtimes([R, J_body, R.T])
    return 0.5 * mass * ca.dot(v, v) + 0.5 * ca.dot(w, ca.mtimes(J, w))


def _point(mass, r, q, qd, t):
    v = _time_derivative(r, q, qd, t)
    return 0.5 * mass * ca.dot(v, v)


def piston_travel(cyl, gamma):
    """Crank-pin position in the cylinder's plane and piston distance from the crank axis.

    Returns ``(pin, x, n)``: the pin (frame coordinates relative to D, without the axial
    offset), the piston's distance along the cylinder axis, and the axis direction
    ``n = (0, sin beta, cos beta)``.
    """
    gp = gamma + cyl.phase_deg * DEG
    beta = cyl.bank_deg * DEG
    l, l2 = cyl.crank_radius, cyl.conrod_length
    pin = ca.vertcat(0, l * ca.cos(gp), l * ca.sin(gp))
    n = ca.vertcat(0, ca.sin(beta), ca.cos(beta))
    along = l * ca.sin(gp + beta)
    across = l * ca.cos(gp + beta)
    x = along + ca.sqrt(l2**2 - across**2)
    return pin, x, n


def rotor_reference(axis):
    """Unit vector normal to the unit ``axis`` from which a rotor's angle is measured at
    zero angle: e2 projected on the rotor's plane, or e3 projected when the axis is within
    45 deg of e2 (for a rotor along e1 this is the crank's convention: angle 0 along e2,
    90 deg along e3)."""
    e2 = ca.vertcat(0, 1, 0) - axis[1] * axis
    e3 = ca.vertcat(0, 0, 1) - axis[2] * axis
    ref = ca.if_else(axis[1] ** 2 < 0.5, e2, e3)
    return ref / ca.norm_2(ref)


def unbalance_offset(rot, ub, gamma):
    """Frame-axes vector from a rotor's ``position`` to its unbalance mass ``ub`` (one of
    :meth:`~enginemount.plant.engine.Rotor.unbalances`) at crank angle ``gamma``:
    ``axial`` along the axis plus ``radius`` along :func:`rotor_reference` turned by the
    rotor's angle plus ``ub.phase_deg`` about its axis."""
    a = _vec(rot.axis)
    a = a / ca.norm_2(a)
    angle = rot.speed_ratio * gamma + (rot.phase_deg + ub.phase_deg) * DEG
    return ub.axial * a + ub.radius * ca.mtimes(rot_axis(a, angle), rotor_reference(a))


def counterweight_offset(cyl, gamma):
    """Frame-axes vector from D (without the axial offset) to a cylinder's counterweight:
    its ``radius`` opposite the crank pin of :func:`piston_travel`."""
    gp = gamma + cyl.phase_deg * DEG
    return -cyl.counterweight.radius * ca.vertcat(0, ca.cos(gp), ca.sin(gp))


def kinetic_energy(plant: Plant, q, qd, t):
    """Exact kinetic energy of the engine (SX) at configuration ``q``, velocity ``qd``."""
    e = plant.engine
    u, phi = q[0:3], q[3:6]
    R = frame_rotation(phi)
    gamma = crank_angle(plant, t)

    T = _rigid_body(e.frame.mass, _inertia(e.frame.inertia), R, u, q, qd, t)

    cr = e.crankshaft
    s = _vec(cr.axis_offset)
    RB = ca.mtimes(R, rot_x(gamma))
    r_DB = ca.mtimes(rot_x(gamma), ca.vertcat(0, cr.unbalance_radius, 0))
    T += _rigid_body(cr.mass, _inertia(cr.inertia), RB, u + ca.mtimes(R, s + r_DB), q, qd, t)

    for cyl in e.cylinders:
        pin, x, n = piston_travel(cyl, gamma)
        axial = ca.vertcat(cyl.offset, 0, 0)
        m1, m2 = cyl.rod_split()
        T += _point(m1, u + ca.mtimes(R, s + axial + pin), q, qd, t)
        T += _point(cyl.piston_mass + m2, u + ca.mtimes(R, s + axial + x * n), q, qd, t)
        if cyl.counterweight is not None:
            r_cw = s + axial + counterweight_offset(cyl, gamma)
            T += _point(cyl.counterweight.mass, u + ca.mtimes(R, r_cw), q, qd, t)

    for rot in e.rotors:
        a = _vec(rot.axis)
        a = a / ca.norm_2(a)
        Rr = ca.mtimes(R, rot_axis(a, rot.speed_ratio * gamma + rot.phase_deg * DEG))
        T += _rigid_body(rot.mass, _inertia(rot.inertia), Rr, u + ca.mtimes(R, _vec(rot.position)),
                         q, qd, t)
        for ub in rot.unbalances():
            r_u = _vec(rot.position) + unbalance_offset(rot, ub, gamma)
            T += _point(ub.mass, u + ca.mtimes(R, r_u), q, qd, t)
    return T


def mount_point_displacement(position, q):
    """Exact displacement ``u + (R(phi) - I) r`` of the frame point ``r``."""
    r = _vec(position)
    return q[0:3] + ca.mtimes(frame_rotation(q[3:6]) - ca.SX.eye(3), r)


def potential_energy_gravity(plant: Plant, q, t):
    """Gravity potential ``sum m g z`` of all bodies (SX)."""
    e = plant.engine
    u, phi = q[0:3], q[3:6]
    R = frame_rotation(phi)
    gamma = crank_angle(plant, t)
    g = plant.gravity
    z = lambda r: r[2]  # noqa: E731
    cr = e.crankshaft
    s = _vec(cr.axis_offset)
    r_DB = ca.mtimes(rot_x(gamma), ca.vertcat(0, cr.unbalance_radius, 0))
    V = e.frame.mass * g * z(u) + cr.mass * g * z(u + ca.mtimes(R, s + r_DB))
    for cyl in e.cylinders:
        pin, x, n = piston_travel(cyl, gamma)
        axial = ca.vertcat(cyl.offset, 0, 0)
        m1, m2 = cyl.rod_split()
        V += m1 * g * z(u + ca.mtimes(R, s + axial + pin))
        V += (cyl.piston_mass + m2) * g * z(u + ca.mtimes(R, s + axial + x * n))
        if cyl.counterweight is not None:
            r_cw = s + axial + counterweight_offset(cyl, gamma)
            V += cyl.counterweight.mass * g * z(u + ca.mtimes(R, r_cw))
    for rot in e.rotors:
        V += rot.mass * g * z(u + ca.mtimes(R, _vec(rot.position)))
        for ub in rot.unbalances():
            r_u = _vec(rot.position) + unbalance_offset(rot, ub, gamma)
            V += ub.mass * g * z(u + ca.mtimes(R, r_u))
    return V


class ConsistentFormulation:
    """M, D, K, F from the second-order expansion of the kinetic energy.

    Parameters
    ----------
    geometric_stiffness : bool
        Add the second-order terms of the gravity potential of every body and of the
        mounts' preload (the static mount forces acting through the second-order
        displacement of the mount points). Off by default.
    """

    name = "consistent"

    def __init__(self, geometric_stiffness: bool = False):
        self.geometric_stiffness = geometric_stiffness

    def inertial_terms(self, plant: Plant, t):
        q = ca.SX.sym("q", 6)
        qd = ca.SX.sym("qd", 6)
        z = ca.vertcat(qd, q)
        T = kinetic_energy(plant, q, qd, t)
        H, g = ca.hessian(T, z)

        def at0(expr):
            return ca.substitute(expr, ca.vertcat(q, qd), ca.SX.zeros(12))

        H0, g0 = at0(H), at0(g)
        M = H0[0:6, 0:6]
        N = H0[0:6, 6:12]
        Kc = H0[6:12, 6:12]
        a, b = g0[0:6], g0[6:12]
        dM = ca.jacobian(ca.vec(M), t).reshape((6, 6))
        dN = ca.jacobian(ca.vec(N), t).reshape((6, 6))
        F = b - ca.jacobian(a, t)
        D = dM + N - N.T
        K = dN - Kc
        V = potential_energy_gravity(plant, q, t)
        HV, gV = ca.hessian(V, q)
        # The weight of the moving masses has a small periodic part (the crank pins move
        # sideways); the static load is its mean over one period (24 crank angles, exact
        # for the trigonometric terms up to order 23).
        samples = 24
        period = 1 / plant.speed_hz
        gV0 = at0(gV)
        F_static = -sum(ca.substitute(gV0, t, k * period / samples)
                        for k in range(samples)) / samples
        if self.geometric_stiffness:
            K = K + at0(HV) + self._preload_stiffness(plant, q, F_static)
        return {"M": M, "D_inertial": D, "K_inertial": K, "F": F, "F_static": F_static,
                "N": N, "Kc": Kc}

    @staticmethod
    def _preload_stiffness(plant: Plant, q, F_static):
        """Hessian of ``sum f0_m . Delta_m(q)``: the static mount forces ``f0 = k T q_s``
        (``K_mounts q_s = F_static``) through the exact mount-point displacements."""
        mounts = plant.mount_list()
        K_m, _ = assemble(mounts)
        q_s = ca.solve(K_m, F_static)
        V = 0
        for m in mounts:
            f0 = ca.mtimes([ca.diag(ca.vertcat(*m.stiffness.as_list())),
                            displacement_map(m.position), q_s])
            V += ca.dot(f0, mount_point_displacement(m.position, q))
        H, _ = ca.hessian(V, q)
        return ca.substitute(H, q, ca.SX.zeros(6))
