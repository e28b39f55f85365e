"""Issue 24 item 1: a study file (``analyses:``, named analyses of one engine): parsed
analysis by analysis with their own key paths, run with one model per distinct operating
point, written as one folder per analysis with the study's summary and report, ``--only``
keeping the others, ``check`` checking all."""

from __future__ import annotations

import copy
import html
import json
import re
import shutil

import numpy as np
import pytest
import yaml

import enginemount
from enginemount.analyses.study import ModelCache, run_study
from enginemount.cli import main
from enginemount.errors import ProblemError
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.problem.study import at_analysis, parse_study

MOUNTS = [{"position": [x, y, z], "stiffness": {"x": 1.2e5, "y": 0.9e5, "z": 2.2e5},
           "damping": {"x": 80, "y": 60, "z": 150}}
          for x, z in ((0.26, 0.05), (-0.3, -0.12)) for y in (0.21, -0.21)]


def study(*analyses, **top) -> dict:
    """An inline-4 on four mounts with two load cases and ``analyses``."""
    cyls = [{"piston_mass": 0.38, "offset": x, "phase_deg": p, "conrod_mass": 0.52,
             "conrod_cg": 0.038} for x, p in ((0.135, 0), (0.045, 180), (-0.045, 180),
                                             (-0.135, 0))]
    return {"name": "s1", "description": "a test study", "engine": {
        "frame": {"mass": 125.0, "inertia": [[5.8, 0, 0.25], [0, 9.6, 0], [0.25, 0, 8.9]]},
        "crankshaft": {"mass": 14.5, "inertia": [[0.03, 0, 0], [0, 0.262, 0], [0, 0, 0.255]],
                       "axis_offset": [0.0, 0.02, -0.09]},
        "crank_radius": 0.043, "conrod_length": 0.145, "cylinders": cyls},
        "mounts": copy.deepcopy(MOUNTS),
        "load_cases": [{"name": "full load", "drive_torque_Nm": 150},
                       {"name": "first gear", "drive_torque_Nm": 150, "gear_ratio": 2.0}],
        "analyses": list(analyses)} | top


MODES = {"name": "modes", "kind": "modes"}
STATIC = {"name": "static", "kind": "static"}
BALANCE = {"name": "balance", "kind": "balance", "speed_hz": "3000 rpm", "orders": 4}
BY_SPEED = {"name": "by-speed", "kind": "balance",
            "speeds_hz": {"start": "1000 rpm", "stop": "5000 rpm", "step": "1000 rpm"},
            "orders": 4}


def test_each_analysis_is_its_single_analysis_view():
    s = parse_study(study(MODES, STATIC, BALANCE))
    assert s.name == "s1" and s.names == ["modes", "static", "balance"]
    p = s.problem("balance")
    assert p.where == "analyses[2]" and p.analysis_name == "balance"
    assert p.source["analysis"] == {"kind": "balance", "speed_hz": "3000 rpm", "orders": 4}
    assert "analyses" not in p.source
    alone = parse_problem(p.source)
    assert alone.analysis == p.analysis and alone.plant == p.plant
    assert p.plant.speed_hz == pytest.approx(50.0)        # each at its own nominal speed
    assert s.problem("static").plant.speed_hz == 1.0       # the placeholder, as alone


