"""Every benchmark runs from a fresh clone with the command its docs give (issue 26, item
7): each script under benchmarks/ is run with ``--quick`` in a new process, as a user
would run it (``python benchmarks/NAME.py --quick``), and must exit 0. The quick paths
measure nothing; they catch a benchmark that no longer runs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(p.name for p in (ROOT / "benchmarks").glob("*.py")
                 if 'if __name__ == "__main__":' in p.read_text())


def test_every_benchmark_is_a_script():
    assert len(SCRIPTS) >= 8


@pytest.mark.slow
@pytest.mark.parametrize("script", SCRIPTS)
def test_the_quick_path_runs(script, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("PYTHONPATH", None)             # as from a fresh clone: no test paths
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), "--quick"],
                       cwd=tmp_path, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert r.stdout.strip()


def test_compare_results_refuses_to_compare_nothing(tmp_path):
    """compare_results.py given a folder without results says so and exits 2; given one
    results folder against a copy with a changed value, it finds the change."""
    import shutil

    script = str(ROOT / "benchmarks" / "compare_results.py")
    run = lambda *a: subprocess.run([sys.executable, script, *map(str, a)],  # noqa: E731
                                    capture_output=True, text=True, timeout=120)
    r = run(tmp_path, tmp_path)
    assert r.returncode == 2 and "nothing compared" in r.stdout
    one = ROOT / "results" / "figure8"
    copy = tmp_path / "figure8"
    shutil.copytree(one, copy)
    assert run(one, copy).returncode == 0
    summary = copy / "summary.json"
    summary.write_text(summary.read_text().replace('"n_dof": 6', '"n_dof": 7', 1))
    r = run(one, copy)
    assert r.returncode == 1 and "1 differ" in r.stdout


def test_compare_results_allows_round_off_written_as_0_and_nothing_else(tmp_path):
    script = str(ROOT / "benchmarks" / "compare_results.py")
    old, new = tmp_path / "old", tmp_path / "new"
    for folder, cells in ((old, ("7.1e-15", "400.0")), (new, ("0.0", "400.0"))):
        folder.mkdir()
        (folder / "summary.json").write_text("{}")
        (folder / "forces.csv").write_text(f"t_s,m_x_N,m_z_N\n0.0,{cells[0]},{cells[1]}\n")
    run = lambda: subprocess.run([sys.executable, script, str(old), str(new)],  # noqa: E731
                                 capture_output=True, text=True, timeout=120)
    assert run().returncode == 0                       # 7.1e-15 N beside 400 N: round-off
    (new / "forces.csv").write_text("t_s,m_x_N,m_z_N\n0.0,0.0,0.0\n")
    assert run().returncode == 1                       # 400 N written 0 is a change
