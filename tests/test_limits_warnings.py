"""Work budgets before allocation, plausibility warnings, --version."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from enginemount import __version__
from enginemount.cli import main
from enginemount.problem import load_problem
from fixtures import study_view

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
#: Analyses of bundled studies (``study/analysis``), as files of their own.
TABLE2 = "table2-example1-study/table2-example1"        # the paper's Table 2, first example
DESIGN = "paper-engine-design-study/optimize"            # the paper engine's mount design


def variant(tmp_path, name, edit):
    """Bundled problem ``name`` (``study/analysis`` for an analysis of a study), edited."""
    if "/" in name:
        data = study_view(*name.split("/"))
    else:
        data = load_problem(PROBLEMS / f"{name}.yaml").source
    edit(data)
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    return f


def test_a_billion_speeds_is_refused_before_any_allocation(tmp_path, capsys):
    f = variant(tmp_path, "paper-engine-study/figure7", lambda d: d["analysis"].update(
        speeds_hz={"start": 1.0, "stop": 1e9, "step": 1.0}))
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "analysis.speeds_hz: asks for 3e+09 points" in err and "limits.max_points" in err
    # raising the budget in the problem is how to run it anyway (checked, not run here)
    f2 = variant(tmp_path, "paper-engine-study/figure7", lambda d: (d["analysis"].update(
        speeds_hz={"start": 1.0, "stop": 3.0, "step": 1.0}), d.update(limits={"max_points": 2})))
    assert main(["check", str(f2)]) == 2
    assert "over the limit of 2" in capsys.readouterr().err


def test_check_of_a_huge_grid_allocates_nothing(tmp_path):
    """check of 1e9 speeds under a raised budget stays small in memory (no grid)."""
    f = variant(tmp_path, "paper-engine-study/figure7", lambda d: (d["analysis"].update(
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
    f = variant(tmp_path, TABLE2, edit)
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out)]) == 0
    assert words in capsys.readouterr().err
    assert any(words in w for w in json.loads((out / "summary.json").read_text())["warnings"])


def test_mounts_on_one_line_warn(tmp_path, capsys):
    def edit(d):
        d["mounts"] = [{"position": [x, 0.0, -1.0], "stiffness": {"x": 2e6, "y": 2e6, "z": 2e6}}
                       for x in (-1.0, 1.0)]
    f = variant(tmp_path, TABLE2, edit)
    assert main(["check", str(f)]) == 0
    assert "all mounts lie on one line" in capsys.readouterr().out


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"enginemount {__version__}"


def test_warnings_of_an_optimisation_describe_the_optimum(tmp_path, monkeypatch):
    """A run whose result is about another design (an optimum) warns about that design;
    the start's warnings that differ are marked 'at the start design'. Stand-in
    for the kind's run: the file's mounts 1000 times too soft (they sag by metres: the
    N/mm warning), an 'optimum' with the stiffness 1000 times higher (which does not)."""
    from dataclasses import dataclass

    import numpy as np

    from enginemount.analyses import runner
    from enginemount.analyses.base import AnalysisResult, Kind
    from enginemount.preparation.model import model_for

    f = variant(tmp_path, TABLE2, lambda d: d["mounts"]["symmetric"].update(
        stiffness={"x": 2.06e3, "y": 2.06e3, "z": 2.06e3}))
    problem = load_problem(f)
    model = model_for(problem)
    slip = "stiffness in N/mm instead of N/m"
    assert any(slip in w for w in runner.warnings_for(problem, model))

    @dataclass(frozen=True)
    class Stiffer(AnalysisResult):
        def design_values(self, model):
            v = np.array(model.values(), dtype=float)
            for a in "xyz":
                v[model.parameters.index(f"mounts.symmetric.stiffness.{a}")] *= 1000
            return v

    class StandIn(Kind):
        def run(self, problem, model, context):
            return Stiffer({})

    monkeypatch.setattr(runner, "analysis", lambda kind: StandIn())
    res = runner.run_problem(problem, model=model)
    assert [w for w in res.warnings if slip in w] == [
        w for w in res.warnings if w.startswith("at the start design: static deflection")]
    assert len([w for w in res.warnings if slip in w]) == 1


def test_a_sweeps_own_warnings_go_to_stderr_and_the_summary(tmp_path, capsys):
    """Collision candidates left unchecked by a small refinement budget: a warning on
    standard error and in summary.warnings, its count the summary's own."""
    f = variant(tmp_path, "paper-engine-study/figure7", lambda d: d["analysis"].update(
        speeds_hz={"start": 4.0, "stop": 7.0, "step": 0.5}, refine_budget=1))
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out), "--no-progress"]) == 0
    captured = capsys.readouterr()
    s = json.loads((out / "summary.json").read_text())
    skipped = [(d["label"], d["refinement"]["collision_candidates_skipped"])
               for d in s["series"] if d["refinement"]["collision_candidates_skipped"]]
    assert skipped
    for label, n in skipped:
        w = f"series {label}: {n} higher-order collision candidates not checked"
        assert any(x.startswith(w) for x in s["warnings"])
        assert f"warning: {w}" in captured.err and w not in captured.out