@pytest.mark.parametrize("edit, match", [
    (lambda d: d.update(analysis={"kind": "modes"}), r"^analyses: give either analysis"),
    (lambda d: d.update(analyses=[]), r"^analyses: must not be empty"),
    (lambda d: d.update(analyses={"kind": "modes"}), r"^analyses: must be a list"),
    (lambda d: d["analyses"].append("modes"), r"^analyses\[2\]: must be a mapping"),
    (lambda d: d["analyses"].append({"kind": "modes"}), r"^analyses\[2\]\.name: missing"),
    (lambda d: d["analyses"].append({"name": "a/b", "kind": "modes"}),
     r"^analyses\[2\]\.name: must be a folder-safe string"),
    (lambda d: d["analyses"].append({"name": "Modes", "kind": "modes"}),
     r"^analyses\[2\]\.name: 'Modes' is the name of analyses\[0\] already"),
    (lambda d: d["analyses"].append({"name": "summary.json", "kind": "modes"}),
     r"^analyses\[2\]\.name: 'summary.json' is a file of the study's results folder"),
    (lambda d: d["analyses"].append({"name": "x", "kind": "nope"}),
     r"^analyses\[2\]\.kind: unknown analysis kind 'nope'"),
    (lambda d: d["analyses"].append({"name": "x", "kind": "balance"}),
     r"^analyses\[2\]\.speed_hz: missing required key"),
    (lambda d: d["analyses"].append({"name": "x", "kind": "balance", "speed_hz": 50,
                                     "speeed": 1}),
     r"^analyses\[2\]\.speeed: unknown key"),
    (lambda d: d["analyses"].append(BY_SPEED | {"speeds_hz": {"start": "1000 rpm",
                                                              "stop": "900 rpm",
                                                              "step": "-40 rpm"}}),
     r"^analyses\[2\]\.speeds_hz\.step: must be > 0(\.0)?, got -40 rpm"),
    (lambda d: d["engine"]["cylinders"][0].update(piston_mass=-1),
     r"^engine\.cylinders\[0\]\.piston_mass: must be > 0"),
    (lambda d: d.update(operating_point="nope"), r"^operating_point: unknown load case"),
])
def test_mistakes_name_their_key_in_the_study(edit, match):
    data = study(MODES, STATIC)
    edit(data)
    with pytest.raises(ProblemError, match=match):
        parse_study(data)


def test_a_study_mapping_is_not_a_single_problem():
    with pytest.raises(ProblemError, match=r"^analyses: a study"):
        parse_problem(study(MODES))


def test_errors_of_a_view_move_to_the_analysis_in_the_study():
    exc = at_analysis(ProblemError("analysis.design[1].parameter",
                                   "'x' is already set by analysis.design[0]; the analysis "
                                   "says so"), "analyses[3]")
    assert exc.path == "analyses[3].design[1].parameter"
    assert exc.message == "'x' is already set by analyses[3].design[0]; the analysis says so"
    assert at_analysis(ProblemError("engine.gas", "m"), "analyses[0]").path == "engine.gas"


def test_a_kind_check_error_is_located_in_the_study(tmp_path):
    bad = {"name": "th", "kind": "time_history", "speed_hz": 30.0, "periods": 2,
           "dofs": ["phi9"]}
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(study(MODES, bad)))
    with pytest.raises(ProblemError, match=r"^analyses\[1\]\.dofs\[0\]: unknown DOF 'phi9'"):
        enginemount.check(enginemount.load_problem(path))


def test_one_model_per_distinct_operating_point():
    s = parse_study(study(MODES, STATIC, BALANCE, BY_SPEED))
    cache = ModelCache()
    models = [cache.model(p) for p in s.problems]
    assert cache.built == 1             # linear mounts: the speed is only a default value
    for p, m in zip(s.problems, models, strict=True):
        assert m.values()[m.parameters.index("speed_hz")] == pytest.approx(p.plant.speed_hz)
        assert m.coefficients is models[0].coefficients          # the Functions shared
    # a curve linearised at the operating point: one model for the one operating point
    cache = ModelCache()
    for p in parse_study(curved()).problems:
        cache.model(p)
    assert cache.built == 1
    # hysteretic mounts: the stand-in dashpots sit at the modes of the nominal speed
    cache = ModelCache()
    for p in parse_study(curved(loss=True)).problems:
        cache.model(p)
    assert cache.built == 3             # 1 Hz (modes), 50 Hz (twice), 16.7 Hz


def curved(loss: bool = False) -> dict:
    """The study with mounts[0] on a progressive z curve (and every mount with a loss
    factor), linearised at full load."""
    data = study(MODES, BALANCE, BALANCE | {"name": "b2"}, BY_SPEED,
                 operating_point="full load")
    data["mounts"][0]["stiffness"].pop("z")
    data["mounts"][0]["curve"] = {"z": {"deflection": [-0.01, 0.0, 0.01],
                                        "force": [-4000.0, 0.0, 2500.0]}}
    if loss:
        for m in data["mounts"]:
            m.pop("damping")
            m["loss_factor"] = {"x": 0.1, "y": 0.1, "z": 0.15}
    return data


