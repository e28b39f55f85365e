"""Harmonic balance (``method: harmonic_balance``): against collocation on viscous mounts
with a time-varying M(t), and against the exact harmonic solution
``(K (1 + i eta) - W^2 M + i W D) X = F`` of a constant-coefficient engine on loss-factor
mounts, solved directly per order."""

from pathlib import Path

import numpy as np
import pytest

from enginemount.analyses.runner import run_problem
from enginemount.preparation.model import model_for
from enginemount.problem import load_problem, parse_problem
from enginemount.response.forced import compare, response_at

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
K3, C3, ETA = (1e5, 1.5e5, 2e5), (15.0, 20.0, 30.0), (0.1, 0.15, 0.2)


def hand_T(r):
    x, y, z = r
    return np.array([[1, 0, 0, 0, z, -y], [0, 1, 0, -z, 0, x], [0, 0, 1, y, -x, 0]], float)


def small_engine(mounts, cycle="four_stroke", kind="response", speed=25.0, **analysis):
    return parse_problem({
        "name": "hb", "formulation": "consistent",
        "engine": {"frame": {"mass": 100.0, "inertia": [[4.0, 0, 0], [0, 7.0, 0], [0, 0, 6.0]]},
                   "crankshaft": {"mass": 10.0, "unbalance_radius": 0.002,
                                  "inertia": [[0.02, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]},
                   "crank_radius": 0.04, "conrod_length": 0.14, "cycle": cycle,
                   "cylinders": [{"piston_mass": 0.4, "offset": 0.1, "phase_deg": 0},
                                 {"piston_mass": 0.4, "offset": -0.1, "phase_deg": 180}]},
        "mounts": mounts,
        "loads": [{"type": "moment", "amplitude": 40.0, "order": 1.5, "direction": [1, 0, 0]},
                  {"type": "force", "amplitude": 30.0, "order": 0.5, "phase_deg": 30,
                   "direction": [0, 0.3, 1], "point": [0.2, 0.0, 0.1]}],
        "analysis": {"kind": kind, "speed_hz": speed, **analysis}})


POSITIONS = [(0.3, 0.2, -0.1), (0.3, -0.2, -0.1), (-0.25, 0.18, -0.05), (-0.25, -0.18, -0.05)]


def viscous_mounts():
    return [{"position": list(p), "stiffness": dict(zip("xyz", K3, strict=True)),
             "damping": dict(zip("xyz", C3, strict=True))} for p in POSITIONS]


def lossy_mounts():
    return [m | {"loss_factor": dict(zip("xyz", ETA, strict=True))} for m in viscous_mounts()]


TABLE_F, TABLE_KZ, TABLE_ETA = [10.0, 40.0, 100.0], [2.2e5, 2.6e5, 3.0e5], [0.05, 0.1, 0.2]


def table_mounts():
    return [m | {"dynamic": {"frequency_hz": TABLE_F, "stiffness": {"z": TABLE_KZ},
                             "loss_factor": TABLE_ETA}} for m in viscous_mounts()]


def loss_stiffness(kind, f):
    """The complex stiffness per axis at frequency f (Hz), written out."""
    if kind == "loss":
        return np.array(K3) * (1 + 1j * np.array(ETA) * np.sign(f))
    if f == 0:
        return np.array(K3, dtype=complex)
    k = np.array([K3[0], K3[1], np.interp(f, TABLE_F, TABLE_KZ)])
    return k * (1 + 1j * np.interp(f, TABLE_F, TABLE_ETA))


def state(r):
    return np.vstack([r.response.q, r.response.qdot])


def rel(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


def test_harmonic_balance_matches_collocation_on_the_time_varying_paper_engine():
    problem = load_problem(PROBLEMS / "paper-engine-forced-study.yaml", "response")
    model = model_for(problem)
    col = response_at(model, 10.0, "collocation", 12, 1e-8, intervals=64, degree=4,
                      scheme="legendre", samples=256)
    hb = response_at(model, 10.0, "harmonic_balance", 12, 1e-8, samples=256)
    assert hb.response.method == "harmonic_balance" and hb.response.error_estimate < 1e-8
    claimed = col.response.error_estimate + hb.response.error_estimate
    assert rel(state(hb), state(col)) <= claimed
    assert rel(hb.forces.mount_force, col.forces.mount_force) <= 10 * claimed


def test_harmonic_balance_matches_collocation_over_a_four_stroke_cycle():
    problem = small_engine(viscous_mounts())
    model = model_for(problem)
    col = response_at(model, 25.0, "collocation", 6, 1e-8, revolutions=2, intervals=64,
                      degree=4, scheme="legendre", samples=256)
    hb = response_at(model, 25.0, "harmonic_balance", 6, 1e-8, revolutions=2, samples=256)
    assert hb.response.period == pytest.approx(2 / 25.0)
    claimed = col.response.error_estimate + hb.response.error_estimate
    assert rel(state(hb), state(col)) <= claimed
    # the half orders are there: the order-0.5 force excites the response
    assert hb.forces.order_values[1] == 0.5 and hb.forces.mount_orders[0, 2, 1] > 1e-3


@pytest.mark.parametrize("kind", ["loss", "table"])
def test_hysteretic_mounts_match_the_exact_harmonic_solution_per_order(kind):
    speed = 25.0
    problem = small_engine(lossy_mounts() if kind == "loss" else table_mounts(),
                           kind="compare", speed=speed)
    model = model_for(problem)
    con = compare(model, [speed], "harmonic_balance", 6, 1e-10, revolutions=2,
                  samples=256).constant[0]
    v = model.values()
    T1 = 1.0 / speed
    ts = np.arange(97) * (T1 / 97)
    mean = {k: np.mean([np.array(model.functions[k](t, v)) for t in ts], axis=0)
            for k in ("M", "D", "K")}
    Ts = [hand_T(p) for p in POSITIONS]
    Km, Cm = (np.array(model.functions[k](v)) for k in ("K_mounts", "C_mounts"))
    # the forcing's Fourier coefficients over two revolutions, by direct quadrature
    period, S = 2 * T1, 512
    t = np.arange(S) * (period / S)
    F = np.array([np.array(model.functions["F"](x, v)).ravel() for x in t])
    Q = con.response.harmonics
    N = (Q.shape[1] - 1) // 2
    for l in range(0, 9):                       # orders 0, 0.5, ..., 4
        w = 2 * np.pi * l / period
        Fl = (F * np.exp(-1j * w * t)[:, None]).mean(axis=0)
        kc = [loss_stiffness(kind, l / period)] * 4
        Z = (mean["K"] - Km + sum(T.T @ np.diag(k) @ T for T, k in zip(Ts, kc, strict=True))
             - w**2 * mean["M"]
             + 1j * w * (mean["D"] - Cm + sum(T.T @ np.diag(C3) @ T for T in Ts)))
        X = np.linalg.solve(Z, Fl)
        scale = np.abs(Q).max()
        np.testing.assert_allclose(Q[:, N + l], X, rtol=0, atol=1e-9 * scale)
        # transmitted force per order: (k (1 + i eta) + i w c) T X, amplitude 2 |.|
        amp = con.forces.mount_orders[:, :, l]
        for m, T in enumerate(Ts):
            f = (loss_stiffness(kind, l / period) + 1j * w * np.array(C3)) * (T @ X)
            ref = np.abs(f) * (1 if l == 0 else 2)
            np.testing.assert_allclose(amp[m], ref, rtol=0, atol=1e-7 * np.abs(
                con.forces.mount_force).max())


def test_response_kind_picks_harmonic_balance_for_hysteretic_mounts():
    problem = small_engine(lossy_mounts())
    assert problem.analysis.method == "harmonic_balance"
    result = run_problem(problem)
    s = result.summary()
    assert s["method"] == "harmonic_balance" and s["resolution"]["harmonics"] >= 48
    assert s["error_estimate"] <= 1e-8
    assert any("equivalent viscous dampers" in w for w in result.warnings)


def test_response_outside_a_dynamic_table_is_warned():
    mounts = table_mounts()
    for m in mounts:
        m["dynamic"]["frequency_hz"] = [5.0, 8.0, 10.0]
    result = run_problem(small_engine(mounts))
    warnings = result.summary()["warnings"]
    assert any("outside the table (5 to 10 Hz)" in w for w in warnings)
    assert any("equivalent viscous dampers" in w for w in warnings)


def test_a_given_truncation_short_of_the_accuracy_is_warned_too():
    """harmonics: 1 per period of two revolutions cannot hold the order-1.5 load (harmonic
    3): its own error estimate (N against 2N) is far above the accuracy, and the warning
    says the user's truncation set it; the adaptive default meets it and says nothing."""
    s = run_problem(small_engine(lossy_mounts(), harmonics=1)).summary()
    assert s["error_estimate"] > 1e-3
    hb = [w for w in s["warnings"] if w.startswith("harmonic balance: truncation")]
    assert len(hb) == 1 and "analysis.harmonics = 1 set the truncation" in hb[0]
    s = run_problem(small_engine(lossy_mounts())).summary()
    assert not [w for w in s["warnings"] if w.startswith("harmonic balance: truncation")]
