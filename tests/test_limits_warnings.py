"""Work budgets before allocation, plausibility warnings, --version."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from enginemount import __version__
from enginemount.cli import main
from enginemount.problem import load_problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def variant(tmp_path, name, edit):
    data = load_problem(PROBLEMS / f"{name}.yaml").source
    edit(data)
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    return f


def test_a_billion_speeds_is_refused_before_any_allocation(tmp_path, capsys):
    f = variant(tmp_path, "figure7", lambda d: d["analysis"].update(
        speeds_hz={"start": 1.0, "stop": 1e9, "step": 1.0}))
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "analysis.speeds_hz: asks for 3e+09 points" in err and "limits.max_points" in err
    # raising the budget in the problem is how to run it anyway (checked, not run here)
    f2 = variant(tmp_path, "figure7", lambda d: (d["analysis"].update(
        speeds_hz={"start": 1.0, "stop": 3.0, "step": 1.0}), d.update(limits={"max_points": 2})))
    assert main(["check", str(f2)]) == 2
    assert "over the limit of 2" in capsys.readouterr().err


def test_check_of_a_huge_grid_allocates_nothing(tmp_path):
    """check of 1e9 speeds under a raised budget stays small in memory (no grid)."""
    f = variant(tmp_path, "figure7", lambda d: (d["analysis"].update(
        speeds_hz={"start": 1.0, "stop": 1e9, "step": 1.0}),
        d.update(limits={"max_points": 10**10})))
    code = ("import resource, sys; from enginemount.cli import main; rc = main(['check', "
            f"{str(f)!r}]); print(rc, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    rc, rss_kb = r.stdout.split()[-2:]
    assert rc == "0", r.stderr
    assert int(rss_kb) < 1_000_000          # < 1 GB (a 3e9 grid alone would be 24 GB)


def test_long_time_history_is_refused(tmp_path, capsys):
    f = variant(tmp_path, "figure8", lambda d: d["analysis"].update(duration_s=3.0e5))
    assert main(["check", str(f)]) == 2
    assert "analysis.duration_s: asks for about" in capsys.readouterr().err


@pytest.mark.parametrize("edit, words", [
    (lambda d: d["mounts"]["symmetric"].update(stiffness={"x": 2.06e3, "y": 2.06e3,
                                                           "z": 2.06e3}),
     "stiffness in N/mm instead of N/m"),
    (lambda d: d["analysis"].update(speed_hz=3000), "was it meant in rpm"),
    (lambda d: d["mounts"]["symmetric"].update(stiffness={"x": 0, "y": 0, "z": 0}),
     "floats free"),
])
def test_unit_slips_warn_and_are_listed(tmp_path, capsys, edit, words):
    f = variant(tmp_path, "table2-example1", edit)
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out)]) == 0
    assert words in capsys.readouterr().err
    assert any(words in w for w in json.loads((out / "summary.json").read_text())["warnings"])


def test_mounts_on_one_line_warn(tmp_path, capsys):
    def edit(d):
        d["mounts"] = [{"position": [x, 0.0, -1.0], "stiffness": {"x": 2e6, "y": 2e6, "z": 2e6}}
                       for x in (-1.0, 1.0)]
    f = variant(tmp_path, "table2-example1", edit)
    assert main(["check", str(f)]) == 0
    assert "all mounts lie on one line" in capsys.readouterr().out


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"enginemount {__version__}"
