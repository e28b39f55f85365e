"""The global search of ``starts: auto`` (design/search.py, design/rounds.py): the tied
sub-space, the space-filling sample, the sub-space's NLP, and what the search
guarantees: a space never ends worse than the tied space inside it, and a verified
design is found where the local solve's outer loop fails."""

import json
from dataclasses import replace

import numpy as np
import pytest
import yaml

from enginemount.analyses.base import model_for
from enginemount.cli import main
from enginemount.design.nlp import DesignNLP
from enginemount.design.optimizer import optimize_mounts
from enginemount.design.problem import DesignProblem, DesignVariable
from enginemount.design.search import (
    Candidate,
    SubspaceNLP,
    sample_size,
    space_filling,
    tied_space,
)
from enginemount.design.spec import design_problem
from enginemount.errors import ProblemError
from enginemount.problem import parse_problem
from test_optimize import small_problem


def per_mount(axes="zy", **analysis):
    """The tests' paper engine with its four mounts listed, stiffness per mount along
    ``axes`` (4 * len(axes) variables, equal bounds per axis)."""
    data = small_problem(1, **analysis)
    sym = data["mounts"].pop("symmetric")
    A2, A1, H = sym["half_length"], sym["half_width"], sym["height"]
    data["mounts"] = [{"position": [sx * A2, sy * A1, -H], "stiffness": dict(sym["stiffness"]),
                       "damping": dict(sym["damping"])} for sx in (1, -1) for sy in (1, -1)]
    data["analysis"]["design"] = [
        {"parameter": f"mounts[{i}].stiffness.{a}", "lower": 5.0e5, "upper": 6.0e6,
         "start": 2.06e6 * (1 + 0.1 * i)} for i in range(4) for a in axes]
    return data


def _var(name, lower=1.0, upper=10.0, start=2.0, factors=None):
    return DesignVariable(name, lower, upper, start, factors)


def test_the_tied_space_has_every_mount_equal():
    design = tuple(_var(f"mounts[{i}].{f}.{a}", start=1.0 + i) for i in range(4)
                   for f in ("stiffness", "damping") for a in "xyz")
    space = tied_space(DesignProblem(design, (5.0,)))
    assert [v.parameters for v in space.problem.design] == [
        tuple(f"mounts[{i}].{f}.{a}" for i in range(4))
        for f in ("stiffness", "damping") for a in "xyz"]
    assert space.members[0] == (0, 6, 12, 18)
    # the geometric mean of the members' starts, within the bounds
    assert space.problem.design[0].start == pytest.approx((1 * 2 * 3 * 4) ** 0.25, rel=1e-12)
    A = space.matrix(24)
    assert A.shape == (24, 6) and np.all(A.sum(axis=1) == 1) and np.all(A.sum(axis=0) == 4)


@pytest.mark.parametrize("first, second", [
    (_var("mounts[0].position.y"), _var("mounts[1].position.y")),     # positions: no rates
    (_var("mounts[0].stiffness.z"), _var("mounts[1].stiffness.z", upper=20.0)),  # bounds
    (_var("mounts[0].stiffness.z"), _var("mounts[1].stiffness.z", factors=(2.0,))),
    (_var("mounts[0].stiffness.z"), _var("mounts[1].stiffness.y")),   # another axis
    (_var("mounts[0].position.z", -1.0), _var("mounts[1].position.z", -1.0)),
    (_var("mounts.symmetric.stiffness.z"), _var("mounts.symmetric.stiffness.y")),
])
def test_variables_that_are_not_the_same_rate_of_another_mount_stay_apart(first, second):
    assert tied_space(DesignProblem((first, second), (5.0,))) is None


def test_a_tied_variable_keeps_its_own_rows_and_the_others_pass_through():
    design = (_var("mounts[0].stiffness.z"), _var("mounts[0].position.x", -1.0, 1.0, 0.5),
              _var("mounts[1].stiffness.z", start=8.0))
    space = tied_space(DesignProblem(design, (5.0,)))
    assert [v.parameters for v in space.problem.design] == [
        ("mounts[0].stiffness.z", "mounts[1].stiffness.z"), ("mounts[0].position.x",)]
    assert space.members == ((0, 2), (1,))
    assert space.problem.design[0].start == pytest.approx(4.0, rel=1e-12)


def test_the_sample_is_stratified_in_every_variable_and_reproducible():
    lo, hi = np.array([0.0, -2.0, 1.0]), np.array([1.0, 2.0, 5.0])
    pts = space_filling(lo, hi, 32, seed=0)
    assert pts.shape == (32, 3)
    np.testing.assert_array_equal(pts, space_filling(lo, hi, 32, seed=0))
    for j in range(3):           # a Sobol' net of 2^m points: one in each 1/2^m of an axis
        strata = np.floor((pts[:, j] - lo[j]) / (hi[j] - lo[j]) * 32).astype(int)
        assert sorted(strata) == list(range(32))
    assert [sample_size(n) for n in (1, 4, 6, 24, 60)] == [32, 32, 64, 256, 256]


