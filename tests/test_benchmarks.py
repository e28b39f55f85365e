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
