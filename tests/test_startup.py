"""Start-up (issue 13, item 6): what each command imports, and that the lean matplotlib
import (``enginemount.report.figure``) draws the same figures as the plain one.

Timing itself is ``benchmarks/startup.py`` (not a test: the machine is shared)."""

import subprocess
import sys
from pathlib import Path

import pytest

from fixtures import study_file

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"


def _python(code: str, *args: str) -> str:
    r = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                       env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin",
                            "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


def test_the_figure_module_patches_nothing_of_matplotlib():
    """Importing our figure module leaves matplotlib's own functions in place, and set()
    keeps its generated signature and property list (issue 26, item 8)."""
    code = """
import matplotlib.artist as artist
kwdoc = artist.kwdoc
update = vars(artist.Artist)["_update_set_signature_and_docstring"]
from enginemount.report.figure import subplots
from matplotlib.lines import Line2D
assert artist.kwdoc is kwdoc
assert vars(artist.Artist)["_update_set_signature_and_docstring"] is update
assert "linewidth" in Line2D.set.__doc__
fig, ax = subplots(figsize=(3, 2), layout="constrained")
line, = ax.plot([0, 1], [0, 1])
line.set(color="C3", linewidth=2.5, label="x")
assert line.get_linewidth() == 2.5 and line.get_label() == "x"
print("ok")
"""
    assert _python(code) == "ok"


@pytest.fixture(scope="module")
def problem(tmp_path_factory):
    """A single-analysis file (the multipliers of Table 2's first example, the analysis
    ``table2-example1`` of ``problems/table2-example1-study.yaml`` as a file of its own):
    the lean path of one analysis. (A study's ``check`` imports the study report's module,
    and matplotlib with it: not what is tested here.)"""
    return study_file(tmp_path_factory.mktemp("problem"), "table2-example1-study",
                      "table2-example1")


def _modules_after(args: list[str]) -> set[str]:
    code = ("import sys; from enginemount.cli import main; rc = main(sys.argv[1:]); "
            "assert rc == 0, rc; print(' '.join(sorted(sys.modules)))")
    return set(_python(code, *args).splitlines()[-1].split())


def test_check_imports_no_plotting_no_scipy_and_no_compiler_tools(problem):
    mods = _modules_after(["check", str(problem)])
    # (tempfile and importlib.resources come with pydantic's plugin loader anyway)
    for heavy in ("matplotlib", "scipy", "pint", "subprocess", "logging",
                  "concurrent.futures"):
        assert heavy not in mods, heavy


def test_run_draws_without_pyplot(problem, tmp_path):
    mods = _modules_after(["run", str(problem), "--out", str(tmp_path / "o"), "--no-progress"])
    assert "matplotlib.figure" in mods and "matplotlib.backends.backend_agg" in mods
    assert "matplotlib.pyplot" not in mods and "scipy" not in mods
    assert (tmp_path / "o" / "multipliers.png").stat().st_size > 1000


def test_check_skips_the_pydantic_plugin_scan_unless_the_user_asks(problem):
    code = ("import sys; from enginemount.cli import main; assert main(sys.argv[1:]) == 0; "
            "import pydantic.plugin._loader as p; print(p._plugins is None)")
    assert _python(code, "check", str(problem)).splitlines()[-1] == "True"