@pytest.mark.parametrize("loss", [False, True])
def test_prepared_mounts_give_each_analysis_the_model_it_has_alone(loss):
    """Shared or not, every analysis' model has the coefficients its single-analysis
    file builds: the mean stiffness at its own nominal speed and the forcing."""
    s = parse_study(curved(loss))
    cache = ModelCache()
    for p in s.problems:
        shared = cache.model(p)
        alone = model_for(parse_problem(p.source))
        v_s, v_a = shared.values(), alone.values()
        np.testing.assert_allclose(v_s, v_a, rtol=1e-14, atol=0)
        for name in ("K_mounts", "F_static"):
            np.testing.assert_allclose(np.array(shared.functions[name](v_s)),
                                       np.array(alone.functions[name](v_a)),
                                       rtol=1e-12, atol=1e-9)
        t = np.linspace(0.0, 0.05, 5)
        for name in ("D", "F"):
            for x in t:
                np.testing.assert_allclose(np.array(shared.functions[name](x, v_s)),
                                           np.array(alone.functions[name](x, v_a)),
                                           rtol=1e-12, atol=1e-9)


def test_a_study_runs_each_analysis_as_it_runs_alone():
    s = parse_study(study(MODES, BALANCE, BY_SPEED))
    result = run_study(s)
    assert result.models_built == 1 and result.exit_code == 0
    for p, r in zip(s.problems, result.results, strict=True):
        alone = enginemount.run(parse_problem(p.source)).summary()
        got = r.summary()
        assert got["analysis_name"] == p.analysis_name and got["kind"] == alone["kind"]
        for key in ("free_force_N", "free_moment_cm_N_m", "modes"):
            if key in alone:
                assert json.dumps(enginemount_jsonable(got[key])) == \
                    json.dumps(enginemount_jsonable(alone[key]))


def enginemount_jsonable(x):
    from enginemount.report.tables import jsonable

    return jsonable(x)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    path = root / "s1.yaml"
    path.write_text(yaml.safe_dump(study(MODES, STATIC, BALANCE), sort_keys=False))
    out = root / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    return path, out


def test_one_command_writes_a_folder_per_analysis_and_the_study_s_summary(written):
    path, out = written
    top = json.loads((out / "summary.json").read_text())
    assert top["kind"] == "study" and top["name"] == "s1" and top["exit_code"] == 0
    assert [e["name"] for e in top["analyses"]] == ["modes", "static", "balance"]
    for e in top["analyses"]:
        sub = out / e["folder"]
        own = json.loads((sub / "summary.json").read_text())
        assert own["kind"] == e["kind"] and own["analysis_name"] == e["name"]
        assert e["verdict"] and e["exit_code"] == 0 and e["this_run"] is True
        listed = json.loads((sub / "manifest.json").read_text())["files"]
        assert sorted(listed) == sorted(p.name for p in sub.iterdir())
        assert {"report.html", "problem.yaml", "summary.json"} <= set(listed)
    listed = json.loads((out / "manifest.json").read_text())["files"]
    assert sorted(listed) == sorted(["balance", "manifest.json", "modes", "problem.yaml",
                                     "report.html", "static", "summary.json"])
    assert (out / "problem.yaml").read_text() == path.read_text()
    assert top["models_built"] == 1


def test_an_analysis_folder_s_problem_file_runs_alone_to_the_same_numbers(written, tmp_path):
    _, out = written
    assert main(["run", str(out / "balance" / "problem.yaml"), "--out",
                 str(tmp_path / "b")]) == 0
    again = json.loads((tmp_path / "b" / "summary.json").read_text())
    study_run = json.loads((out / "balance" / "summary.json").read_text())
    assert again["free_force_N"] == study_run["free_force_N"]
    # named <study>-<analysis>: run alone without --out it does not replace the study
    assert again["name"] == "s1-balance"


def test_the_study_report_has_every_analysis_and_links_between_them(written):
    _, out = written
    page = (out / "report.html").read_text()
    assert not re.search(r"(src|href)\s*=\s*['\"](?!data:|#)", page)
    assert "<script" not in page
    for name in ("modes", "static", "balance"):
        assert f"href='#a-{name}'" in page and f"id='a-{name}'" in page
    top = json.loads((out / "summary.json").read_text())
    for e in top["analyses"]:
        assert html.escape(e["verdict"]) in page
    force = json.loads((out / "balance" / "summary.json").read_text())["free_force_N"]
    assert f"{max(max(r) for r in force):.4g}" in page       # the free-force table


