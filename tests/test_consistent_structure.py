"""Structure of the consistent formulation: what a Lagrangian linearisation must obey."""

import numpy as np
import pytest

from enginemount import PeriodicSystem, floquet
from enginemount.models import ConsistentFormulation, PaperFormulation, build_model
from enginemount.models.sdof import sdof_system
from enginemount.plant.engine import Crankshaft, Engine, Inertia, Plant, Vector3, table1_plant

CONSISTENT = ConsistentFormulation()


def crank_only(jb33=5667.0, speed=4.0):
    """Table 1 frame, crank and mounts, no pistons, A at D."""
    p = table1_plant(jb33, speed)
    cr = p.engine.crankshaft
    eng = Engine(p.engine.frame, Crankshaft(cr.mass, cr.inertia, Vector3(0.0, 0.0, 0.0), 0.0, 0.0),
                 ())
    return Plant(eng, p.mounts, speed, 9.81)


def test_symmetric_part_of_D_is_dM_dt():
    s = build_model(table1_plant(5667.0, 5.5), CONSISTENT).system()
    h = 1e-6
    for t in (0.01, 0.05, 0.12):
        c = s.evaluate([t - h, t, t + h])
        dM = (c.M[2] - c.M[0]) / (2 * h)
        sym = 0.5 * (c.D[1] + c.D[1].T)
        np.testing.assert_allclose(sym, dM, atol=1e-6 * np.abs(dM).max())


def test_tilt_block_skew_part_is_crank_gyroscopic_term():
    plant = crank_only()
    s = build_model(plant, CONSISTENT).system()
    w = 2 * np.pi * plant.speed_hz
    J11 = plant.engine.crankshaft.inertia.xx
    for t in (0.0, 0.03, 0.11):
        D = s.evaluate([t]).D[0]
        skew = 0.5 * (D - D.T)
        np.testing.assert_allclose(skew[3:6, 3:6],
                                   J11 * w * np.array([[0, 0, 0], [0, 0, 1], [0, -1, 0]]),
                                   atol=1e-9 * J11 * w)


def test_undamped_multipliers_reciprocal_and_liouville():
    """Lagrangian and undamped: X(T) is symplectic-like, det X = 1, pairs b, 1/b."""
    r = floquet(build_model(table1_plant(5667.0, 5.36), CONSISTENT).system(), accuracy=1e-9)
    assert abs(r.trace_integral) < 1e-9
    assert abs(np.linalg.det(r.monodromy) - 1) < 1e-8
    for b in r.multipliers:
        assert np.min(np.abs(r.multipliers - 1 / b)) < 1e-7


def test_sdof_reduces_to_time_derivative_form():
    """Only q5: M55 = JA22 + JB22(t), D55 = dJB22/dt, K55 = mounts: d/dt[M55 q5'] + K55 q5 = 0."""
    plant = crank_only()
    model = build_model(plant, CONSISTENT)
    s = model.system()
    w = 2 * np.pi * plant.speed_hz
    J = plant.engine.crankshaft.inertia
    t = np.linspace(0, s.period, 9)
    c = s.evaluate(t)
    JB22 = J.yy * np.cos(w * t) ** 2 + J.zz * np.sin(w * t) ** 2
    np.testing.assert_allclose(c.M[:, 4, 4], 17100.0 + JB22, rtol=1e-13)
    np.testing.assert_allclose(c.D[:, 4, 4], w * (J.zz - J.yy) * np.sin(2 * w * t),
                               atol=1e-9 * w * J.yy)
    Km = np.array(model.functions["K_mounts"](model.parameters.values))
    np.testing.assert_allclose(c.K[:, 4, 4], Km[4, 4], rtol=1e-13)


@pytest.mark.parametrize("speed", [2.0, 3.1, 4.0])
def test_sdof_chart_equation_matches_engine_reduction(speed):
    """The q5 row of the engine model, alone, has the multipliers of the consistent eq 29."""
    plant = crank_only(speed=speed)
    model = build_model(plant, CONSISTENT)
    s = model.system()
    Km = np.array(model.functions["K_mounts"](model.parameters.values))
    one = PeriodicSystem(M=lambda t: s.evaluate([t]).M[0, 4:5, 4:5],
                         D=lambda t: s.evaluate([t]).D[0, 4:5, 4:5],
                         K=Km[4:5, 4:5], period=s.period / 2)
    J = plant.engine.crankshaft.inertia
    I0 = 17100.0 + J.yy
    eps = (J.yy - J.zz) / I0
    delta = Km[4, 4] / I0 / (2 * np.pi * speed) ** 2
    a = floquet(one, accuracy=1e-9)
    b = floquet(sdof_system(delta, eps, "consistent"), accuracy=1e-9)
    assert np.abs(np.sort_complex(a.multipliers) - np.sort_complex(b.multipliers)).max() < 1e-7


def test_consistent_and_paper_mass_matrices_differ_only_by_crank_roll_inertia():
    """With r = 0 the two M(t) differ only in M44: the paper's crank angular velocity has
    no phi1' component, so its polar inertia JB0_11 is missing there."""
    plant = table1_plant(5667.0, 5.5)
    a = build_model(plant, CONSISTENT).system().evaluate([0.0, 0.07])
    b = build_model(plant, PaperFormulation()).system().evaluate([0.0, 0.07])
    diff = a.M - b.M
    expected = np.zeros((6, 6))
    expected[3, 3] = plant.engine.crankshaft.inertia.xx
    np.testing.assert_allclose(diff, np.broadcast_to(expected, diff.shape), atol=1e-9)


def test_product_of_inertia_gives_forcing():
    """An inclined crank principal axis (JB0_12 != 0) forces pitch and yaw at 1x."""
    p = crank_only(8500.0, 5.0)
    cr = p.engine.crankshaft
    J = Inertia(cr.inertia.xx, cr.inertia.yy, cr.inertia.zz, 40.0, 0.0, 0.0)
    eng = Engine(p.engine.frame, Crankshaft(cr.mass, J, cr.axis_offset, 0.0, 0.0), ())
    s = build_model(Plant(eng, p.mounts, 5.0, 9.81), CONSISTENT).system()
    t = np.linspace(0, s.period, 64, endpoint=False)
    F = s.evaluate(t).F
    assert np.abs(F[:, :3]).max() < 1e-9
    w = 2 * np.pi * 5.0
    amp = np.abs(np.fft.rfft(F[:, 4]))[1] * 2 / t.size
    assert amp == pytest.approx(40.0 * w**2, rel=1e-9)


def test_mount_preload_geometric_stiffness_is_minus_mgH():
    """Mounts a height H below the centre of mass carry the weight m g; tilting the frame
    moves their (vertical) preload forces sideways by H phi: rocking stiffness -m g H in
    roll and pitch, nothing else (the classic inverted-pendulum reduction)."""
    plant = crank_only(8500.0, 5.0)
    a = build_model(plant, ConsistentFormulation(geometric_stiffness=True)).system()
    b = build_model(plant, CONSISTENT).system()
    dK = a.evaluate([0.013]).K[0] - b.evaluate([0.013]).K[0]
    m = plant.engine.frame.mass + plant.engine.crankshaft.mass
    H = plant.mounts.height
    expected = np.diag([0, 0, 0, -m * 9.81 * H, -m * 9.81 * H, 0])
    np.testing.assert_allclose(dK, expected, atol=1e-9 * m * 9.81 * H)
