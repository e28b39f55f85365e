"""The consistent formulation against an independent multibody derivation with
sympy.physics.mechanics (frames, rigid bodies, particles, Lagrange's method).

sympy builds the exact Lagrangian from the bodies' kinematics; Lagrange's equations of its
second-order expansion about ``q = q' = 0`` (sympy's ``LagrangesMethod``), the linearised
equations ``MM(t) q'' = f(q, q', t)``, give ``M = MM``, ``D = -df/dq'``, ``K = -df/dq``
and ``F = f(0, 0, t)``, which must equal the CasADi model (without the mounts, which are
tested against eq 22 elsewhere) to round-off.
"""

import numpy as np
import pytest
import sympy as sp
from sympy.physics.mechanics import (
    LagrangesMethod,
    Lagrangian,
    Particle,
    Point,
    ReferenceFrame,
    RigidBody,
    dynamicsymbols,
    inertia,
)

from enginemount import PeriodicSystem, floquet
from enginemount.models import ConsistentFormulation, build_model
from enginemount.plant.engine import (
    Crankshaft,
    Cylinder,
    Damping3,
    Direction3,
    Engine,
    Frame,
    Inertia,
    Mount,
    Plant,
    Rotor,
    Stiffness3,
    Vector3,
)

SPEED = 7.0   # Hz


def small_engine():
    """Offsets, products of inertia, an inclined cylinder with a con-rod, a balance shaft."""
    eng = Engine(
        Frame(420.0, Inertia(30.0, 45.0, 52.0, 1.5, -2.0, 0.8)),
        Crankshaft(35.0, Inertia(1.1, 3.2, 2.1, 0.15, -0.1, 0.25), Vector3(0.04, -0.03, -0.08),
                   0.012, 20.0),
        (Cylinder(1.3, 0.09, 0.0, 0.045, 0.15, 15.0, 0.6, 0.04),
         Cylinder(1.1, -0.09, 180.0, 0.045, 0.15, -30.0, 0.5, 0.05)),
        (Rotor(6.0, Inertia(0.02, 0.05, 0.06, 0.0, 0.003, 0.0), Vector3(0.0, 0.12, -0.1),
               Direction3(1.0, 0.0, 0.0), -2.0, 30.0),),
    )
    mounts = tuple(Mount(Vector3(x, y, -0.18), Stiffness3(2.0e5, 1.5e5, 3.0e5),
                         Damping3(120.0, 90.0, 150.0))
                   for x, y in ((0.25, 0.18), (0.25, -0.2), (-0.28, 0.18), (-0.26, -0.19)))
    return Plant(eng, mounts, SPEED, 9.81)


