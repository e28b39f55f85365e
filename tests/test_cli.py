"""End to end through the command line on bundled problems."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from enginemount.cli import main
from fixtures import study_file

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def test_run_multipliers_writes_results(tmp_path, capsys):
    study = tmp_path / "t2"
    assert main(["run", str(PROBLEMS / "paper-engine-study.yaml"), "--only", "table2-example2",
                 "--out", str(study)]) == 0
    assert sorted(p.name for p in study.iterdir() if p.is_dir()) == ["table2-example2"]
    out = study / "table2-example2"
    s = json.loads((out / "summary.json").read_text())
    for key in ("multipliers", "instability_factor", "stable", "speed_hz", "steps",
                "error_estimate", "liouville_residual"):
        assert key in s
    assert len(s["multipliers"]) == 12 and all(len(b) == 2 for b in s["multipliers"])
    assert s["stable"] is False and s["instability_factor"] > 1.1
    b = np.array([complex(*x) for x in s["multipliers"]])
    assert s["instability_factor"] == pytest.approx(np.abs(b).max())
    assert s["error_estimate"] <= 1e-9
    with open(out / "multipliers.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 12 and "angle_deg" in rows[0]
    assert (out / "multipliers.png").stat().st_size > 1000
    assert "j = " in capsys.readouterr().out


def test_run_replaces_its_own_previous_results(tmp_path):
    (tmp_path / "in").mkdir()
    problem = study_file(tmp_path / "in", "table2-example1-study", "table2-example1")
    out = tmp_path / "r"
    assert main(["run", str(problem), "--out", str(out)]) == 0
    # a file an earlier run wrote (in its manifest) that this run does not: replaced too
    (out / "stale.png").write_text("from an earlier run")
    m = json.loads((out / "manifest.json").read_text())
    m["files"] = sorted(m["files"] + ["stale.png"])
    (out / "manifest.json").write_text(json.dumps(m))
    assert main(["run", str(problem), "--out", str(out)]) == 0
    assert not (out / "stale.png").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in", "r"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["tool"] == "enginemount"
    assert sorted(manifest["files"]) == sorted(p.name for p in out.iterdir())


def test_run_sweep_small(tmp_path):
    f = study_file(tmp_path, "paper-engine-study", "figure7", lambda d: d["analysis"].update(
        speeds_hz={"start": 5.2, "stop": 5.5, "step": 0.1}))
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out), "--no-progress"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["speeds_hz"] == pytest.approx([5.2, 5.3, 5.4, 5.5])
    assert len(s["instability_factor"]) == 3 and len(s["instability_factor"][0]) == 4
    assert s["series"][0]["unstable_intervals_hz"] == []
    with open(out / "sweep.csv") as fh:
        header = next(csv.reader(fh))
    assert "speed_hz" in header and "instability_factor_dimless" in header


def test_check_command(capsys):
    for name in ("table2-example1-study", "figure6", "paper-engine-study", "figure8"):
        assert main(["check", str(PROBLEMS / f"{name}.yaml")]) == 0
    assert "ok:" in capsys.readouterr().out


def test_console_script_installed(tmp_path):
    import shutil
    import subprocess
    import sys

    beside = Path(sys.executable).parent / "enginemount"
    exe = str(beside) if beside.exists() else shutil.which("enginemount")
    assert exe is not None, "the enginemount console script is not installed"
    r = subprocess.run([exe, "check", str(study_file(tmp_path, "table2-example1-study",
                                                    "table2-example1"))],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_run_response_and_compare(tmp_path):
    out = tmp_path / "resp" / "response"
    assert main(["run", str(PROBLEMS / "paper-engine-forced-study.yaml"), "--only", "response",
                 "--out", str(out.parent)]) == 0
    s = json.loads((out / "summary.json").read_text())
    for key in ("mount_force_rms_N", "total_force_rms_N", "total_force_orders_N",
                "static_mount_deflection_m", "error_estimate", "method"):
        assert key in s
    assert s["error_estimate"] < 1e-6 and s["stable"] is True
    with open(out / "forces.csv") as fh:
        header = next(csv.reader(fh))
    assert header[0] == "t_s" and "mount1_z_N" in header and "total_moment_x_N_m" in header
    f = study_file(tmp_path, "single-cylinder-study", "compare",
                   lambda d: d["analysis"].update(speeds_hz=[6.0, 20.0]))
    out = tmp_path / "cmp"
    assert main(["run", str(f), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["speeds_hz"] == [6.0, 20.0] and len(s["per_speed"]) == 2
    assert all(j < 1 for j in s["instability_factor_constant"])
    assert (out / "difference.png").exists() and (out / "orders.png").exists()