@pytest.fixture(scope="module")
def eight():
    """8 variables (k_z, k_y of four mounts) and their tied space (k_z, k_y)."""
    problem = parse_problem(per_mount("zy"))
    model = model_for(problem)
    return model, design_problem(problem.analysis)


def test_the_sub_space_nlp_is_the_full_nlp_on_tied_designs(eight):
    model, dp = eight
    nlp = DesignNLP(model, dp)
    sub = SubspaceNLP(nlp, tied_space(dp), model)
    speeds, weights = nlp.grid()
    x = np.array([0.3, -0.4])
    f, g, df, dg = sub.evaluate(x, speeds, weights, gradients=True)
    ff, gf = nlp.evaluate(sub.to_full(x), speeds, weights)
    assert f == ff and np.array_equal(g, gf)
    # the tied design's parameter values are the full design's
    np.testing.assert_array_equal(sub.dmap.values(sub.dmap.to_d(x)),
                                  nlp.dmap.values(nlp.dmap.to_d(sub.to_full(x))))
    h = 1e-5                          # central differences of the sub-space's own values
    for k in range(2):
        e = np.zeros(2)
        e[k] = h
        fp, gp = sub.evaluate(x + e, speeds, weights)
        fm, gm = sub.evaluate(x - e, speeds, weights)
        assert df[k] == pytest.approx((fp - fm) / (2 * h), rel=1e-5)
        np.testing.assert_allclose(dg[:, k], (gp - gm) / (2 * h), rtol=1e-4, atol=1e-8)


@pytest.fixture(scope="module")
def eight_auto(eight):
    model, dp = eight
    return optimize_mounts(model, replace(dp, starts="auto"), verify=False)


def test_auto_never_ends_worse_than_the_tied_space_solved_on_its_own(eight, eight_auto):
    """The tied space as its own problem (every variable a list of the four mounts'
    parameters), searched by ``auto`` too: the 8-variable design ends no higher."""
    model, dp = eight
    data = per_mount("zy")
    data["analysis"]["design"] = [
        {"parameter": [f"mounts[{i}].stiffness.{a}" for i in range(4)], "lower": 5.0e5,
         "upper": 6.0e6, "start": 2.06e6} for a in "zy"]
    tied = design_problem(parse_problem(data).analysis)
    assert tied_space(tied) is None                  # nothing left to tie
    alone = optimize_mounts(model, replace(tied, starts="auto"), verify=False)
    res = eight_auto
    assert res.objective_final <= alone.objective_final * (1 + 1e-3)
    local = optimize_mounts(model, replace(dp, starts=1), verify=False)
    assert res.objective_final <= local.objective_final * (1 + 1e-9)
    sub = res.search.subspace
    assert sub.variables == 2 and sub.local_optima
    assert res.search.variables == 8 and res.search.sample == 64
    assert res.local_optima and all(np.all((o.design >= 5.0e5) & (o.design <= 6.0e6))
                                    for o in res.local_optima)
    assert res.history_solves[0][0] == "sub-space from start"
    assert sum(n for _, n in res.history_solves) == len(res.history)


def _two_speed_data(starts, rounds):
    """Two design speeds 2 Hz apart: the local solve's optimum is unstable between them."""
    return small_problem(2, speeds_hz=[4.5, 6.5], rounds=rounds, starts=starts)


def test_auto_finds_a_verified_design_where_the_local_solve_fails(tmp_path):
    """From the start, the local optimum (1.01e7 N^2) is unstable between the speeds
    (max |b| 1.07 by the dense verification), so with the outer loop off (``rounds: 1``)
    the local solve fails its verification; ``auto`` ends at a verified design more than
    5 times lower. (With the outer loop on, its added speed rescues the local solve here
    too, since the sweeps' tongue-exact refinement finds the unstable speed: 1.16e6 N^2
    either way.)"""
    runs = {}
    for starts in (1, "auto"):
        f = tmp_path / f"p{starts}.yaml"
        f.write_text(yaml.safe_dump(_two_speed_data(starts, rounds=1)))
        code = main(["run", str(f), "--out", str(tmp_path / str(starts)), "--no-progress",
                     "--workers", "1"])
        runs[starts] = code, json.loads((tmp_path / str(starts) / "summary.json").read_text())
    code, one = runs[1]
    assert code == 3 and one["verdict"] == "failed" and one["search"] is None
    assert not one["verification"]["rho_max_satisfied"]
    code, auto = runs["auto"]
    assert code == 0 and auto["verdict"] == "success" and not auto["better_known_designs"]
    assert auto["verification"]["rho_max_satisfied"]
    assert auto["objective_final"] < 0.2 * one["objective_final"]
    assert auto["search"]["starts"] == "auto" and auto["search"]["subspace"] is None
    assert len(auto["local_optima"]) >= 1 and auto["local_optima"][0]["objective"] == \
        pytest.approx(auto["verification"]["objective_optimizer"], rel=1e-9)


