"""``kind: modes`` and ``kind: static`` against analytic cases and independent sums."""

import json
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from enginemount.analyses.modes import rigid_body_modes
from enginemount.cli import main
from enginemount.preparation.model import model_for
from enginemount.problem import load_problem, parse_problem
from enginemount.response.static import STANDARD_GRAVITY, LoadCase, static_equilibrium

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def symmetric_engine(kind="modes", **analysis):
    """A principal-axis engine (crank on the CoM line, pistons symmetric) on four
    symmetric mounts: bounce decouples, the torque-roll axis is e1."""
    return parse_problem({
        "name": "sym", "formulation": "consistent",
        "engine": {"frame": {"mass": 100.0, "inertia": [[4.0, 0, 0], [0, 7.0, 0], [0, 0, 6.0]]},
                   "crankshaft": {"mass": 10.0,
                                  "inertia": [[0.02, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]},
                   "crank_radius": 0.04, "conrod_length": 0.14,
                   "cylinders": [{"piston_mass": 0.4, "offset": 0.1, "phase_deg": 0},
                                 {"piston_mass": 0.4, "offset": -0.1, "phase_deg": 180}]},
        "mounts": {"symmetric": {"half_length": 0.3, "half_width": 0.2, "height": 0.1,
                                 "stiffness": {"x": 1e5, "y": 1.5e5, "z": 2e5}}},
        "analysis": {"kind": kind, **analysis}})


def mean_M(model, values, n=97):
    """Mean mass matrix from the model's own M Function at n angles (another sampling)."""
    T = 1.0 / values[model.parameters.index("speed_hz")]
    return np.mean([np.array(model.functions["M"](k * T / n, values)) for k in range(n)], axis=0)


def test_modes_match_scipy_and_the_analytic_bounce():
    problem = symmetric_engine()
    model = model_for(problem)
    v = model.values()
    M = mean_M(model, v)
    K = np.array(model.functions["K_mounts"](v))
    modes = rigid_body_modes(M, K)
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    np.testing.assert_allclose(modes.frequency_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-10)
    total_mass = 100.0 + 10.0 + 2 * 0.4
    bounce = np.sqrt(4 * 2e5 / total_mass) / (2 * np.pi)
    i = int(np.argmin(np.abs(modes.frequency_hz - bounce)))
    assert modes.frequency_hz[i] == pytest.approx(bounce, rel=1e-10)
    assert modes.dominant(i) == ("u3", pytest.approx(1.0, abs=1e-10))
    np.testing.assert_allclose(modes.energy.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(modes.torque_roll_axis, [1.0, 0.0, 0.0], atol=1e-12)


def test_gyroscopic_modes_tend_to_the_undamped_ones_at_low_speed():
    problem = symmetric_engine(speed_hz=0.01, gyroscopic=True)
    model = model_for(problem)
    from enginemount.analyses import modes as kind
    from enginemount.analyses.base import RunContext

    res = kind.run(problem, model, RunContext()).modes
    np.testing.assert_allclose(res.gyroscopic_hz, res.frequency_hz, rtol=1e-3)


def test_modes_through_the_cli(tmp_path):
    out = tmp_path / "m" / "modes"
    assert main(["run", str(PROBLEMS / "inline4-study.yaml"), "--only", "modes",
                 "--out", str(out.parent)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert len(s["modes"]) == 6
    f = [m["frequency_hz"] for m in s["modes"]]
    assert f == sorted(f)
    for m in s["modes"]:
        assert sum(m["kinetic_energy_fraction"]) == pytest.approx(1.0, abs=1e-12)
        assert set(m) >= {"frequency_hz", "shape", "kinetic_energy_fraction", "dominant_dof"}
    assert (out / "modes.csv").exists() and (out / "modes.png").stat().st_size > 1000


@pytest.mark.parametrize("case", [LoadCase("g", True),
                                  LoadCase("torque", False, drive_torque_Nm=250.0),
                                  LoadCase("brake", False, acceleration_g=(-1.0, 0.3, 0.0))])
def test_static_mount_forces_balance_the_load(case):
    problem = load_problem(PROBLEMS / "inline4-study.yaml", "static")
    model = model_for(problem)
    v = model.values()
    M = mean_M(model, v)
    K = np.array(model.functions["K_mounts"](v))
    Fs = np.array(model.functions["F_static"](v)).ravel()
    mounts = model.parameters.describe(v).mount_list()
    eq = static_equilibrium(case, K, Fs, M, mounts)
    r = np.array([[float(x) for x in m.position.as_list()] for m in mounts])
    force = eq.force.sum(axis=0)
    moment = np.cross(r, eq.force).sum(axis=0)
    m_total = M[0, 0]
    want_f = np.zeros(3)
    want_m = np.zeros(3)
    if case.gravity:
        want_f[2] -= m_total * problem.plant.gravity
        # centre of mass from M: its block M[:3, 3:] is -m skew(c)
        c = np.array([-M[2, 4], M[2, 3], 0.0]) / m_total
        want_m += np.cross(np.r_[c[:2], 0.0], [0.0, 0.0, -m_total * problem.plant.gravity])
    a = STANDARD_GRAVITY * np.array(case.acceleration_g)
    want_f -= m_total * a
    want_m[0] -= case.drive_torque_Nm
    np.testing.assert_allclose(force, want_f, atol=1e-8 * max(1.0, abs(want_f).max()))
    if not case.acceleration_g[0] and not case.acceleration_g[1]:
        np.testing.assert_allclose(moment, want_m, atol=1e-8 * max(1.0, abs(want_m).max()))


def test_static_through_the_cli(tmp_path):
    out = tmp_path / "s" / "static"
    assert main(["run", str(PROBLEMS / "inline4-study.yaml"), "--only", "static",
                 "--out", str(out.parent)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["name"] == "inline4-study"           # not the last load case's name
    assert s["analysis_name"] == "static"
    assert [c["name"] for c in s["load_cases"]] == ["gravity", "full load",
                                                     "first gear full load", "braking 1 g",
                                                     "cornering 0.8 g"]
    for c in s["load_cases"]:
        assert len(c["q"]) == 6 and len(c["mounts"]) == 4
        assert all(len(m["deflection_m"]) == 3 and len(m["force_N"]) == 3 for m in c["mounts"])
    # gravity alone: the vertical forces carry the weight
    fz = sum(m["force_N"][2] for m in s["load_cases"][0]["mounts"])
    mass = 125.0 + 14.5 + 4 * (0.38 + 0.52)
    assert fz == pytest.approx(-mass * 9.81, rel=1e-9)