def test_each_sweep_series_has_its_own_rigid_body_modes(tmp_path):
    """A series that stiffens every mount 4 times has modes exactly twice the base
    series' (M unchanged, K scaled by 4): the Campbell diagram matches each series to
    its own modes and its scale covers the stiff series (it matched every series to the
    first one's modes and cut the plot at 1.3 times its highest)."""
    from enginemount.analyses.runner import run_problem
    from enginemount.preparation.model import model_for

    k = 2.06e6
    stiff = {f"mounts.symmetric.stiffness.{a}": 4 * k for a in "xyz"}
    f = variant(tmp_path, "paper-engine-study/figure7", lambda d: d["analysis"].update(
        speeds_hz={"start": 4.0, "stop": 6.0, "step": 1.0}, refine=False,
        series=[{"label": "base", "set": {}}, {"label": "stiff", "set": stiff}]))
    problem = load_problem(f)
    res = run_problem(problem, model=model_for(problem))
    base, four = (np.array(m) for m in res.modes_hz)
    np.testing.assert_allclose(four, 2 * base, rtol=1e-12)
    fig = res.figures()["campbell"]
    assert fig.axes[0].get_ylim()[1] == pytest.approx(1.3 * four.max())


def test_a_responses_solver_warnings_go_to_stderr_and_the_summary(tmp_path, capsys):
    """The paper engine (paper formulation) with the eps = 1/3 crank, undamped, inside its
    principal tongue:
    the periodic response warns that the homogeneous system is unstable, on standard
    error and in summary.warnings, once, and not on standard output."""
    def edit(d):
        d["formulation"] = "paper"                 # figure7's: its tongue peaks at 5.36 Hz
        d["engine"]["crankshaft"]["inertia"][2][2] = 5666.666667
        d["engine"]["crankshaft"]["allow_nonphysical_inertia"] = True
        d["mounts"]["symmetric"]["damping"] = {"x": 0.0, "y": 0.0, "z": 0.0}
        d["analysis"]["speed_hz"] = 5.36
    f = variant(tmp_path, "paper-engine-forced-study/response", edit)
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out), "--no-progress"]) == 0
    captured = capsys.readouterr()
    s = json.loads((out / "summary.json").read_text())
    assert s["instability_factor"] > 1
    unstable = [w for w in s["warnings"] if w.startswith("the homogeneous system is unstable")]
    assert len(unstable) == 1
    assert f"warning: {unstable[0]}" in captured.err and unstable[0] not in captured.out


def test_a_found_design_that_sags_is_told_of_static_limits_not_of_units(tmp_path):
    """The same sag (the paper's stiffness / 1000, computed here by the warning itself) in
    the user's values suggests a units slip; in a design found by the run it suggests a
    static limit, since the optimiser chose those values."""
    import numpy as np

    from enginemount.preparation.model import model_for
    from enginemount.preparation.plausibility import warnings_for

    problem = load_problem(variant(tmp_path, TABLE2, lambda d: None))
    model = model_for(problem)
    v = np.array(model.values(), dtype=float)
    for a in "xyz":
        v[model.parameters.index(f"mounts.symmetric.stiffness.{a}")] /= 1000
    found = [w for w in warnings_for(problem, model, v, found=True)
             if "static deflection" in w]
    assert len(found) == 1
    assert found[0].endswith("a static_limits entry would bound it")
    assert "N/mm" not in found[0]
    slipped = load_problem(variant(tmp_path, TABLE2, lambda d: d["mounts"][
        "symmetric"].update(stiffness={"x": 2.06e3, "y": 2.06e3, "z": 2.06e3})))
    own = [w for w in warnings_for(slipped, model_for(slipped)) if "static deflection" in w]
    assert own[0].split(":")[0] == found[0].split(":")[0]      # the same sag, in mm
    assert own[0].endswith("stiffness in N/mm instead of N/m?")