def test_only_runs_one_and_keeps_the_others(written, tmp_path, capsys):
    path, out = written
    before = (out / "modes" / "modes.csv").read_text()
    stamp = json.loads((out / "static" / "summary.json").read_text())
    assert main(["run", str(path), "--out", str(out), "--only", "balance"]) == 0
    top = json.loads((out / "summary.json").read_text())
    assert [(e["name"], e["this_run"]) for e in top["analyses"]] == [
        ("modes", False), ("static", False), ("balance", True)]
    assert not any(e.get("stale") for e in top["analyses"])      # the same study file
    assert (out / "modes" / "modes.csv").read_text() == before
    assert json.loads((out / "static" / "summary.json").read_text()) == stamp
    assert "from an earlier run of the study" in (out / "report.html").read_text()
    # the shared engine changed since: the kept analyses are marked stale and warned
    changed = study(MODES, STATIC, BALANCE)
    changed["engine"]["frame"]["mass"] = 140.0
    moved = tmp_path / "changed.yaml"
    moved.write_text(yaml.safe_dump(changed, sort_keys=False))
    copy_out = tmp_path / "copy"
    shutil.copytree(out, copy_out)
    capsys.readouterr()
    assert main(["run", str(moved), "--out", str(copy_out), "--only", "balance"]) == 0
    top = json.loads((copy_out / "summary.json").read_text())
    assert [(e["name"], e.get("stale", False)) for e in top["analyses"]] == [
        ("modes", True), ("static", True), ("balance", False)]
    err = capsys.readouterr().err
    for name in ("modes", "static"):
        assert (f"warning: {name}: kept from an earlier run of the study on other inputs"
                in err)
    # another study's results in the folder: nothing of them is kept
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump(study(MODES, STATIC, BALANCE) | {"name": "s2"}))
    mixed = tmp_path / "mixed"
    shutil.copytree(out, mixed)
    assert main(["run", str(other), "--out", str(mixed), "--only", "balance"]) == 0
    assert sorted(p.name for p in mixed.iterdir() if p.is_dir()) == ["balance"]
    # into a new folder there is nothing to keep
    fresh = tmp_path / "fresh"
    assert main(["run", str(path), "--out", str(fresh), "--only", "static"]) == 0
    assert sorted(p.name for p in fresh.iterdir() if p.is_dir()) == ["static"]


def test_only_names_an_analysis_of_a_study(written, tmp_path, capsys):
    path, out = written
    assert main(["run", str(path), "--out", str(tmp_path / "x"), "--only", "nope"]) == 2
    err = capsys.readouterr().err
    assert "--only: no analysis named 'nope' in study 's1'; its analyses are modes, static, " \
           "balance" in err
    single = tmp_path / "one.yaml"
    one = study()
    one.pop("analyses")
    one["analysis"] = {"kind": "modes"}
    single.write_text(yaml.safe_dump(one))
    assert main(["run", str(single), "--only", "modes"]) == 2
    assert "--only: names an analysis of a study" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_check_checks_every_analysis_and_names_shared_warnings_once(tmp_path, capsys):
    data = study(MODES, STATIC, BALANCE)
    data["load_cases"].append({"name": "stall", "drive_torque_Nm": 1500})   # lifts off
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "ok: study s1 (3 analyses, 1 model)"
    assert [x.split(" (")[0] for x in out[1:4]] == ["ok: s1/modes", "ok: s1/static",
                                                    "ok: s1/balance"]
    tension = [x for x in out if "tension in load case 'stall'" in x]
    assert tension and all(x.startswith("warning: all analyses: ") for x in tension)
    assert len(tension) == len(set(tension))


def test_a_user_s_file_in_an_analysis_folder_is_never_deleted(written, tmp_path, capsys):
    path, out = written
    mine = out / "static" / "notes.txt"
    mine.write_text("mine")
    try:
        assert main(["run", str(path), "--out", str(out)]) == 2
        assert "its folder static/ holds files enginemount did not write (notes.txt)" in \
            capsys.readouterr().err
        assert mine.read_text() == "mine"
    finally:
        mine.unlink()


