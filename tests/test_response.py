"""Forced periodic response against independent solutions."""

import dataclasses

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from enginemount import ModelError, PeriodicSystem
from enginemount.models import ConsistentFormulation, PaperFormulation, build_model
from enginemount.plant.engine import Damping3, Direction3, MomentLoad, table1_plant
from enginemount.response.forced import compare, constant_system, forced_response, response_at
from enginemount.response.periodic import periodic_response


def damped_mdof(seed=0, n=3):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    M = A @ A.T + n * np.eye(n)
    B = rng.normal(size=(n, n))
    K = B @ B.T + 2 * np.eye(n)
    C = 0.05 * K + 0.02 * M
    f1, f2 = rng.normal(size=n), rng.normal(size=n)
    return M, C, K, f1, f2


@pytest.mark.parametrize("method, opts", [
    ("collocation", {"scheme": "legendre"}), ("collocation", {"scheme": "radau", "degree": 5}),
    ("shooting", {})])
def test_constant_system_matches_frequency_response(method, opts):
    """q = Re[(K - w^2 M + i w C)^-1 (f1 - i f2) e^{i w t}] for F = f1 cos wt + f2 sin wt."""
    M, C, K, f1, f2 = damped_mdof()
    w = 1.7
    t = ca.SX.sym("t")
    F = ca.DM(f1) * ca.cos(w * t) + ca.DM(f2) * ca.sin(w * t)
    s = PeriodicSystem(M=M, D=C, K=K, F=F, period=2 * np.pi / w, time=t)
    r = periodic_response(s, method, **opts)
    Z = np.linalg.solve(K - w**2 * M + 1j * w * C, f1 - 1j * f2)
    q_ref = np.real(Z[:, None] * np.exp(1j * w * r.t[None, :]))
    scale = np.abs(q_ref).max()
    assert np.abs(r.q - q_ref).max() < 1e-8 * scale
    qdot_ref = np.real(1j * w * Z[:, None] * np.exp(1j * w * r.t))
    assert np.abs(r.qdot - qdot_ref).max() < 1e-7 * w * scale
    assert r.error_estimate < 1e-7
    assert r.stable and not r.warnings


@pytest.fixture(scope="module")
def damped_engine():
    p = table1_plant(5667.0, 6.0)
    cr = p.engine.crankshaft
    p = dataclasses.replace(
        p, engine=dataclasses.replace(p.engine, crankshaft=dataclasses.replace(
            cr, unbalance_radius=0.002)),
        mounts=dataclasses.replace(p.mounts, damping=Damping3(3e4, 3e4, 3e4)))
    return p


@pytest.mark.parametrize("formulation", [ConsistentFormulation(), PaperFormulation()])
def test_time_varying_response_matches_long_integration(damped_engine, formulation):
    """solve_ivp (DOP853) from rest until the transients have decayed: the last period
    equals the periodic solution."""
    model = build_model(damped_engine, formulation)
    s = model.system()
    r = periodic_response(s, "collocation")
    T = s.period

    def rhs(t, x):
        c = s.evaluate([t])
        n = 6
        a = np.linalg.solve(c.M[0], c.F[0] - c.D[0] @ x[n:] - c.K[0] @ x[:n])
        return np.r_[x[n:], a]

    decay = -np.log(np.abs(r.multipliers).max()) / T        # slowest decay rate, 1/s
    periods = int(np.ceil(30 / (decay * T)))                 # e^-30 of the transient left
    sol = solve_ivp(rhs, (0, periods * T), np.zeros(12), method="DOP853", rtol=1e-10,
                    atol=1e-14, t_eval=periods * T + r.t[::8] - T, dense_output=False)
    q_ref = sol.y[:6]
    assert np.abs(r.q[:, ::8] - q_ref).max() < 1e-6 * np.abs(q_ref).max()


def test_collocation_and_shooting_agree(damped_engine):
    s = build_model(damped_engine, ConsistentFormulation()).system()
    a = periodic_response(s, "collocation", intervals=48, degree=5)
    b = periodic_response(s, "shooting")
    scale = np.abs(a.q).max()
    assert np.abs(a.q - b.q).max() < 1e-9 * scale
    assert np.abs(a.qdot - b.qdot).max() < 1e-8 * np.abs(a.qdot).max()


def test_mesh_refinement_estimate_is_not_optimistic(damped_engine):
    s = build_model(damped_engine, ConsistentFormulation()).system()
    ref = periodic_response(s, "collocation", intervals=128, degree=6)
    for degree in (2, 3):
        r = periodic_response(s, "collocation", intervals=8, degree=degree)
        true = np.abs(np.vstack([r.q, r.qdot]) - np.vstack([ref.q, ref.qdot])).max() / \
            np.abs(np.vstack([ref.q, ref.qdot])).max()
        assert true <= r.error_estimate