def test_an_optimisation_is_warned_of_its_start_design_not_of_the_mounts_it_replaces(
        tmp_path, capsys):
    """The file's mounts are the paper's (20 mm of sag); the design starts k_z 1000 times
    softer (a stiffness meant in N/mm): `check` warns of the start design's sag, which
    the mounts' own values would not show."""
    def soft_start(d):
        d["analysis"]["design"][0].update(lower=1.0e3, start=2.06e3)

    f = variant(tmp_path, DESIGN, soft_start)
    assert main(["check", str(f)]) == 0
    out = capsys.readouterr().out
    slip = [line for line in out.splitlines() if "static deflection under gravity" in line]
    assert len(slip) == 1 and slip[0].endswith("stiffness in N/mm instead of N/m?")
    assert main(["check", str(variant(tmp_path, DESIGN, lambda d: None))]) \
        == 0
    assert "static deflection" not in capsys.readouterr().out


def test_a_rho_max_that_allows_growth_is_warned(tmp_path, capsys):
    """rho_max = 1.5 accepts multipliers that grow a free vibration by 50 % per
    revolution; 1 + 1e-6 (the documented choice for undamped mounts) is not warned."""
    for rho, warned in ((1.5, True), (1 + 1e-6, False)):
        f = variant(tmp_path, DESIGN,
                    lambda d, r=rho: d["analysis"].update(rho_max=r))
        assert main(["check", str(f)]) == 0
        out = [line for line in capsys.readouterr().out.splitlines() if "rho_max" in line]
        assert bool(out) is warned
        if warned:
            assert out[0] == ("warning: rho_max = 1.5 lets a free vibration grow by 50 % per "
                              "revolution: the optimum may be parametrically unstable (use "
                              "rho_max < 1 with damped mounts, 1 + 1e-6 for undamped ones)")


def test_static_limits_that_even_the_stiffest_design_breaks_are_warned(tmp_path, capsys):
    """The paper engine (16.8 t with pistons and crank) on four mounts of at most 6e6 N/m
    sags m g / (4 k) = 6.9 mm: a 1 mm limit is infeasible, and check says so with that
    sag; the bundled 30 mm limit is not warned."""
    eng = study_view("paper-engine-design-study", "optimize")["engine"]
    mass = eng["frame"]["mass"] + eng["crankshaft"]["mass"] + sum(
        c["piston_mass"] for c in eng["cylinders"])
    sag_mm = 1e3 * mass * 9.80665 / (4 * 6.0e6)

    def tight(d):
        d["analysis"]["static_limits"] = [{"load_case": "gravity",
                                           "max_deflection": {"z": 0.001}}]

    assert main(["check", str(variant(tmp_path, DESIGN, tight))]) == 0
    out = [line for line in capsys.readouterr().out.splitlines() if "infeasible" in line]
    assert len(out) == 1 and f"still deflects {sag_mm:.3g} mm along z" in out[0]
    assert main(["check", str(variant(tmp_path, DESIGN, lambda d: None))]) \
        == 0
    assert "infeasible" not in capsys.readouterr().out


@pytest.mark.parametrize("code, kept", [(3, True), (0, False)])
def test_a_kinds_warning_about_the_problem_stays_unless_the_run_proved_it_wrong(
        tmp_path, monkeypatch, code, kept):
    """An optimisation's infeasible-looking limits are kept, as they are (not "at the
    start design"), on a run that failed, and dropped from one that met them."""
    from dataclasses import dataclass

    from enginemount.analyses import runner
    from enginemount.analyses.base import AnalysisResult, Kind
    from enginemount.preparation.model import model_for

    problem = load_problem(variant(tmp_path, TABLE2, lambda d: None))

    @dataclass(frozen=True)
    class Ended(AnalysisResult):
        @property                   # a property, as AnalysisResult's and optimize's are
        def exit_code(self):
            return code

    class StandIn(Kind):
        def run(self, problem, model, context):
            return Ended({})

        def start_warnings(self, problem, model):
            return ["the static limits look infeasible: ..."]

    monkeypatch.setattr(runner, "analysis", lambda kind: StandIn())
    res = runner.run_problem(problem, model=model_for(problem))
    assert ("the static limits look infeasible: ..." in res.warnings) is kept
    assert not any(w.startswith("at the start design: the static") for w in res.warnings)
