"""Tolerances in the problem file (issue 25 item 1): wildcards as design variables name
parameters, groups that share one draw, units as everywhere, bad values exit 2 naming
the key; the draws against scipy.stats' own distributions."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from enginemount.cli import main
from enginemount.errors import ProblemError
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.problem.loader import read_problem_data
from enginemount.uncertainty.sampling import sample_design, unit_points

ROOT = Path(__file__).resolve().parents[1]
BASE = read_problem_data(ROOT / "problems" / "inline4-sweep.yaml")


def problem(tolerances, **analysis):
    data = copy.deepcopy(BASE)
    data["tolerances"] = tolerances
    data["analysis"] = {"kind": "robustness", "speeds_hz": [10.0, 20.0], **analysis}
    return data


def test_wildcards_groups_and_typed_units_expand_to_one_tolerance_per_parameter():
    p = parse_problem(problem([
        {"parameter": "mounts[*].stiffness.z", "relative": "10 %", "group": "batch"},
        {"parameter": ["mounts[0].position.*"], "absolute": "2 mm"},
        {"parameter": "engine.frame.mass", "relative": 0.02, "distribution": "normal"}]))
    names = [t.parameter for t in p.tolerances]
    assert names == [f"mounts[{i}].stiffness.z" for i in range(4)] + [
        f"mounts[0].position.{a}" for a in "xyz"] + ["engine.frame.mass"]
    t = {t.parameter: t for t in p.tolerances}
    assert t["mounts[1].stiffness.z"].half_width == pytest.approx(0.1 * 2.2e5, rel=1e-12)
    assert t["mounts[0].position.y"].half_width == pytest.approx(0.002, rel=1e-12)
    assert {t[f"mounts[{i}].stiffness.z"].input for i in range(4)} == {"batch"}
    assert t["mounts[0].position.x"].input == "mounts[0].position.x"


BAD = [
    ([{"parameter": "mounts[*].stifness.z", "relative": 0.1}],
     r"tolerances\[0\]\.parameter: 'mounts\[\*\]\.stifness\.z' matches no parameter; did you"),
    ([{"parameter": "mounts[0].stiffness.z", "relative": 0.1, "absolute": 100.0}],
     r"tolerances\[0\]: give either relative"),
    ([{"parameter": "mounts[0].stiffness.z"}], r"tolerances\[0\]: give either relative"),
    ([{"parameter": "mounts[0].stiffness.z", "relative": -0.1}],
     r"tolerances\[0\]\.relative: must be > 0"),
    ([{"parameter": "mounts[0].stiffness.z", "relative": "10 mm"}],
     r"tolerances\[0\]\.relative: expected a fraction"),
    ([{"parameter": "mounts[0].stiffness.z", "absolute": "300 N/mm"}],
     r"tolerances\[0\]\.absolute: takes mounts\[0\]\.stiffness\.z .* to 0 or below within "
     r"\+-300 N/mm"),
    ([{"parameter": "mounts[*].stiffness.*", "relative": 0.6, "distribution": "normal"}],
     r"tolerances\[0\]\.relative: takes mounts\[0\]\.stiffness\.x .* to 6 sigma"),
    ([{"parameter": "mounts[0].*.z", "absolute": 1.0}],
     r"tolerances\[0\]\.absolute: is in one unit, but the row names parameters of 3 units"),
    ([{"parameter": "mounts[0].*", "absolute": "1 mm"}],
     r"tolerances\[0\]\.absolute: is read in the unit of the parameters the row names, but "
     r"'mounts\[0\]\.\*' names no one quantity"),
    ([{"parameter": "mounts[1].position.y", "relative": 0.1, "distribution": "lognormal"}],
     r"tolerances\[0\]\.distribution: lognormal needs a value > 0"),
    ([{"parameter": "speed_hz", "relative": 0.1}], r"tolerances\[0\]\.parameter: speed_hz"),
    ([{"parameter": "mounts[0].stiffness.z", "relative": 0.1},
      {"parameter": "mounts[*].stiffness.z", "relative": 0.1}],
     r"tolerances\[1\]\.parameter: mounts\[0\]\.stiffness\.z is given twice"),
    ([{"parameter": "mounts[0].stiffness.z", "relative": 0.1, "group": "g"},
      {"parameter": "mounts[1].stiffness.z", "relative": 0.1, "group": "g",
       "distribution": "normal"}],
     r"tolerances\[1\]\.group: the rows of group 'g' must share one distribution"),
    ([{"parameter": "mounts[0].stiffness.z", "relative": 0.1, "spread": 2}],
     r"tolerances\[0\]\.spread: unknown key"),
    ({"parameter": "mounts[0].stiffness.z"}, r"tolerances: must be a list"),
    ([], r"tolerances: missing required key \(kind: robustness"),
]


@pytest.mark.parametrize(("rows", "match"), BAD)
def test_bad_tolerances_name_the_key(rows, match):
    with pytest.raises(ProblemError, match=match):
        parse_problem(problem(rows))


def test_a_bad_tolerance_is_exit_2_on_the_command_line(tmp_path, capsys):
    import yaml

    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(problem([{"parameter": "mounts[9].stiffness.z",
                                             "relative": 0.1}])))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "tolerances[0].parameter" in err and "Traceback" not in err


def test_the_draws_follow_scipy_stats_distributions():
    """Uniform +- h, normal with h = 3 sigma, lognormal with (1 + r) its 3-sigma factor:
    each draw's value at known unit-cube points against scipy.stats' ppf."""
    p = parse_problem(problem([
        {"parameter": "mounts[0].stiffness.z", "relative": 0.1},
        {"parameter": "mounts[1].stiffness.z", "relative": 0.1, "distribution": "normal"},
        {"parameter": "mounts[2].stiffness.z", "relative": 0.2, "distribution": "lognormal"}]))
    design = sample_design(model_for(p), p.tolerances)
    u = np.array([[0.5] * 3, [0.9] * 3, [stats.norm.cdf(3.0)] * 3, [0.01] * 3])
    v = design.values(u)[:, design.index]
    k0, k1, k2 = 2.2e5, 2.2e5, 1.8e5
    expect = np.c_[stats.uniform(k0 * 0.9, k0 * 0.2).ppf(u[:, 0]),
                   stats.norm(k1, 0.1 * k1 / 3).ppf(u[:, 1]),
                   stats.lognorm(np.log(1.2) / 3, scale=k2).ppf(u[:, 2])]
    np.testing.assert_allclose(v, expect, rtol=1e-12)
    assert v[2, 1] == pytest.approx(1.1 * k1, rel=1e-12)
    assert v[2, 2] == pytest.approx(1.2 * k2, rel=1e-12)


def test_a_group_is_one_draw_and_sobol_points_are_reproducible():
    p = parse_problem(problem([
        {"parameter": "mounts[*].stiffness.z", "relative": 0.1, "group": "batch"},
        {"parameter": "mounts[0].position.x", "absolute": 0.002}]))
    design = sample_design(model_for(p), p.tolerances)
    assert design.inputs == ("batch", "mounts[0].position.x")
    pts = unit_points(64, design.dimension, seed=7)
    np.testing.assert_array_equal(pts, unit_points(64, design.dimension, seed=7))
    assert not np.array_equal(pts, unit_points(64, design.dimension, seed=8))
    v = design.values(pts[:, :2])[:, design.index]
    rel = v[:, :4] / np.array([2.2e5, 2.2e5, 1.8e5, 1.8e5]) - 1
    np.testing.assert_allclose(rel, np.repeat(rel[:, :1], 4, axis=1), atol=1e-15)
    assert np.abs(rel).max() <= 0.1