def test_transmitted_forces_equal_mount_equations(damped_engine):
    """Sum of mount forces = (K_m q + C_m q')[0:3], their moment about A = rows 3:6."""
    model = build_model(damped_engine, ConsistentFormulation())
    r = response_at(model, 6.0)
    v = model.values({"speed_hz": 6.0})
    Km = np.array(model.functions["K_mounts"](v))
    Cm = np.array(model.functions["C_mounts"](v))
    gen = Km @ r.response.q + Cm @ r.response.qdot
    np.testing.assert_allclose(r.forces.total_force, gen[:3], atol=1e-9 * np.abs(gen).max())
    np.testing.assert_allclose(r.forces.total_moment, gen[3:], atol=1e-9 * np.abs(gen).max())
    # one mount by hand: point (A2, A1, -H) = (1.8, 0.72, -1.2), k = 2.06e6, c = 3e4
    x, y, z = 1.8, 0.72, -1.2
    q, qd = r.response.q, r.response.qdot
    u = q[:3] + np.cross(q[3:].T, [x, y, z]).T
    ud = qd[:3] + np.cross(qd[3:].T, [x, y, z]).T
    np.testing.assert_allclose(r.forces.mount_force[0], 2.06e6 * u + 3e4 * ud,
                               atol=1e-9 * np.abs(gen).max())
    assert r.forces.rms.shape == (4, 3)
    # order 1 dominates for an unbalance
    fo, _ = r.forces.total_orders
    assert np.argmax(np.linalg.norm(fo, axis=0)) == 1


def test_static_deflection_under_gravity(damped_engine):
    model = build_model(damped_engine, ConsistentFormulation())
    r = response_at(model, 6.0)
    m = 12200 + 4100 + 6 * 81
    assert r.static_q[2] == pytest.approx(-m * 9.81 / (4 * 2.06e6), rel=1e-12)
    np.testing.assert_allclose(r.static_deflection[:, 2], r.static_q[2], rtol=1e-12)


def test_moment_load_frequency_response():
    """A roll moment of order 3 on the paper engine with constant coefficients: FRF."""
    p = table1_plant(8500.0, 4.0)
    p = dataclasses.replace(p, mounts=dataclasses.replace(p.mounts, damping=Damping3(1e4, 1e4,
                                                                                     1e4)),
                            loads=(MomentLoad(5000.0, 3.0, 30.0, Direction3(1.0, 0.0, 0.0)),))
    model = build_model(p, ConsistentFormulation())
    s = model.system()
    c = s.evaluate(np.linspace(0, s.period, 7))
    Fp = np.array(c.F)
    w = 2 * np.pi * 4.0
    expected = 5000.0 * np.cos(3 * w * c.t + np.radians(30))
    # pistons are balanced in roll for this engine: the moment is the only roll forcing
    np.testing.assert_allclose(Fp[:, 3], expected, atol=1e-6 * 5000)


def test_compare_constant_model_is_stable_and_close_for_symmetric_engine(damped_engine):
    model = build_model(damped_engine, ConsistentFormulation())
    res = compare(model, [4.0, 6.0])
    assert res.dof_difference.shape == (2, 6) and res.mount_difference.shape == (2, 4)
    for r in res.constant:
        assert r.floquet.instability_factor < 1
    assert np.all(res.total_force_difference < 0.05)
    s = constant_system(model.system(model.values({"speed_hz": 6.0})))
    c = s.evaluate([0.0, 0.05])
    assert np.allclose(c.M[0], c.M[1])


def test_multiplier_at_one_is_refused():
    t = ca.SX.sym("t")
    s = PeriodicSystem(M=np.eye(2), D=np.diag([0.1, 0.0]), K=np.diag([1.0, 0.0]),
                       F=ca.vertcat(ca.cos(t), 0), period=2 * np.pi, time=t)
    with pytest.raises(ModelError, match="not unique"):
        periodic_response(s)


def test_near_resonance_and_unstable_are_flagged():
    t = ca.SX.sym("t")
    near = PeriodicSystem(M=1.0, D=1e-5, K=1.0 + 1e-4, F=ca.cos(t), period=2 * np.pi, time=t)
    r = periodic_response(near, "shooting")
    assert any("ill-conditioned" in w for w in r.warnings)
    # damped Mathieu inside its first tongue: unstable, periodic solution still returned
    un = PeriodicSystem(M=1.0, D=0.01, K=1.0 - 0.8 * ca.cos(2 * t), F=ca.cos(2 * t),
                        period=np.pi, time=t)
    r = periodic_response(un)
    assert not r.stable and any("not reached" in w for w in r.warnings)
    assert np.isfinite(r.q).all()


def test_forced_response_is_response_at_and_honours_accuracy(damped_engine):
    """The public entry at parameter values equals response_at at the same speed; the
    accuracy reaches the Floquet engine (multipliers), not the response."""
    model = build_model(damped_engine, PaperFormulation())
    a = response_at(model, 6.0, intervals=16, samples=64)
    b = forced_response(model, model.values({"speed_hz": 6.0}), intervals=16, samples=64)
    assert b.speed_hz == 6.0 and a.floquet.accuracy == b.floquet.accuracy == 1e-8
    np.testing.assert_array_equal(a.forces.mount_force, b.forces.mount_force)
    np.testing.assert_array_equal(a.static_deflection, b.static_deflection)
    c = forced_response(model, model.values({"speed_hz": 6.0}), accuracy=1e-6, intervals=16,
                        samples=64)
    assert c.floquet.accuracy == 1e-6
    np.testing.assert_array_equal(c.response.q, a.response.q)
    np.testing.assert_allclose(c.floquet.multipliers, a.floquet.multipliers, atol=1e-5)
    s = constant_system(model.system(model.values({"speed_hz": 6.0})))
    d = forced_response(model, model.values({"speed_hz": 6.0}), system=s, intervals=16,
                        samples=64)
    assert d.response.period == a.response.period
    assert not np.array_equal(d.response.q, a.response.q)