def test_the_api_loads_runs_and_writes_a_study(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(study(MODES, BALANCE)))
    s = enginemount.load_problem(path)
    assert isinstance(s, enginemount.Study)
    one = enginemount.load_problem(path, analysis="balance")
    assert one.kind == "balance" and one.source["analysis"]["speed_hz"] == "3000 rpm"
    r = enginemount.run(s, only="balance")
    assert [x.summary()["kind"] for x in r.results] == ["balance"]
    files = enginemount.write(r, tmp_path / "w", path.read_text())
    assert {f.name for f in files} == {"balance", "manifest.json", "problem.yaml",
                                       "report.html", "summary.json"}
    assert enginemount.check(s)[0] == "ok: study s1 (2 analyses, 1 model)"
    with pytest.raises(ProblemError, match=r"^analysis: .* has one analysis"):
        enginemount.load_problem(tmp_path / "w" / "balance" / "problem.yaml",
                                 analysis="balance")
    assert np.isfinite(r.results[0].summary()["free_force_N"]).all()


@pytest.mark.parametrize("analyses, match", [
    ((MODES, STATIC, BALANCE | {"orderz": 3}), "analyses[2].orderz: unknown key"),
    ((MODES, STATIC, MODES), "analyses[2].name: 'modes' is the name of analyses[0]"),
])
@pytest.mark.parametrize("command", ["run", "check"])
def test_bad_input_in_one_analysis_exits_2_naming_the_key_and_writes_nothing(
        tmp_path, capsys, analyses, match, command):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(study(*analyses), sort_keys=False))
    out = tmp_path / "out"
    argv = [command, str(path)] + (["--out", str(out)] if command == "run" else [])
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0] and "Traceback" not in err[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]


def test_the_builder_is_called_once_per_distinct_operating_point(monkeypatch):
    """A spy on the model builder the study calls (not the cache's own count): four
    analyses on linear mounts build one model; on hysteretic mounts, whose stand-in
    dashpots depend on the nominal speed, one per nominal speed."""
    import enginemount.analyses.study as study_module

    calls = []
    real = study_module.model_for

    def spy(problem):
        calls.append(problem.analysis_name)
        return real(problem)

    monkeypatch.setattr(study_module, "model_for", spy)
    result = run_study(parse_study(study(MODES, STATIC, BALANCE, BY_SPEED)))
    assert calls == ["modes"] and result.models_built == 1
    calls.clear()
    check = enginemount.check(parse_study(curved(loss=True)))
    assert calls == ["modes", "balance", "by-speed"]      # b2 shares balance's 3000 rpm
    assert check[0] == "ok: study s1 (4 analyses, 3 models)"


def test_a_pressure_map_s_mean_torque_makes_one_operating_point_per_speed():
    """A full-load case with drive_torque_Nm: mean_gas on a map of two tables: its mean
    torque, and so the curve mounts' operating point, is read at each analysis' nominal
    speed; analyses at one speed, or held at the same end table, share a model."""
    from fixtures import pressure_table as table

    data = curved()
    del data["load_cases"][1]
    data["load_cases"][0]["drive_torque_Nm"] = "mean_gas"
    data["engine"]["cycle"] = "four_stroke"
    for c, tdc in zip(data["engine"]["cylinders"], (90, 630, 270, 450), strict=True):
        c["firing_tdc_deg"] = tdc
    data["engine"]["gas"] = {"bore": 0.086, "map": [{"speed_hz": 20.0, **table(4e6)},
                                                   {"speed_hz": 60.0, **table(7e6)}]}
    data["analyses"] = [MODES, BALANCE | {"speed_hz": 10.0}, BALANCE | {"name": "b2",
                                                                       "speed_hz": 40.0},
                        BALANCE | {"name": "b3", "speed_hz": 40.0}]
    s = parse_study(data)
    cache = ModelCache()
    models = [cache.model(p) for p in s.problems]
    assert cache.built == 2        # 1 Hz and 10 Hz hold the 20 Hz table; 40 Hz twice
    torques = [m.operating_point["balanced_drive_torque_Nm"] for m in models]
    alone = [model_for(parse_problem(p.source)).operating_point["balanced_drive_torque_Nm"]
             for p in s.problems]
    np.testing.assert_allclose(torques, alone, rtol=1e-12)
    assert torques[0] == torques[1] != torques[2] == torques[3]