def sympy_linearisation(plant):
    """M, D, K as lambdas of t, and F(t), from sympy.physics.mechanics."""
    e = plant.engine
    t = dynamicsymbols._t
    q = dynamicsymbols("u1 u2 u3 phi1 phi2 phi3")
    qd = [x.diff(t) for x in q]
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)
    A = ReferenceFrame("A")
    A.orient_body_fixed(N, (q[3], q[4], q[5]), "123")
    Ao = O.locatenew("Ao", q[0] * N.x + q[1] * N.y + q[2] * N.z)
    Ao.set_vel(N, Ao.pos_from(O).dt(N))

    def J(frame, I):
        return inertia(frame, I.xx, I.yy, I.zz, I.xy, I.yz, I.xz)

    bodies = [RigidBody("frame", Ao, A, e.frame.mass, (J(A, e.frame.inertia), Ao))]
    omega = 2 * sp.pi * plant.speed_hz
    cr = e.crankshaft
    gamma = omega * t + sp.rad(cr.initial_angle_deg)
    B = ReferenceFrame("B")
    B.orient_axis(A, A.x, gamma)
    s = cr.axis_offset
    D = Ao.locatenew("D", s.x * A.x + s.y * A.y + s.z * A.z)
    Bc = D.locatenew("Bc", cr.unbalance_radius * (sp.cos(gamma) * A.y + sp.sin(gamma) * A.z))
    Bc.set_vel(N, Bc.pos_from(O).dt(N))
    bodies.append(RigidBody("crank", Bc, B, cr.mass, (J(B, cr.inertia), Bc)))
    for i, c in enumerate(e.cylinders):
        gp = gamma + sp.rad(c.phase_deg)
        beta = sp.rad(c.bank_deg)
        l, l2 = c.crank_radius, c.conrod_length
        pin = D.locatenew(f"pin{i}", c.offset * A.x + l * sp.cos(gp) * A.y + l * sp.sin(gp) * A.z)
        across = l * sp.cos(gp + beta)
        x = l * sp.sin(gp + beta) + sp.sqrt(l2**2 - across**2)
        n = sp.sin(beta) * A.y + sp.cos(beta) * A.z
        pis = D.locatenew(f"piston{i}", c.offset * A.x + x * n)
        for pt in (pin, pis):
            pt.set_vel(N, pt.pos_from(O).dt(N))
        m2 = c.conrod_mass * c.conrod_cg / c.conrod_length
        bodies.append(Particle(f"m1_{i}", pin, c.conrod_mass - m2))
        bodies.append(Particle(f"mp_{i}", pis, c.piston_mass + m2))
    for i, r in enumerate(e.rotors):
        a = np.array(r.axis.as_list()) / np.linalg.norm(r.axis.as_list())
        F = ReferenceFrame(f"R{i}")
        F.orient_axis(A, a[0] * A.x + a[1] * A.y + a[2] * A.z,
                      r.speed_ratio * gamma + sp.rad(r.phase_deg))
        c = Ao.locatenew(f"rc{i}", r.position.x * A.x + r.position.y * A.y + r.position.z * A.z)
        c.set_vel(N, c.pos_from(O).dt(N))
        bodies.append(RigidBody(f"rotor{i}", c, F, r.mass, (J(F, r.inertia), c)))

    # Lagrange's equations of the Lagrangian's second-order Taylor expansion about
    # q = q' = 0 are exactly the linearised equations (terms of third and higher order in
    # q, q' give only nonlinear terms); the expansion is taken along q = e s, q' = e v in
    # the plain symbols s, v: L(0) + e dL/de(0) + e^2/2 d2L/de2(0). Forming the equations
    # of the full Lagrangian first and linearising them took four times as long.
    sq, sd = sp.symbols("sq0:6"), sp.symbols("sd0:6")
    e = sp.Symbol("e")
    L = Lagrangian(N, *bodies)
    Le = L.xreplace({a: e * b for a, b in zip(qd, sd, strict=True)}).xreplace(
        {a: e * b for a, b in zip(q, sq, strict=True)})
    d1 = Le.diff(e)
    L2 = d1.xreplace({e: 0}) + d1.diff(e).xreplace({e: 0}) / 2
    L2 = L2.xreplace(dict(zip(sd, qd, strict=True))).xreplace(dict(zip(sq, q, strict=True)))
    LM = LagrangesMethod(L2, q)
    LM.form_lagranges_equations()

    def plain(expr):
        # q and q' as plain symbols (q' first, so that replacing q does not reach into it)
        return expr.xreplace(dict(zip(qd, sd, strict=True))).xreplace(
            dict(zip(q, sq, strict=True)))

    MM, f = plain(LM.mass_matrix), plain(LM.forcing)     # f is linear in q, q'
    zero = {v: 0 for v in (*sq, *sd)}
    ts = sp.Symbol("ts")
    out = {}
    for name, expr in (("M", MM.xreplace(zero)), ("D", -f.jacobian(sd).xreplace(zero)),
                       ("K", -f.jacobian(sq).xreplace(zero)), ("F", f.xreplace(zero))):
        out[name] = sp.lambdify(ts, expr.subs(t, ts), "numpy")
    return out


def mount_matrices(model):
    p = model.parameters.values
    return (np.array(model.functions["K_mounts"](p)), np.array(model.functions["C_mounts"](p)))


@pytest.fixture(scope="module")
def both():
    plant = small_engine()
    return plant, build_model(plant, ConsistentFormulation()), sympy_linearisation(plant)


def test_matrices_match_sympy_mechanics(both):
    plant, model, ref = both
    s = model.system()
    Km, Cm = mount_matrices(model)
    for tt in np.linspace(0, s.period, 5, endpoint=False) + 0.0037:
        c = s.evaluate([tt])
        M, D, K, F = (np.array(ref[k](tt), dtype=float) for k in ("M", "D", "K", "F"))
        scale = np.abs(M).max()
        np.testing.assert_allclose(c.M[0], M, atol=1e-12 * scale)
        np.testing.assert_allclose(c.D[0] - Cm, D, atol=1e-11 * np.abs(D).max())
        np.testing.assert_allclose(c.K[0] - Km, K, atol=1e-11 * max(np.abs(K).max(), 1.0))
        np.testing.assert_allclose(c.F[0], F.ravel(), atol=1e-11 * np.abs(F).max())


def test_multipliers_match_sympy_mechanics(both):
    plant, model, ref = both
    s = model.system()
    Km, Cm = mount_matrices(model)
    ref_sys = PeriodicSystem(M=lambda t: ref["M"](t), D=lambda t: np.array(ref["D"](t)) + Cm,
                             K=lambda t: np.array(ref["K"](t)) + Km, period=s.period)
    a = floquet(s, steps=400)
    b = floquet(ref_sys, steps=400)
    np.testing.assert_allclose(a.monodromy, b.monodromy, atol=1e-9)
    assert np.abs(a.multipliers - b.multipliers).max() < 1e-9
