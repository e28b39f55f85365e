"""The command line writes only into an absent path, an empty folder or its own earlier
results; everything else is exit 2 with one line, and every byte that was there stays."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from enginemount.cli import main
from enginemount.report.writing import OutputError, check_target
from fixtures import study_file


@pytest.fixture(scope="module")
def problem_file(tmp_path_factory):
    """A single-analysis file (the multipliers of Table 2's first example: the analysis
    ``table2-example1`` of ``problems/table2-example1-study.yaml`` as a file of its own),
    outside each test's folder."""
    return study_file(tmp_path_factory.mktemp("problem"), "table2-example1-study",
                      "table2-example1")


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
def test_refused_targets_keep_every_byte(problem_file, tmp_path, case):
    work = tmp_path / "work"
    (work / "mine" / "deep").mkdir(parents=True)
    (work / "mine" / "notes.txt").write_text("my notes")
    (work / "mine" / "deep" / "data.csv").write_text("1,2,3")
    (work / "a_file.txt").write_text("keep me")
    problem = work / "mine" / "p.yaml"
    problem.write_text(problem_file.read_text())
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


def test_unwritable_place_is_a_user_error(problem_file, tmp_path):
    # /proc refuses new folders even for root
    with pytest.raises(OutputError, match="cannot write|is a file|no folder"):
        check_target("/proc/enginemount-results")
    assert main(["run", str(problem_file), "--out", "/proc/enginemount-results"]) == 2


def test_empty_folder_and_absent_path_are_accepted(problem_file, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["run", str(problem_file), "--out", str(empty)]) == 0
    assert (empty / "summary.json").exists() and (empty / "manifest.json").exists()
    nested = tmp_path / "a" / "b" / "c"
    assert main(["run", str(problem_file), "--out", str(nested)]) == 0
    assert json.loads((nested / "manifest.json").read_text())["tool"] == "enginemount"


def test_a_fake_manifest_is_not_enough(problem_file, tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "manifest.json").write_text('{"tool": "something else"}')
    (out / "x.txt").write_text("x")
    before = snapshot(tmp_path)
    assert main(["run", str(problem_file), "--out", str(out)]) == 2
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


def test_interrupted_write_keeps_earlier_results(problem_file, tmp_path):
    from enginemount.report.writing import write_outputs

    out = tmp_path / "o"
    assert main(["run", str(problem_file), "--out", str(out)]) == 0
    before = snapshot(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        write_outputs(Interrupted(), out)
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("extra", ["my-problem.yaml", "my-notes"])
def test_earlier_results_with_a_users_files_in_them_are_refused(problem_file, tmp_path,
                                                                 extra):
    """Earlier results (a manifest of this tool) to which the user added a file or a
    folder: replacing them would delete it, so the run is refused before it starts, exit 2,
    and every byte stays (a new user ran the problem file kept inside its own results
    folder and lost it, and a notes folder, on 2026-12-17)."""
    out = tmp_path / "o"
    assert main(["run", str(problem_file), "--out", str(out)]) == 0
    if extra.endswith(".yaml"):
        (out / extra).write_text(problem_file.read_text())
    else:
        (out / extra).mkdir()
        (out / extra / "n.txt").write_text("mine")
    problem = out / "my-problem.yaml" if extra.endswith(".yaml") else problem_file
    before = snapshot(tmp_path)
    r = run_cli(["run", str(problem), "--out", str(out)], tmp_path)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and extra in lines[0] and "did not write" in lines[0]
    assert snapshot(tmp_path) == before
    # the results alone are replaced as before
    shutil.rmtree(out / extra) if (out / extra).is_dir() else (out / extra).unlink()
    assert main(["run", str(problem_file), "--out", str(out)]) == 0


def test_an_unreadable_manifest_is_named(problem_file, tmp_path):
    out = tmp_path / "o"
    assert main(["run", str(problem_file), "--out", str(out)]) == 0
    (out / "manifest.json").write_text("{not json")
    with pytest.raises(OutputError, match="manifest.json is not one enginemount wrote"):
        check_target(out)


def test_a_folder_that_cannot_be_moved_is_a_user_error_and_keeps_the_results(
        problem_file, tmp_path, monkeypatch):
    """The final swap refused by the system (an immutable folder, found only then): exit
    2 with one line, the earlier results as they were, no staging or aside folder left."""
    out = tmp_path / "o"
    assert main(["run", str(problem_file), "--out", str(out)]) == 0
    before = snapshot(tmp_path)
    real = Path.rename

    def refuse(self, dest):
        if Path(self) == out:
            raise PermissionError(1, "Operation not permitted")
        return real(self, dest)

    monkeypatch.setattr(Path, "rename", refuse)
    with pytest.raises(OutputError, match=r"cannot replace the folder .*; the results are in "
                                          r".*o\.results-1/"):
        from enginemount.report.writing import write_outputs

        class Small(Interrupted):
            def figures(self):
                return {}

            def lines(self):
                return []

        write_outputs(Small(), out)
    monkeypatch.undo()
    kept = tmp_path / "o.results-1"
    assert json.loads((kept / "summary.json").read_text()) == {"name": "half"}
    shutil.rmtree(kept)
    assert snapshot(tmp_path) == before          # the earlier results as they were


def test_files_added_during_the_run_keep_the_new_results_aside(problem_file, tmp_path,
                                                               monkeypatch):
    """The target is checked again once the results are written: a file the user put
    there meanwhile refuses the swap, and the finished results go to a new folder
    beside it instead of being thrown away; the file manager's .DS_Store does not
    count."""
    from enginemount.report import writing

    out = tmp_path / "o"
    assert main(["run", str(problem_file), "--out", str(out)]) == 0
    (out / ".DS_Store").write_bytes(b"\0")
    real = writing.write_into

    def write_and_meddle(stage, result, problem_text):
        real(stage, result, problem_text)
        (out / "notes.txt").write_text("mine")

    monkeypatch.setattr(writing, "write_into", write_and_meddle)
    assert main(["run", str(problem_file), "--out", str(out)]) == 2
    assert (out / "notes.txt").read_text() == "mine"
    kept = tmp_path / "o.results-1"
    assert json.loads((kept / "manifest.json").read_text())["tool"] == "enginemount"
    monkeypatch.undo()
    (out / "notes.txt").unlink()
    assert main(["run", str(problem_file), "--out", str(out)]) == 0     # .DS_Store replaced
    assert not (out / ".DS_Store").exists()
