"""Bad input: one clear message naming the key path, exit code 2, nothing written."""

import copy
from pathlib import Path

import pytest
import yaml

from enginemount import ProblemError
from enginemount.analyses.runner import check_problem
from enginemount.cli import main
from enginemount.problem import load_problem, parse_problem
from fixtures import study_view

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


@pytest.fixture
def base():
    return study_view("table2-example1-study", "table2-example1")


def mutate(data, path, value):
    """Set (or with value=DELETE remove) the entry at a dotted path with [i] indices."""
    parts = []
    for seg in path.replace("]", "").split("."):
        name, *idx = seg.split("[")
        parts.append(name)
        parts.extend(int(i) for i in idx)
    d = data
    for p in parts[:-1]:
        d = d[p]
    if value is DELETE:
        del d[parts[-1]]
    else:
        d[parts[-1]] = value
    return data


class _Delete:
    """The marker of a key to remove; its repr names it, so that test ids are the same in
    every process (pytest-xdist compares them)."""

    def __repr__(self) -> str:
        return "DELETE"


DELETE = _Delete()

CASES = [
    # (path, value, expected key path in the message, expected words)
    ("engin", {}, "engin", "unknown key; did you mean 'engine'"),
    ("engine.frame.mas", 1.0, "engine.frame.mas", "unknown key; did you mean 'mass'"),
    ("engine.cylinders[2].pistn_mass", 81, "engine.cylinders[2].pistn_mass", "unknown key"),
    ("engine.crank_radius", DELETE, "engine.crank_radius", "missing required key"),
    ("engine.cylinders[1].crank_radius", 2.0, "engine.cylinders[1].crank_radius", "l < l2"),
    ("engine.cylinders[1].conrod_cg", 2.0, "engine.cylinders[1].conrod_cg", "between"),
    ("engine.cylinders[1].conrod_mass", 2.0, "engine.cylinders[1].conrod_mass",
     "formulation paper lumps"),
    ("engine.cylinders[1].bank_deg", 30.0, "engine.cylinders[1].bank_deg", "vertical"),
    ("engine.rotors", [{"mass": 1, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                        "position": [0, 0, 0], "axis": [1, 0, 0], "speed_ratio": 2}],
     "engine.rotors", "no further rotors"),
    ("mounts.symmetric.stiffness.z", DELETE, "mounts.symmetric.stiffness.z", "missing"),
    ("analysis", DELETE, "analysis", "missing required key"),
    ("engine.frame.mass", "heavy", "engine.frame.mass", "must be a number, or 'VALUE UNIT'"),
    ("engine.frame.mass", True, "engine.frame.mass", "must be a number"),
    ("engine.cylinders[3].offset", [1, 2], "engine.cylinders[3].offset", "must be a number"),
    ("engine.frame.mass", 0, "engine.frame.mass", "must be > 0, got 0"),
    ("engine.cylinders[3].piston_mass", -81, "engine.cylinders[3].piston_mass", "must be > 0"),
    ("engine.crankshaft.mass", -1.0, "engine.crankshaft.mass", "must be > 0"),
    ("engine.crank_radius", 0.0, "engine.crank_radius", "must be > 0"),
    ("engine.conrod_length", -1.162, "engine.conrod_length", "must be > 0"),
    ("mounts.symmetric.half_width", 0, "mounts.symmetric.half_width", "must be > 0"),
    ("mounts.symmetric.height", -1.2, "mounts.symmetric.height", "must be > 0"),
    ("mounts.symmetric.stiffness.y", -5.0, "mounts.symmetric.stiffness.y", "must be >= 0"),
    ("engine.crankshaft.unbalance_radius", -0.1, "engine.crankshaft.unbalance_radius", ">= 0"),
    ("engine.crank_radius", 1.2, "engine.crank_radius", "l < l2"),
    ("engine.crank_radius", 1.162, "engine.crank_radius", "l < l2"),
    ("engine.cylinders", [], "engine.cylinders", "at least one cylinder"),
    ("engine.frame.inertia", [[1, 2, 0], [0, 1, 0], [0, 0, 1]], "engine.frame.inertia",
     "symmetric"),
    ("engine.frame.inertia", [[1, 0, 0], [0, -1, 0], [0, 0, 1]], "engine.frame.inertia",
     "positive definite"),
    ("engine.frame.inertia", [[100, 0, 0], [0, 10, 0], [0, 0, 10]], "engine.frame.inertia",
     "triangle inequality"),
    ("engine.crankshaft.inertia", [[300, 0, 0], [0, 8500, 0], [0, 0, 5667]],
     "engine.crankshaft.inertia", "triangle inequality"),
    ("engine.frame.inertia", [[1, 0], [0, 1]], "engine.frame.inertia", "3 x 3"),
    ("engine.frame.mass", float("nan"), "engine.frame.mass", "must be finite"),
    ("mounts.symmetric.half_length", float("inf"), "mounts.symmetric.half_length", "finite"),
    ("engine.crankshaft.axis_offset", [0, 0], "engine.crankshaft.axis_offset", "3 entries"),
    ("analysis.kind", "eigen", "analysis.kind", "unknown analysis kind 'eigen'"),
    ("analysis.kind", DELETE, "analysis.kind", "missing required key"),
    ("analysis.speed_hz", 0, "analysis.speed_hz", "must be > 0"),
    ("analysis.speed_hz", -5.5, "analysis.speed_hz", "must be > 0"),
    ("analysis.speed_hz", DELETE, "analysis.speed_hz", "missing required key"),
    ("analysis.steps", 0, "analysis.steps", "must be >= 1"),
    ("analysis.steps", 10.5, "analysis.steps", "integer"),
    ("analysis.accuracy", -1e-8, "analysis.accuracy", "must be > 0"),
    ("analysis.spead_hz", 5.5, "analysis.spead_hz", "unknown key"),
    ("analysis.integrator", "rk5", "analysis.integrator", "must be 'rk4', 'hill'"),
    ("formulation", "exact", "formulation", "unknown formulation 'exact'"),
    ("name", "bad/name", "name", "folder-safe"),
    ("mounts", 3, "mounts", "must be"),
    ("mounts", [], "mounts", "at least one mount"),
    ("mounts", [{"position": [0, 0], "stiffness": {"x": 1, "y": 1, "z": 1}}], "mounts[0].position",
     "3 entries"),
    ("gravity", -9.81, "gravity", ">= 0"),
]


