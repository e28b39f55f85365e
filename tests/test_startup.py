"""Start-up (issue 13, item 6): what each command imports, and that the lean matplotlib
import (``enginemount.report.figure``) draws the same figures as the plain one.

Timing itself is ``benchmarks/startup.py`` (not a test: the machine is shared)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PROBLEM = ROOT / "problems" / "table2-example2.yaml"

DRAW = """
import sys
{pre}
import numpy as np
from enginemount.monodromy.driver import floquet
from enginemount.models.mathieu import mathieu_system
from enginemount.report import figure, plotting
r = floquet(mathieu_system(1.0, 0.3), accuracy=1e-8)
fig = plotting.plot_multipliers(r, title="multipliers")
fig.savefig(sys.argv[1], dpi=120)
print(figure.LEAN)
"""


def _python(code: str, *args: str) -> str:
    r = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                       env={"PYTHONPATH": str(SRC), "PATH": "/usr/bin:/bin",
                            "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


def test_lean_matplotlib_draws_the_same_png_bytes(tmp_path):
    plain, lean = tmp_path / "plain.png", tmp_path / "lean.png"
    # with pyplot imported first, the plain import is used (and said so)
    assert _python(DRAW.format(pre="import matplotlib.pyplot"), str(plain)) == "False"
    assert _python(DRAW.format(pre=""), str(lean)) == "True"
    assert plain.stat().st_size > 1000
    assert plain.read_bytes() == lean.read_bytes()


def test_lean_import_restores_matplotlib_and_set_keeps_working():
    code = """
import matplotlib.artist as artist
kwdoc = artist.kwdoc
update = vars(artist.Artist)["_update_set_signature_and_docstring"]
from enginemount.report.figure import LEAN, subplots
from matplotlib.lines import Line2D
assert LEAN
assert artist.kwdoc is kwdoc
assert vars(artist.Artist)["_update_set_signature_and_docstring"] is update
fig, ax = subplots(figsize=(3, 2), layout="constrained")
line, = ax.plot([0, 1], [0, 1])
line.set(color="C3", linewidth=2.5, label="x")          # set() takes every property
assert line.get_linewidth() == 2.5 and line.get_label() == "x"
try:
    line.set(not_a_property=1)
except AttributeError:
    pass
else:
    raise SystemExit("set() accepted an unknown property")
class Later(Line2D):                                     # classes defined later: as before
    pass
assert "linewidth" in Later.set.__doc__
print("ok")
"""
    assert _python(code) == "ok"


def _modules_after(args: list[str]) -> set[str]:
    code = ("import sys; from enginemount.cli import main; rc = main(sys.argv[1:]); "
            "assert rc == 0, rc; print(' '.join(sorted(sys.modules)))")
    return set(_python(code, *args).splitlines()[-1].split())


def test_check_imports_no_plotting_no_scipy_and_no_compiler_tools():
    mods = _modules_after(["check", str(PROBLEM)])
    # (tempfile and importlib.resources come with pydantic's plugin loader anyway)
    for heavy in ("matplotlib", "scipy", "pint", "subprocess", "logging",
                  "concurrent.futures"):
        assert heavy not in mods, heavy


def test_run_draws_without_pyplot(tmp_path):
    mods = _modules_after(["run", str(PROBLEM), "--out", str(tmp_path / "o"), "--no-progress"])
    assert "matplotlib.figure" in mods and "matplotlib.backends.backend_agg" in mods
    assert "matplotlib.pyplot" not in mods and "scipy" not in mods
    assert (tmp_path / "o" / "multipliers.png").stat().st_size > 1000


def test_check_skips_the_pydantic_plugin_scan_unless_the_user_asks():
    code = ("import sys; from enginemount.cli import main; assert main(sys.argv[1:]) == 0; "
            "import pydantic.plugin._loader as p; print(p._plugins is None)")
    assert _python(code, "check", str(PROBLEM)).splitlines()[-1] == "True"
