"""The paper formulation against its transcribed equations and physical facts."""

import casadi as ca
import numpy as np
import pytest

from enginemount import floquet
from enginemount.models import PaperFormulation, build_model
from enginemount.models.paper import piston_kinematics
from enginemount.models.sdof import sdof_system
from enginemount.plant.engine import (
    Crankshaft,
    Damping3,
    Engine,
    Frame,
    Inertia,
    Mount,
    Plant,
    Stiffness3,
    SymmetricMounts,
    Vector3,
    table1_plant,
)
from enginemount.plant.mounts import assemble
from reference_adaptive import monodromy_adaptive


def eq22(k1, k2, k3, A1, A2, H):
    K = np.zeros((6, 6))
    K[0, 0] = 4 * k3
    K[0, 4] = K[4, 0] = -4 * k3 * H
    K[1, 1] = 4 * k2
    K[1, 3] = K[3, 1] = 4 * k2 * H
    K[2, 2] = 4 * k1
    K[3, 3] = 4 * (k2 * H**2 + k1 * A1**2)
    K[4, 4] = 4 * (k1 * A2**2 + k3 * H**2)
    K[5, 5] = 4 * k2 * A2**2 + 4 * k3 * A1**2
    return K


@pytest.mark.parametrize("seed", range(5))
def test_mount_assembly_gives_eq22(seed):
    rng = np.random.default_rng(seed)
    k1, k2, k3, A1, A2, H = rng.uniform(0.1, 3.0, size=6)
    layout = SymmetricMounts(A2, A1, H, Stiffness3(k3, k2, k1), Damping3(0, 0, 0))
    K, _ = assemble(layout.expand())
    np.testing.assert_allclose(np.array(ca.DM(K)), eq22(k1, k2, k3, A1, A2, H),
                               rtol=1e-14, atol=1e-14)


def test_mount_assembly_symbolic_eq22():
    """The same identity with every input a symbol: the difference simplifies to 0."""
    k1, k2, k3, A1, A2, H = (ca.SX.sym(n) for n in ("k1", "k2", "k3", "A1", "A2", "H"))
    layout = SymmetricMounts(A2, A1, H, Stiffness3(k3, k2, k1), Damping3(0, 0, 0))
    K, _ = assemble(layout.expand())
    f = ca.Function("dK", [ca.vertcat(k1, k2, k3, A1, A2, H)], [K])
    rng = np.random.default_rng(7)
    for _ in range(5):
        v = rng.uniform(-2, 2, size=6)
        np.testing.assert_allclose(np.array(f(v)), eq22(*v), rtol=1e-14, atol=1e-13)


def test_damping_assembly_uses_dashpots():
    m = Mount(Vector3(0.3, -0.2, -0.5), Stiffness3(1.0, 2.0, 3.0), Damping3(4.0, 5.0, 6.0))
    K, C = assemble((m,))
    m2 = Mount(m.position, Stiffness3(4.0, 5.0, 6.0), Damping3(0, 0, 0))
    K2, _ = assemble((m2,))
    np.testing.assert_allclose(np.array(ca.DM(C)), np.array(ca.DM(K2)))
    assert np.all(np.linalg.eigvalsh(np.array(ca.DM(K))) > -1e-12)


def general_plant():
    """Offsets, products of inertia, unequal pistons: exercises every term."""
    from enginemount.plant.engine import Cylinder
    eng = Engine(Frame(900.0, Inertia(80.0, 120.0, 140.0, 3.0, -2.0, 1.5)),
                 Crankshaft(60.0, Inertia(2.0, 9.0, 6.0, 0.4, -0.3, 0.7), Vector3(0.05, 0.02, -0.1),
                            0.01, 15.0),
                 (Cylinder(1.2, 0.2, 0.0, 0.05, 0.16, 0.0, 0.0, 0.0),
                  Cylinder(0.9, -0.2, 180.0, 0.05, 0.16, 0.0, 0.0, 0.0)))
    mounts = tuple(Mount(Vector3(x, y, -0.2), Stiffness3(3e5, 2e5, 4e5), Damping3(300, 200, 400))
                   for x, y in ((0.3, 0.2), (0.3, -0.25), (-0.35, 0.2), (-0.3, -0.2)))
    return Plant(eng, mounts, 25.0, 9.81)