@pytest.mark.parametrize("path, value, where, words", CASES,
                         ids=[f"{c[0]}={c[1]!r}"[:60] for c in CASES])
def test_bad_input_names_key_path(base, path, value, where, words):
    data = mutate(copy.deepcopy(base), path, value)
    with pytest.raises(ProblemError) as info:
        parse_problem(data)
    assert info.value.path == where
    assert words in info.value.message
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("path, value, where, words", [
    ("engine.cylinders[1].conrod_mass", -2.0, "engine.cylinders[1].conrod_mass", ">= 0"),
    ("engine.rotors", [{"mass": 1, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                        "position": [0, 0, 0], "axis": [0, 0, 0], "speed_ratio": 2}],
     "engine.rotors[0].axis", "zero vector"),
    ("engine.rotors", [{"mass": 1, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                        "position": [0, 0], "axis": [1, 0, 0], "speed_ratio": 2}],
     "engine.rotors[0].position", "3 entries"),
    ("analysis.formulations", ["paper", "exact"], "analysis.formulations[1]", "unknown"),
])
def test_bad_input_consistent(base, path, value, where, words):
    base["formulation"] = "consistent"
    data = mutate(copy.deepcopy(base), path, value)
    with pytest.raises(ProblemError) as info:
        parse_problem(data)
    assert info.value.path == where
    assert words in info.value.message


@pytest.mark.parametrize("loads, where, words", [
    ([{"type": "force", "amplitude": 10, "order": 2, "direction": [0, 0, 1]}], "loads[0].point",
     "point of application"),
    ([{"type": "moment", "amplitude": 10, "order": 2, "direction": [0, 0, 0]}],
     "loads[0].direction", "zero vector"),
    ([{"type": "torque", "amplitude": 10, "order": 2, "direction": [1, 0, 0]}], "loads[0].type",
     "must be"),
    ([{"type": "moment", "amplitude": 10, "order": 0, "direction": [1, 0, 0]}], "loads[0].order",
     "> 0"),
    ({"type": "moment"}, "loads", "must be a list"),
])
def test_bad_loads(base, loads, where, words):
    base["formulation"] = "consistent"
    base["loads"] = loads
    with pytest.raises(ProblemError) as info:
        parse_problem(base)
    assert info.value.path == where
    assert words in info.value.message


@pytest.mark.parametrize("analysis, where, words", [
    ({"kind": "response"}, "analysis.speed_hz", "missing"),
    ({"kind": "response", "speed_hz": 5, "method": "euler"}, "analysis.method", "must be"),
    ({"kind": "response", "speed_hz": 5, "degree": 0}, "analysis.degree", ">= 1"),
    ({"kind": "compare"}, "analysis.speeds_hz", "missing"),
    ({"kind": "compare", "speeds_hz": [5, 0]}, "analysis.speeds_hz[1]", "> 0"),
])
def test_bad_response_input(base, analysis, where, words):
    base["analysis"] = analysis
    with pytest.raises(ProblemError) as info:
        parse_problem(base)
    assert info.value.path == where
    assert words in info.value.message


def test_default_formulation_is_consistent(base):
    del base["formulation"]
    assert parse_problem(base).formulation == "consistent"


def sweep_problem(base, **analysis):
    base["analysis"] = {"kind": "sweep", "speeds_hz": {"start": 1.0, "stop": 2.0, "step": 0.5},
                        **analysis}
    return base


