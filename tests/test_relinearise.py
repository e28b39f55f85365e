"""An optimum of hysteretic mounts is found and verified on the model made at the optimum
(:mod:`enginemount.analyses.relinearise`): re-running its optimized.yaml, which makes that
model afresh from the file, starts where the first run ended."""

import json

import pytest
import yaml

from enginemount.cli import main
from test_mount_models import engine, mount_list


def problem():
    data = engine(mount_list(loss_factor={"x": 0.1, "y": 0.1, "z": 0.15}))
    data["analysis"] = {
        "kind": "optimize", "speeds_hz": [25.0, 30.0], "intervals": 8, "degree": 3,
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
