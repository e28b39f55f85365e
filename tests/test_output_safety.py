"""The command line writes only into an absent path, an empty folder or its own earlier
results; everything else is exit 2 with one line, and every byte that was there stays."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from enginemount.cli import main
from enginemount.report.writing import OutputError, check_target

PROBLEM = Path(__file__).resolve().parents[1] / "problems" / "table2-example1.yaml"


def snapshot(root: Path) -> dict:
    """Every file and folder under ``root`` with its bytes."""
    out = {}
    for p in sorted(root.rglob("*")):
        out[str(p.relative_to(root))] = p.read_bytes() if p.is_file() else None
    return out


def run_cli(args, cwd):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run([sys.executable, "-m", "enginemount.cli", *args], cwd=cwd,
                          capture_output=True, text=True, env=env)


@pytest.mark.parametrize("case", ["folder_with_files", "file", "under_file", "dot",
                                  "parent_of_cwd", "problem_folder"])
def test_refused_targets_keep_every_byte(tmp_path, case):
    work = tmp_path / "work"
    (work / "mine" / "deep").mkdir(parents=True)
    (work / "mine" / "notes.txt").write_text("my notes")
    (work / "mine" / "deep" / "data.csv").write_text("1,2,3")
    (work / "a_file.txt").write_text("keep me")
    problem = work / "mine" / "p.yaml"
    problem.write_text(PROBLEM.read_text())
    target, cwd = {"folder_with_files": ("mine", work), "file": ("a_file.txt", work),
                   "under_file": ("a_file.txt/sub", work), "dot": (".", work / "mine"),
                   "parent_of_cwd": ("..", work / "mine" / "deep"),
                   "problem_folder": ("mine", work)}[case]
    before = snapshot(tmp_path)
    r = run_cli(["run", str(problem), "--out", target], cwd)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "--out" in lines[0]
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr
    assert snapshot(tmp_path) == before


def test_unwritable_place_is_a_user_error(tmp_path):
    # /proc refuses new folders even for root
    with pytest.raises(OutputError, match="cannot write|is a file|no folder"):
        check_target("/proc/enginemount-results")
    assert main(["run", str(PROBLEM), "--out", "/proc/enginemount-results"]) == 2


def test_empty_folder_and_absent_path_are_accepted(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["run", str(PROBLEM), "--out", str(empty)]) == 0
    assert (empty / "summary.json").exists() and (empty / "manifest.json").exists()
    nested = tmp_path / "a" / "b" / "c"
    assert main(["run", str(PROBLEM), "--out", str(nested)]) == 0
    assert json.loads((nested / "manifest.json").read_text())["tool"] == "enginemount"


def test_a_fake_manifest_is_not_enough(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "manifest.json").write_text('{"tool": "something else"}')
    (out / "x.txt").write_text("x")
    before = snapshot(tmp_path)
    assert main(["run", str(PROBLEM), "--out", str(out)]) == 2
    assert snapshot(tmp_path) == before


class Interrupted:
    """A result whose figures are interrupted half way through writing."""

    def summary(self):
        return {"name": "half"}

    def tables(self):
        return {}

    def figures(self):
        raise KeyboardInterrupt

    def files(self):
        return {}


def test_interrupted_write_keeps_earlier_results(tmp_path):
    from enginemount.report.writing import write_outputs

    out = tmp_path / "o"
    assert main(["run", str(PROBLEM), "--out", str(out)]) == 0
    before = snapshot(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        write_outputs(Interrupted(), out)
    assert snapshot(tmp_path) == before