def test_an_interrupt_in_a_later_analysis_writes_nothing(tmp_path, monkeypatch, capsys):
    """Ctrl-C while the second analysis runs: exit 130, one line, no results folder
    (the first analysis' results are not written alone either)."""
    import enginemount.analyses.study as study_module

    real = study_module.run_problem

    def interrupted(problem, context, model):
        if problem.analysis_name == "balance":
            raise KeyboardInterrupt
        return real(problem, context, model)

    monkeypatch.setattr(study_module, "run_problem", interrupted)
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(study(MODES, BALANCE, STATIC)))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 130
    err = [x for x in capsys.readouterr().err.splitlines() if not x.startswith("[")]
    assert err == ["interrupted; nothing written"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]


def test_an_analysis_not_to_be_trusted_is_written_and_gives_the_study_exit_3(
        tmp_path, monkeypatch, capsys):
    """One analysis whose result says exit 3 (as an optimisation that did not converge):
    every folder is written, the study's summary and the line on stderr name it, exit 3."""
    from enginemount.analyses.balance import BalanceAnalysis

    monkeypatch.setattr(BalanceAnalysis, "exit_code", property(lambda self: 3))
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(study(MODES, BALANCE)))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) == 3
    top = json.loads((out / "summary.json").read_text())
    assert top["exit_code"] == 3
    assert [(e["name"], e["exit_code"]) for e in top["analyses"]] == [("modes", 0),
                                                                      ("balance", 3)]
    assert (out / "modes" / "summary.json").is_file()
    assert (out / "balance" / "summary.json").is_file()
    err = capsys.readouterr().err
    assert f"error: {path}: balance: free forces on rigid supports" in err


def test_a_study_s_optimisation_writes_its_optimized_yaml_and_design_table(tmp_path):
    """The small paper-engine design problem as one analysis of a study: its folder has
    the optimize kind's files with optimized.yaml (a valid problem of its own, in the
    units typed), and the study page its design-variable table."""
    from fixtures import small_problem

    d = small_problem()
    d["name"] = "opt-small"
    d["analyses"] = [MODES, {"name": "design"} | d.pop("analysis")]
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-progress"]) in (0, 3)
    top = json.loads((out / "summary.json").read_text())
    assert [e["kind"] for e in top["analyses"]] == ["modes", "optimize"]
    folder = out / "design"
    assert {"optimized.yaml", "design.csv", "summary.json"} <= {p.name for p in
                                                               folder.iterdir()}
    assert main(["check", str(folder / "optimized.yaml")]) == 0
    page = (out / "report.html").read_text()
    own = json.loads((folder / "summary.json").read_text())
    assert "design variables" in page
    for row in own["design"]:
        assert html.escape(row["parameter"]) in page


def test_each_optimisation_of_a_study_writes_an_optimized_yaml_of_its_own_name():
    """Two optimisations of one study write optimized.yaml files of different names
    (``<study>-<analysis>-optimized``), so that running both never sends them to one
    results folder; a single-analysis file keeps ``<name>-optimized``."""
    from types import SimpleNamespace

    import yaml as _yaml

    from enginemount.analyses.optimize import _optimized_yaml
    from enginemount.design.spec import design_problem
    from enginemount.problem import load_problem
    from fixtures import PROBLEMS

    study = load_problem(PROBLEMS / "paper-engine-design-study.yaml")
    names = set()
    for p in study.problems:
        if p.kind != "optimize":
            continue
        design = design_problem(p.analysis).design
        res = SimpleNamespace(optimum=[v.start for v in design], message="test")
        text = _optimized_yaml(p, res, design)
        names.add(_yaml.safe_load(text)["name"])
        assert f"{study.name}-{p.analysis_name}-optimized" in names
    assert len(names) >= 2
    single = load_problem(PROBLEMS / "inline4-optimize.yaml")
    assert single.view_name == "inline4-optimize"