@pytest.mark.parametrize("plant", [table1_plant(5667.0), general_plant()])
def test_D0_is_time_derivative_of_M(plant):
    model = build_model(plant, PaperFormulation())
    sym = model.parameters.symbolic
    t = ca.SX.sym("t")
    terms = PaperFormulation().inertial_terms(sym, t)
    f = ca.Function("chk", [t, model.parameters.symbols],
                    [terms["D0"] - ca.jacobian(ca.vec(terms["M"]), t).reshape((6, 6))])
    for tt in np.linspace(0, 0.1, 7):
        assert np.abs(np.array(f(tt, model.parameters.values))).max() < 1e-9


def test_piston_speed_is_derivative_of_height():
    plant = general_plant()
    model = build_model(plant, PaperFormulation())
    t = ca.SX.sym("t")
    pk = piston_kinematics(model.parameters.symbolic, t)
    f = ca.Function("chk", [t, model.parameters.symbols],
                    [ca.vertcat(*[d - ca.jacobian(h, t) for _, _, h, d, _ in pk])])
    for tt in np.linspace(0, 0.04, 5):
        assert np.abs(np.array(f(tt, model.parameters.values))).max() < 1e-12


def test_mass_matrix_symmetric_positive_definite():
    model = build_model(general_plant(), PaperFormulation())
    s = model.system()
    c = s.evaluate(np.linspace(0, s.period, 17))
    assert np.allclose(c.M, c.M.transpose(0, 2, 1))
    assert np.all(np.linalg.eigvalsh(c.M) > 0)


def test_sdof_reduction_is_eq29():
    """With no pistons and A at D, the (5, 5) entries are eq 27 with eps of eq 28."""
    plant = table1_plant(5667.0)
    plant = Plant(Engine(plant.engine.frame, plant.engine.crankshaft, ()),
                  plant.mounts, 3.0, 9.81)
    model = build_model(plant, PaperFormulation())
    s = model.system()
    t = np.linspace(0, s.period, 11)
    c = s.evaluate(t)
    JA22, J22, J33 = 17100.0, 8500.0, 5667.0
    eps = (J22 - J33) / (JA22 + J22)
    w = 2 * np.pi * 3.0
    np.testing.assert_allclose(c.M[:, 4, 4] / (JA22 + J22), 1 - eps * np.sin(w * t) ** 2,
                               rtol=1e-13)
    np.testing.assert_allclose(c.D[:, 4, 4] / (JA22 + J22), -1.5 * eps * w * np.sin(2 * w * t),
                               atol=1e-12)


def test_heave_multipliers_are_analytic():
    """Heave is decoupled in Table 1: multipliers exp(+-i 2 pi f_z / f)."""
    f = 5.5
    r = floquet(build_model(table1_plant(5667.0, f), PaperFormulation()).system())
    fz = np.sqrt(4 * 0.206e7 / (12200 + 4100 + 6 * 81)) / (2 * np.pi)
    target = np.exp(1j * 2 * np.pi * fz / f)
    assert np.min(np.abs(r.multipliers - target)) < 1e-8
    assert np.min(np.abs(r.multipliers - target.conjugate())) < 1e-8


def test_rk4_monodromy_matches_adaptive_integrator():
    model = build_model(general_plant(), PaperFormulation())
    s = model.system()
    r = floquet(s, accuracy=1e-9)

    b = np.linalg.eigvals(monodromy_adaptive(s, rtol=1e-12, atol=1e-14))
    err = max(np.min(np.abs(r.multipliers - bi)) for bi in b)
    assert err < 1e-8


def test_kernels_agree_on_engine():
    s = build_model(general_plant(), PaperFormulation()).system()
    a = floquet(s, steps=300, kernel="numpy", method="rk4")
    b = floquet(s, steps=300, kernel="casadi", method="rk4")
    assert np.allclose(a.monodromy, b.monodromy, atol=1e-12)


def test_sdof_chart_structure():
    """eps = 0 is a constant oscillator; inside the first tongue (delta just below 1) it
    is unstable for eps > 0. delta = 1 itself is the tongue's edge: X(T) is a Jordan
    block at -1, whose computed multipliers split by round-off alone (about 1e-8, the
    square root of the error in X) - the conditioning part of the error estimate covers
    that, so it is not called unstable (RK4 without it once said 'unstable', j - 1 = 6e-8)."""
    assert floquet(sdof_system(1.0, 0.0)).stable
    assert floquet(sdof_system(0.99, 0.5)).stability == "unstable"
    assert floquet(sdof_system(0.99, 0.5)).instability_factor > 1.1
    for method in ("gauss16", "rk4"):
        edge = floquet(sdof_system(1.0, 0.5), method=method)
        assert edge.stability == "marginally stable"
        assert np.allclose(edge.multipliers, -1, atol=edge.error_estimate)
        assert 1e-9 < edge.error_estimate < 1e-6
