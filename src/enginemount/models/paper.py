"""The seed paper's closed forms, eqs 12-24 (``formulation: paper``).

Written entry by entry from a clean transcription of the paper's equations (kept with
the project's shared material, outside this repository), with its symbols. Kept for
reproduction: the crank's angular velocity ignores the tilt of the spin axis and
``G(t)`` keeps half of the Lagrange terms, so the equations are not a consistent
linearisation (``docs/formulations.md`` gives the numbers).

Choices where the transcription is silent:

* the unbalance force uses the crank angle ``gamma = omega t + phi0`` (it rotates
  with the crank); the paper writes ``omega t`` with ``phi0 = 0``;
* the paper's Remark 1 leaves gas forces out; with ``engine.gas`` they are added to F by
  :func:`enginemount.models.base.build_model` for every formulation alike
  (:mod:`enginemount.models.gas`);
* gravity goes to ``F_static`` only, not to the periodic ``F``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.plant.engine import Plant, crank_angle

__all__ = ["PaperFormulation", "piston_kinematics", "crank_inertia_ground"]


def piston_kinematics(plant: Plant, t):
    """Per cylinder: height ``h_i`` above A (m), speed ``d_i`` (m/s) and
    acceleration ``dd_i = dv_Gr_i/dt`` (m/s^2), eqs 12-13; and ``a1_i = s1 + f_i``."""
    e = plant.engine
    s1, _, s3 = e.crankshaft.axis_offset.as_list()
    omega = 2 * np.pi * plant.speed_hz
    gamma = crank_angle(plant, t)
    out = []
    for cyl in e.cylinders:
        l, l2 = cyl.crank_radius, cyl.conrod_length
        gp = gamma + cyl.phase_deg * (np.pi / 180)
        sin_d = (l / l2) * ca.cos(gp)
        cos_d = ca.sqrt(1 - sin_d**2)
        h = s3 + l * ca.sin(gp) + l2 * cos_d
        d = l * omega * ca.cos(gp) + l * omega * ca.sin(gp) * sin_d / cos_d
        dd = ca.jacobian(d, t)
        out.append((cyl.piston_mass, s1 + cyl.offset, h, d, dd))
    return out


def crank_inertia_ground(J, gamma):
    """``JB(t)`` components in ground axes (eqs 4-7) from ``JB0`` = ``J`` (Inertia)."""
    c, s = ca.cos(gamma), ca.sin(gamma)
    s2, c2 = ca.sin(2 * gamma), ca.cos(2 * gamma)
    return {
        "22": J.yy * c**2 + J.zz * s**2 - J.yz * s2,
        "23": 0.5 * (J.yy - J.zz) * s2 + J.yz * c2,
        "33": J.yy * s**2 + J.zz * c**2 + J.yz * s2,
        "12": J.xy * c - J.xz * s,
        "13": J.xy * s + J.xz * c,
    }


class PaperFormulation:
    """Closed-form M(t), D(t) and F(t) of the paper (eqs 18, 19, 24)."""

    name = "paper"

    def inertial_terms(self, plant: Plant, t):
        e = plant.engine
        mA, JA = e.frame.mass, e.frame.inertia
        mB, J = e.crankshaft.mass, e.crankshaft.inertia
        s1, s2, s3 = e.crankshaft.axis_offset.as_list()
        r = e.crankshaft.unbalance_radius
        omega = 2 * np.pi * plant.speed_hz
        g = crank_angle(plant, t)
        pk = piston_kinematics(plant, t)

        Mp = sum(mp for mp, *_ in pk)
        A = sum(mp * h for mp, _, h, _, _ in pk)
        B = sum(mp * d for mp, _, _, d, _ in pk)
        P = sum(mp * h**2 for mp, _, h, _, _ in pk)
        E = sum(mp * h * d for mp, _, h, d, _ in pk)
        S = sum(mp * a1 for mp, a1, *_ in pk)
        U = sum(mp * a1**2 for mp, a1, *_ in pk)
        W = sum(mp * a1 * h for mp, a1, h, _, _ in pk)
        L = sum(mp * a1 * d for mp, a1, _, d, _ in pk)

        JB = crank_inertia_ground(J, g)
        dJB = {k: ca.jacobian(v, t) for k, v in JB.items()}

        M = ca.SX.zeros(6, 6)
        m_tot = mA + mB + Mp
        M[0, 0] = M[1, 1] = M[2, 2] = m_tot
        M[0, 4] = mB * s3 + A
        M[0, 5] = -mB * s2 - Mp * s2
        M[1, 3] = -mB * s3 - A
        M[1, 5] = mB * s1 + S
        M[2, 3] = mB * s2 + Mp * s2
        M[2, 4] = -mB * s1 - S
        M[3, 3] = JA.xx + mB * (s3**2 + s2**2) + P + Mp * s2**2
        M[3, 4] = JA.xy - mB * s1 * s2 - S * s2
        M[3, 5] = JA.xz - mB * s1 * s3 - W
        M[4, 4] = JA.yy + mB * (s3**2 + s1**2) + JB["22"] + P + U
        M[4, 5] = JA.yz - mB * s2 * s3 + JB["23"] - A * s2
        M[5, 5] = JA.zz + mB * (s1**2 + s2**2) + JB["33"] + Mp * s2**2 + U
        M = ca.triu(M) + ca.triu(M, False).T

        D0 = ca.SX.zeros(6, 6)
        D0[0, 4] = D0[4, 0] = B
        D0[1, 3] = D0[3, 1] = -B
        D0[3, 3] = 2 * E
        D0[3, 5] = D0[5, 3] = -L
        D0[4, 4] = dJB["22"] + 2 * E
        D0[4, 5] = D0[5, 4] = dJB["23"] - s2 * B
        D0[5, 5] = dJB["33"]

        sg2, cg2 = ca.sin(2 * g), ca.cos(2 * g)
        G5_12 = 0.5 * sg2 * (J.yy - J.zz) + J.yz * cg2
        G6_13 = 0.5 * sg2 * (J.zz - J.yy) - J.yz * cg2
        G5_13 = -J.xx + J.yy * ca.sin(g)**2 + J.zz * ca.cos(g)**2 + J.yz * sg2
        G6_12 = J.xx - J.yy * ca.cos(g)**2 - J.zz * ca.sin(g)**2 + J.yz * sg2
        G = ca.SX.zeros(6, 6)
        G[4, 4] = -omega * G5_12
        G[4, 5] = -omega * G5_13
        G[5, 4] = -omega * G6_12
        G[5, 5] = -omega * G6_13

        unb = mB * r * omega**2
        acc = sum(mp * dd for mp, _, _, _, dd in pk)
        half_G5_11 = J.xy * ca.sin(g) + J.xz * ca.cos(g)
        half_G6_11 = -J.xy * ca.cos(g) + J.xz * ca.sin(g)
        F = ca.vertcat(
            0,
            unb * ca.cos(g),
            unb * ca.sin(g) - acc,
            -unb * s3 * ca.cos(g) + unb * s2 * ca.sin(g) - s2 * acc,
            half_G5_11 * omega**2 - dJB["12"] * omega - unb * s1 * ca.sin(g)
            + sum(mp * a1 * dd for mp, a1, _, _, dd in pk),
            half_G6_11 * omega**2 - dJB["13"] * omega + unb * s1 * ca.cos(g),
        )
        F_static = ca.vertcat(0, 0, -m_tot * plant.gravity, 0, 0, 0)
        return {"M": M, "D_inertial": D0 + G, "K_inertial": ca.SX.zeros(6, 6),
                "F": F, "F_static": F_static, "D0": D0, "G": G}