def test_a_verified_design_higher_than_a_known_one_is_not_a_plain_success():
    """A first-round design lower than the final one that is unstable between the
    design speeds is named, and the verdict is ``not_best_known``."""
    from enginemount.design.result import OptimizationResult
    from enginemount.design.rounds import Settled
    from enginemount.design.verdict import better_known
    from enginemount.design.verification import StabilityCheck

    class _NLP:                                # two design speeds, no static rows
        dmap = DesignNLP.__new__(DesignNLP)

        def grid(self):
            return np.array([5.0, 6.0]), np.array([0.5, 0.5])

        def bounds_g(self, count):
            return np.full(count, -np.inf), np.zeros(count)

        def evaluate(self, x, speeds, weights):
            return float(x[0]), np.array([-0.1, -0.2])

    from enginemount.design.terms import DesignMap

    dm = DesignMap(("k",), np.zeros(2), np.array([[1.0], [0.0]]), np.ones(1),
                   np.array([False]), np.ones(1), np.zeros(1), np.full(1, 1e9), 1)
    nlp = _NLP()
    nlp.dmap = dm
    low = Candidate(np.array([82260.0]), 82260.0, 0.0, "Solve_Succeeded", True,
                    "round 1")
    unstable = StabilityCheck(np.array([5.0, 5.5, 6.0]), np.array([0.99, 1.0012, 0.99]),
                              np.zeros(3))
    final = np.array([1.354e6])
    settled = [Settled(low, final, {"success": True}, "Solve_Succeeded", True, 3, None, True,
                       1.354e6, (5.5,), unstable)]
    res = OptimizationResult(True, "Ipopt: Solve_Succeeded; verified", "Solve_Succeeded", 1,
                             0.0, ("k",), np.array([1e5]), final, 9e6, 1.354e6, (),
                             np.ones(2), np.ones(2), None)
    out = better_known(res, DesignProblem((), (5.0, 6.0)), nlp, [low], settled,
                       np.array([9e6]))
    assert out.verdict == "not_best_known" and len(out.better_known) == 1
    assert out.better_known[0].summary() == {
        "source": "the local optimum of round 1", "objective": 82260.0,
        "reason": "unstable between the design speeds (max |multiplier| 1.001200 at "
                  "5.5000 Hz)"}
    assert out.message.endswith("; NOT the best design known: the local optimum of round 1 "
                                "has 82260 N^2 but is unstable between the design speeds "
                                "(max |multiplier| 1.001200 at 5.5000 Hz)")
    assert replace(out, better_known=()).verdict == "success"
    assert replace(out, success=False).verdict == "failed"


@pytest.mark.parametrize("value", [0, 201, 2.5, True, "many", "Auto"])
def test_starts_is_auto_or_a_count(value):
    data = small_problem(2, starts=value)
    with pytest.raises(ProblemError, match=r"^analysis\.starts: must be 'auto' \(the global "
                                           r"search\) or a number of local solves, an "
                                           r"integer from 1 to 200, got "):
        parse_problem(data)


def test_auto_is_the_default_and_counts_stay_counts():
    data = small_problem(2)
    del data["analysis"]["starts"]
    assert parse_problem(data).analysis.starts == "auto"
    assert design_problem(parse_problem(small_problem(2, starts=7)).analysis).starts == 7


def test_the_benchmark_s_quick_path_prints_its_table(capsys):
    """``benchmarks/global_search.py --quick``: a row per case and number of starts, the
    search's local solves counted, the ratio to the local solve's time."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import global_search

    rows = global_search.table(quick=True, cases=(4, 24))
    assert sorted(rows, key=str) == sorted([(n, s) for n in (4, 24) for s in (1, "auto")],
                                           key=str)
    for n in (4, 24):
        assert rows[n, 1]["local_solves"] == 1 and rows[n, "auto"]["local_solves"] >= 4
        assert np.isfinite(rows[n, "auto"]["objective"]) and rows[n, "auto"]["wall_s"] > 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:2] == ["variables", "starts"] and len(lines) == 5
    assert lines[-1].split()[:2] == ["24", "auto"]