@pytest.mark.parametrize("analysis, where, words", [
    ({"speeds_hz": {"start": 2.0, "stop": 1.0, "step": 0.5}}, "analysis.speeds_hz", "stop"),
    ({"speeds_hz": [1.0, -2.0]}, "analysis.speeds_hz[1]", "must be > 0"),
    ({"series": [{"label": "a", "set": {"engine.crankshaft.inertia.zzz": 1.0}}]},
     "analysis.series[0].set.engine.crankshaft.inertia.zzz", "did you mean"),
    ({"series": [{"label": "a", "set": {"engine.frame.mass": -1.0}}]},
     "analysis.series[0].set: engine.frame.mass", "must be > 0"),
    ({"series": [{"label": "a", "set": {"engine.crankshaft.inertia.zz": 5667}}]},
     "analysis.series[0].set: engine.crankshaft.inertia", "triangle inequality"),
])
def test_bad_sweep_input(base, analysis, where, words):
    with pytest.raises(ProblemError) as info:
        check_problem(parse_problem(sweep_problem(base, **analysis)))
    assert info.value.path == where
    assert words in info.value.message


@pytest.mark.parametrize("sdof, analysis, where, words", [
    ({"delta": 1.0, "eps": 1.0}, {"kind": "multipliers"}, "sdof.eps", "must be < 1"),
    ({"delta": 0.0, "eps": 0.2}, {"kind": "multipliers"}, "sdof.delta", "must be > 0"),
    ({}, {"kind": "chart", "x": {"parameter": "delta", "start": 0.1, "stop": 2, "num": 3},
          "y": {"parameter": "eps", "start": 0.0, "stop": 1.0, "num": 3}},
     "analysis.y: eps", "must be < 1"),
    ({}, {"kind": "chart", "x": {"parameter": "dlta", "start": 0.1, "stop": 2, "num": 3},
          "y": {"parameter": "eps", "start": 0.0, "stop": 0.5, "num": 3}},
     "analysis.x.parameter", "did you mean"),
    ({}, {"kind": "chart", "x": {"parameter": "delta", "start": 0.1, "stop": 2, "num": 1},
          "y": {"parameter": "eps", "start": 0.0, "stop": 0.5, "num": 3}},
     "analysis.x.num", ">= 2"),
])
def test_bad_sdof_input(sdof, analysis, where, words):
    data = {"name": "s", "sdof": sdof, "analysis": analysis}
    with pytest.raises(ProblemError) as info:
        check_problem(parse_problem(data))
    assert info.value.path == where
    assert words in info.value.message


def test_time_history_initial_length(base):
    base["analysis"] = {"kind": "time_history", "speed_hz": 5.0, "initial": {"qdot": [0, 1]}}
    with pytest.raises(ProblemError, match="6 entries"):
        check_problem(parse_problem(base))


@pytest.mark.parametrize("text, words", [
    ("name: [unclosed", "not valid YAML"),
    ("- a\n- b\n", "must be a mapping"),
    ("name: x\nname: y\n", "duplicate key 'name'"),
])
def test_bad_yaml(tmp_path, text, words):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    with pytest.raises(ProblemError, match=words):
        load_problem(f)


def test_yaml_floats_without_dot_are_numbers(tmp_path):
    """PyYAML reads 2.06e6 as a string (YAML 1.1); our loader reads it as a number."""
    p = load_problem(PROBLEMS / "table2-example1-study.yaml", "table2-example1")
    assert p.plant.mounts.stiffness.z == pytest.approx(2.06e6)


def test_cli_bad_input_exit_code_and_nothing_written(tmp_path, capsys, base):
    mutate(base, "engine.cylinders[3].piston_mass", -81)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(base))
    out = tmp_path / "out"
    code = main(["run", str(f), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [f]
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert "engine.cylinders[3].piston_mass: must be > 0, got -81" in lines[0]
    assert main(["check", str(f)]) == 2


def test_cli_debug_shows_traceback(tmp_path, base):
    mutate(base, "engine.frame.mass", -1.0)
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(base))
    with pytest.raises(ProblemError):
        main(["run", str(f), "--debug", "--out", str(tmp_path / "o")])


def test_cli_missing_file(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.yaml")]) == 2
    assert "cannot read" in capsys.readouterr().err


@pytest.mark.parametrize("name, edit, where, words", [
    ("paper-engine-study/figure7", lambda a: a.update(speeds_hz=[5.0, 5.5, 5.0]),
     "analysis.speeds_hz", "lists 5 Hz twice"),
    ("paper-engine-study/figure7", lambda a: a["series"][1].update(label=a["series"][0]["label"]),
     "analysis.series[1].label", "is already the label of analysis.series[0]"),
    ("figure8", lambda a: a.update(periods=3, duration_s=1.0), "analysis.periods",
     "give duration_s or periods, not both"),
])
def test_contradictory_or_repeated_entries_are_refused(name, edit, where, words):
    """Entries that were accepted although they repeat or contradict each other."""
    if "/" in name:                     # an analysis of a study, as a file of its own
        data = study_view(*name.split("/"))
    else:
        data = yaml.safe_load((Path(__file__).resolve().parents[1] / "problems"
                               / f"{name}.yaml").read_text().replace("e6", "e+6"))
    edit(data["analysis"])
    with pytest.raises(ProblemError) as info:
        check_problem(parse_problem(data))
    assert info.value.path == where and words in info.value.message
