"""An optimum of hysteretic mounts is found and verified on the model made at the optimum
(:mod:`enginemount.design.relinearise`): re-running its optimized.yaml, which makes that
model afresh from the file, starts where the first run ended."""

import json

import numpy as np
import pytest
import yaml

from enginemount.cli import main
from test_mount_models import engine, mount_list


def problem():
    data = engine(mount_list(loss_factor={"x": 0.1, "y": 0.1, "z": 0.15}))
    data["analysis"] = {
        "kind": "optimize", "speeds_hz": [25.0, 30.0], "intervals": 8, "degree": 3,
        "starts": 1,
        "design": [
            {"parameter": ["mounts[0].stiffness.z", "mounts[1].stiffness.z"],
             "lower": 5e4, "upper": 4e5, "start": 2e5},
            {"parameter": ["mounts[2].stiffness.z", "mounts[3].stiffness.z"],
             "lower": 5e4, "upper": 4e5, "start": 2e5},
            {"parameter": [f"mounts[{i}].stiffness.y" for i in range(4)],
             "lower": 3e4, "upper": 3e5, "start": 1e5}]}
    return data


def test_optimized_yaml_reproduces_the_optimum_of_hysteretic_mounts(tmp_path):
    f = tmp_path / "lf.yaml"
    f.write_text(yaml.safe_dump(problem()))
    assert main(["run", str(f), "--out", str(tmp_path / "a"), "--no-progress"]) == 0
    first = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert "re-linearised at the optimum" in first["message"]
    # the stand-in's frequencies of the optimum differ from the start's: the summary shows
    # the optimum's, and they are the ones optimized.yaml's model is made with
    assert main(["run", str(tmp_path / "a" / "optimized.yaml"), "--out", str(tmp_path / "b"),
                 "--no-progress"]) == 0
    again = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert again["objective_initial"] == pytest.approx(first["objective_final"], rel=1e-9)
    assert max(again["verification"]["instability_factor_initial_design"]) == \
        pytest.approx(first["verification"]["max_instability_factor"], rel=1e-9)
    # the first run's model was made at the optimum before its last re-solve, which
    # moved the design by less than STATE_RTOL in the operating state
    for a, b in zip(again["mount_operating_point"]["mounts"],
                    first["mount_operating_point"]["mounts"], strict=True):
        for key in ("stiffness_N_per_m", "standin_hz", "equivalent_damping_N_s_per_m"):
            assert a[key] == pytest.approx(b[key], rel=1e-6)
    assert "re-linearised" not in again["message"]      # already at its own operating point


def test_a_design_that_leaves_the_operating_state_alone_is_not_re_solved(tmp_path):
    """Curve mounts on z (no hysteresis) with their x and y stiffness designed: the z
    tangents at the gravity equilibrium do not depend on x and y, so the model of the
    optimum is the model of the start, and one solve is all (the stiffness of an axis
    without a curve is a parameter, not operating-state data)."""
    from enginemount.analyses.base import model_for
    from enginemount.design.relinearise import operating_state
    from enginemount.problem import load_problem

    mounts = [{"position": [sx * 0.3, sy * 0.2, -0.1], "stiffness": {"x": 1e5, "y": 1e5},
               "damping": {"x": 200.0, "y": 200.0, "z": 200.0},
               "curve": {"z": {"deflection": [-0.002, 0.0, 0.002],
                               "force": [-600.0, 0.0, 400.0]}}}
              for sx in (1, -1) for sy in (1, -1)]
    data = engine(mounts)
    data["analysis"] = {
        "kind": "optimize", "speeds_hz": [25.0, 30.0], "intervals": 8, "degree": 3,
        "starts": 1,
        "design": [{"parameter": [f"mounts[{i}].stiffness.{a}" for i in range(4)],
                    "lower": 3e4, "upper": 3e5, "start": 1e5} for a in "yx"]}
    f = tmp_path / "curve.yaml"
    f.write_text(yaml.safe_dump(data))
    assert main(["run", str(f), "--out", str(tmp_path / "a"), "--no-progress"]) == 0
    s = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert "re-linearised" not in s["message"] and len(s["history_solves"]) == 1
    start, optimum = (load_problem(p) for p in (f, tmp_path / "a" / "optimized.yaml"))
    a, b = (operating_state(model_for(p), p.plant) for p in (start, optimum))
    assert a.size == 4 * (1 + 3) and np.array_equal(a, b)   # z tangents, f_r (none: 0)
    assert np.count_nonzero(a) == 4
    assert s["design"][0]["final"] != s["design"][0]["initial"]   # the design did move
