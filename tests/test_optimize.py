"""Mount optimisation: gradients against finite differences, an optimum that leaves
parametric resonance and is verified independently, and an infeasible problem."""

import json
import os
import signal
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from enginemount.analyses.base import model_for
from enginemount.cli import main
from enginemount.design import aggregate
from enginemount.design.optimizer import optimize_mounts
from enginemount.design.problem import DesignProblem, DesignVariable
from enginemount.design.symbolic import moduli_jacobian
from enginemount.problem import load_problem, parse_problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def small_problem(n_design=2, formulation="paper", **analysis):
    """The paper engine (eps = 1/3), lightly damped, on a small grid and mesh."""
    data = yaml.safe_load((PROBLEMS / "optimize-paper-engine.yaml").read_text()
                          .replace("e6", "e+6").replace("e5", "e+5").replace("e4", "e+4"))
    data["formulation"] = formulation
    data["analysis"].update({"speeds_hz": [5.35, 5.45], "intervals": 8, "degree": 3,
                             "max_iter": 40, "starts": 1, **analysis})   # local by default
    data["analysis"]["design"] = data["analysis"]["design"][:n_design]
    for key in ("lti_presolve", "static_limits"):      # the bundled problem's extras
        if key not in analysis:
            data["analysis"].pop(key, None)
    return data


def test_moduli_jacobian_against_finite_differences():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(6, 6))
    J = moduli_jacobian(X)
    h = 1e-7
    for k in range(0, 36, 5):
        E = np.zeros(36)
        E[k] = h
        dX = E.reshape(6, 6, order="F")
        fd = (np.sort(np.abs(np.linalg.eigvals(X + dX)))[::-1]
              - np.sort(np.abs(np.linalg.eigvals(X - dX)))[::-1]) / (2 * h)
        np.testing.assert_allclose(J[:, k], fd, atol=1e-6)


def test_generalized_eigenvalue_callback():
    import casadi as ca
    import scipy.linalg as sl

    from enginemount.design.symbolic import GeneralizedEigenvalues

    rng = np.random.default_rng(5)
    A, B = rng.normal(size=(4, 4)), rng.normal(size=(4, 4))
    K, M = A @ A.T + np.eye(4), B @ B.T + 4 * np.eye(4)
    ge = GeneralizedEigenvalues("ge", 4)
    k, m = ca.MX.sym("k", 16), ca.MX.sym("m", 16)
    f = ca.Function("f", [k, m], [ge(k, m)])
    jf = ca.Function("jf", [k, m], [ca.jacobian(ge(k, m), k), ca.jacobian(ge(k, m), m)])
    np.testing.assert_allclose(np.array(f(K.ravel("F"), M.ravel("F"))).ravel(),
                               sl.eigh(K, M, eigvals_only=True), rtol=1e-12)
    Jk, Jm = (np.array(x) for x in jf(K.ravel("F"), M.ravel("F")))
    h = 1e-6
    for idx in (0, 5, 7):                     # symmetric perturbations of K and M
        E = np.zeros((4, 4))
        i, j = divmod(idx, 4)
        E[i, j] = E[j, i] = h
        fdk = (sl.eigh(K + E, M, eigvals_only=True) - sl.eigh(K - E, M, eigvals_only=True)) / 2
        fdm = (sl.eigh(K, M + E, eigvals_only=True) - sl.eigh(K, M - E, eigvals_only=True)) / 2
        ek = E.ravel("F")
        np.testing.assert_allclose(Jk @ ek, fdk, rtol=1e-5, atol=1e-12)
        np.testing.assert_allclose(Jm @ ek, fdm, rtol=1e-5, atol=1e-12)


def test_coarse_grid_optimum_is_caught_by_verification(tmp_path, capsys):
    """Two grid speeds 0.4 Hz apart and no outer loop (rounds: 1): Ipopt converges to a
    design that is stable at both, but the 4x denser verification finds the
    instability between them."""
    f = tmp_path / "opt.yaml"
    f.write_text(yaml.safe_dump(small_problem(rounds=1, speeds_hz=[5.5, 5.9])))
    out = tmp_path / "out"
    code = main(["run", str(f), "--out", str(out)])
    s = json.loads((out / "summary.json").read_text())
    assert code == 3 and s["success"] is False
    assert s["solver_status"] == "Solve_Succeeded"
    assert max(s["instability_factor_final"]) <= s["rho_max"] + 1e-6    # on the NLP grid
    assert s["verification"]["max_instability_factor"] > s["rho_max"]  # but not between
    assert "verification FAILED" in s["message"]
    assert "verification FAILED" in capsys.readouterr().err


def test_outer_loop_adds_the_violating_speeds_and_verifies(tmp_path):
    """The same problem with the outer loop: the violating speeds of the dense check
    become constraints, and the re-solved optimum verifies."""
    f = tmp_path / "opt.yaml"
    f.write_text(yaml.safe_dump(small_problem(speeds_hz=[5.5, 5.9], max_iter=100)))
    out = tmp_path / "out"
    code = main(["run", str(f), "--out", str(out)])
    s = json.loads((out / "summary.json").read_text())
    assert code == 0 and s["success"] is True, s["message"]
    assert s["rounds"] >= 2 and s["added_speeds_hz"]
    grid = s["verification"]["speeds_hz"]
    assert set(s["added_speeds_hz"]) <= set(grid)
    assert all(5.5 < f < 5.9 for f in s["added_speeds_hz"])            # between grid speeds
    assert s["verification"]["max_instability_factor"] <= s["rho_max"] + 1e-9
    assert "speeds added" in s["message"]


def test_optimum_leaves_parametric_resonance_and_is_verified(tmp_path):
    f = tmp_path / "opt.yaml"
    f.write_text(yaml.safe_dump(small_problem(4, "consistent", speeds_hz={
        "start": 5.55, "stop": 5.7, "step": 0.05})))
    out = tmp_path / "out"
    code = main(["run", str(f), "--out", str(out)])
    s = json.loads((out / "summary.json").read_text())
    assert code == 0 and s["success"] is True
    assert max(s["instability_factor_initial"]) > 1.0          # starts unstable
    assert s["verification"]["max_instability_factor"] <= s["rho_max"] + 1e-9
    assert len(s["verification"]["speeds_hz"]) == 13           # 4x denser grid
    assert s["objective_final"] < s["objective_initial"]
    # shooting against the NLP's coarse collocation mesh (8 intervals, degree 3)
    assert s["verification"]["objective_relative_difference"] < 1e-4
    for name in ("optimized.yaml", "convergence.png", "stability.png", "forces.png",
                 "design.csv"):
        assert (out / name).exists()
    # the optimised problem re-runs and starts at the optimum
    re = load_problem(out / "optimized.yaml")
    starts = [d.start for d in re.analysis.design]
    assert starts == pytest.approx([d["final"] for d in s["design"]])
    assert re.plant.mounts.stiffness.z == pytest.approx(s["design"][0]["final"])


def test_infeasible_problem_is_reported_with_nonzero_exit(tmp_path):
    """No mount design makes an undamped... here: rho_max far below what damping allows."""
    data = small_problem(rho_max=0.3, max_iter=15)
    f = tmp_path / "inf.yaml"
    f.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    code = main(["run", str(f), "--out", str(out)])
    s = json.loads((out / "summary.json").read_text())
    assert code == 3
    assert s["success"] is False
    assert "Solve_Succeeded" not in s["solver_status"] or "FAILED" in s["message"]
    assert (out / "optimized.yaml").exists()      # the best point found is still written


@pytest.mark.parametrize("change, where, words", [
    ({"design": [{"parameter": "mounts.symmetric.stiffnes.z", "lower": 1, "upper": 2,
                  "start": 1.5}]}, "analysis.design[0].parameter", "did you mean"),
    ({"design": [{"parameter": "mounts.symmetric.stiffness.z", "lower": 2, "upper": 1,
                  "start": 1.5}]}, "analysis.design[0].upper", "must be > lower (2 N/m), got "
                                                               "1 N/m"),
    ({"design": [{"parameter": "mounts.symmetric.stiffness.z", "lower": 1, "upper": 2,
                  "start": 3}]}, "analysis.design[0].start",
     "must lie in [1 N/m, 2 N/m], got 3 N/m"),
    ({"design": [{"parameter": "mounts.symmetric.stiffness.z", "lower": -1, "upper": 2,
                  "start": 1}]}, "analysis.design[0].lower: mounts.symmetric.stiffness.z",
     ">= 0"),
    ({"weights": [1.0]}, "analysis.weights", "one weight per speed"),
    ({"design": []}, "analysis.design", "must not be empty"),
    ({"static_limits": [{"load_case": "brake", "max_deflection": {"z": 0.01}}]},
     "analysis.static_limits[0].load_case", "unknown load case"),
    ({"static_limits": [{"load_case": "gravity", "max_deflection": {"z": 0.01},
                         "mounts": [7]}]}, "analysis.static_limits[0].mounts", "does not exist"),
    ({"design": [{"parameter": ["mounts.symmetric.stiffness.z", "mounts.symmetric.stiffness.y"],
                  "factors": [1], "lower": 1, "upper": 2, "start": 1.5}]},
     "analysis.design[0].factors", "one factor per parameter"),
    ({"objective": "order_mean_square"}, "analysis.orders", "needs a list of engine orders"),
    ({"ratios": [{"numerator": "mounts.symmetric.stiffnes.y",
                  "denominator": "mounts.symmetric.stiffness.z"}]},
     "analysis.ratios[0].numerator", "did you mean"),
    ({"modes": [{"mode": "bounce", "min_hz": 9, "max_hz": 3}]}, "analysis.modes[0].max_hz",
     "must be >= min_hz"),
    ({"natural_frequencies_hz": {"min": 20, "max": 5}}, "analysis.natural_frequencies_hz.max",
     "must be >= min"),
    ({"design": [{"parameter": "mounts.symmetric.stiffness.z", "lower": 0, "upper": 2e6,
                  "start": 0}],
      "static_limits": [{"load_case": "gravity", "max_deflection": {"z": 0.03}}]},
     "analysis.static_limits", "mount stiffness matrix is singular, the engine floats free "
                               "(mostly along u3)"),
    ({"design": [{"parameter": ["mounts.symmetric.stiffness.z", "mounts.symmetric.stifness.y"],
                  "lower": 1e5, "upper": 2e6, "start": 2e5}]},
     "analysis.design[0].parameter", "did you mean"),
    ({"design": [{"parameter": ["mounts.symmetric.stiffness.z", "engine.frame.mass"],
                  "lower": 1e5, "upper": 2e6, "start": 2e5}]},
     "analysis.design[0].parameter", "tied parameters must share one unit"),
    ({"orders": [2]}, "analysis.orders", "only the objective 'order_mean_square'"),
    ({"orders": [1.5], "objective": "order_mean_square"}, "analysis.orders[0]",
     "must be a whole number for a two-stroke cycle, got 1.5 (half orders need "
     "engine.cycle: four_stroke)"),
    ({"natural_frequencies_hz": {}}, "analysis.natural_frequencies_hz", "bounds nothing"),
    ({"modes": [{"mode": "pitch"}]}, "analysis.modes[0]", "bounds nothing"),
    ({"static_limits": [{"load_case": "gravity", "max_deflection": {}}]},
     "analysis.static_limits[0].max_deflection", "bounds nothing"),
    ({"ratios": [{"numerator": "mounts.symmetric.stiffness.y",
                  "denominator": "mounts.symmetric.stiffness.z"}]},
     "analysis.ratios[0]", "bounds nothing"),
    ({"ratios": [{"numerator": "mounts.symmetric.stiffness.y",
                  "denominator": "mounts.symmetric.damping.x", "max": 2}],
      "design": [{"parameter": "mounts.symmetric.damping.x", "lower": 0, "upper": 10,
                  "start": 0}]},
     "analysis.ratios[0].denominator", "is 0 at the start design"),
])
def test_bad_optimize_input(change, where, words):
    from enginemount import ProblemError
    from enginemount.analyses.runner import check_problem

    data = small_problem()
    data["analysis"].update(change)
    with pytest.raises(ProblemError) as info:
        check_problem(parse_problem(data))
    assert info.value.path == where
    assert words in info.value.message


def _design_problem(problem, **kw):
    spec = problem.analysis
    return DesignProblem(tuple(DesignVariable(d.parameter, d.lower, d.upper, d.start)
                               for d in spec.design), tuple(spec.speeds()),
                         intervals=spec.intervals, degree=spec.degree, max_iter=spec.max_iter,
                         **kw)


def _sigint_inside_solve(monkeypatch, evaluations_before):
    """Send SIGINT to this process from inside a multiplier evaluation of Ipopt's solve
    (the model's Python callback: where a KeyboardInterrupt used to be swallowed)."""
    calls = {"n": 0}
    original = aggregate.StabilityAggregate.eval

    def eval_then_interrupt(self, arg):
        calls["n"] += 1
        if calls["n"] == evaluations_before + 1:
            os.kill(os.getpid(), signal.SIGINT)
        return original(self, arg)

    monkeypatch.setattr(aggregate.StabilityAggregate, "eval", eval_then_interrupt)
    return calls


def test_ctrl_c_during_solve_raises_instead_of_reporting_an_optimum(monkeypatch):
    problem = parse_problem(small_problem(1))
    dp = _design_problem(problem)
    handler = signal.getsignal(signal.SIGINT)
    # before the solve, optimize_mounts evaluates the aggregate once per speed (f0)
    calls = _sigint_inside_solve(monkeypatch, len(dp.speeds_hz))
    with pytest.raises(KeyboardInterrupt):
        optimize_mounts(model_for(problem), dp, verify=False)
    assert calls["n"] > len(dp.speeds_hz)                  # the signal was sent
    assert signal.getsignal(signal.SIGINT) is handler       # handler restored


def test_ctrl_c_during_optimize_exits_130_and_writes_nothing(tmp_path, monkeypatch, capsys):
    data = small_problem(1)
    f = tmp_path / "opt.yaml"
    f.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    _sigint_inside_solve(monkeypatch, len(data["analysis"]["speeds_hz"]))
    assert main(["run", str(f), "--out", str(out), "--no-progress"]) == 130
    assert not out.exists()
    assert "interrupted" in capsys.readouterr().err


def test_lti_presolve_reports_its_design_under_the_time_varying_model():
    """The LTI pre-solve's design is re-evaluated under the time-varying model: its
    reported instability factors equal independent Floquet computations there."""
    from enginemount.design.spec import design_problem
    from enginemount.design.verify import instability_factors

    problem = parse_problem(small_problem(2, lti_presolve=True, rounds=1))
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    res = optimize_mounts(model, dp, verify=False)
    lti = res.lti
    assert lti.solver_status == "Solve_Succeeded"
    pv = model.parameters
    values = pv.values.copy()
    for name, v in zip(res.names, lti.design, strict=True):
        values[pv.index(name)] = v
    j, _ = instability_factors(model, values, dp.speeds_hz, 1e-10)
    np.testing.assert_allclose(lti.j_nlp, j, atol=1e-7)
    assert lti.objective_lti > 0 and lti.objective > 0


def test_latin_hypercube_has_one_point_per_stratum():
    from enginemount.design.rounds import latin_hypercube

    pts = latin_hypercube([0.0, -1.0], [1.0, 1.0], 8, seed=3)
    assert pts.shape == (8, 2)
    for j, (lo, hi) in enumerate(((0.0, 1.0), (-1.0, 1.0))):
        strata = np.floor((pts[:, j] - lo) / (hi - lo) * 8).astype(int)
        assert sorted(strata) == list(range(8))


def test_multi_start_reports_distinct_optima_and_keeps_the_best():
    from enginemount.design.spec import design_problem

    problem = parse_problem(small_problem(2, rounds=1, starts=4))
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    res = optimize_mounts(model, dp, verify=False)
    single = optimize_mounts(model, replace(dp, starts=1), verify=False)
    objectives = [o.objective for o in res.local_optima]
    assert 1 <= len(objectives) <= 4
    assert res.objective_final <= single.objective_final * (1 + 1e-9)
    best = [o.objective for o in res.local_optima if o.solver_status == "Solve_Succeeded"]
    assert res.objective_final == pytest.approx(min(best), rel=1e-9)


def test_the_history_is_split_into_its_solves():
    """Multi-start: one history part per start, in order, their lengths adding up to the
    history; the first start's part begins at the start design's objective and equals
    the single-start solve's history (the same solve)."""
    from enginemount.design.spec import design_problem
    from enginemount.report.plotting import plot_convergence

    problem = parse_problem(small_problem(2, rounds=1, starts=3))
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    res = optimize_mounts(model, dp, verify=False)
    single = optimize_mounts(model, replace(dp, starts=1), verify=False)
    assert [label for label, _ in res.history_solves] == ["start 1", "start 2", "start 3"]
    assert sum(n for _, n in res.history_solves) == len(res.history)
    n1 = res.history_solves[0][1]
    assert res.history[0] == pytest.approx(res.objective_initial, rel=1e-12)
    np.testing.assert_allclose(res.history[:n1], single.history, rtol=1e-12)
    assert single.history_solves == (("round 1", len(single.history)),)
    fig = plot_convergence(res.history, solves=res.history_solves)
    assert [line.get_label() for line in fig.axes[0].get_lines()] == ["start 1", "start 2",
                                                                      "start 3"]


def test_a_frequency_window_holds_at_the_optimum_by_an_independent_modal_analysis(tmp_path):
    """The bounce mode's window cuts off the optimum without it (6.02 Hz, both stiffnesses
    on their upper bounds): the run is verified, and a `modes` analysis of optimized.yaml
    (the modal analysis of a plain problem, not the NLP's rows nor the verification's
    check) puts the mode with most of u3's energy inside the window."""
    f = tmp_path / "opt.yaml"
    f.write_text(yaml.safe_dump(small_problem(
        modes=[{"mode": "bounce", "min_hz": 3.0, "max_hz": 5.0}])))
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out), "--no-progress"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["success"] is True and s["verification"]["mode_windows"][0]["ok"] is True
    from test_mode_windows import dominant_mode_of_optimum

    bounce = dominant_mode_of_optimum(out, tmp_path, 2)
    assert 3.0 * (1 - 1e-6) <= bounce["frequency_hz"] <= 5.0 * (1 + 1e-6)   # as verified
    assert bounce["frequency_hz"] == pytest.approx(
        s["verification"]["mode_windows"][0]["frequency_hz"], rel=1e-6)


def test_speed_weights_are_relative():
    """Weights [1, 1] and [5, 5] give the default (equal) objective, and [1, 3] a quarter
    of the first speed's objective plus three quarters of the second's, each computed
    alone (the weights sum to 1)."""
    from enginemount.design.nlp import DesignNLP
    from enginemount.design.problem import speed_weights

    problem = parse_problem(small_problem())
    model = model_for(problem)
    dp = _design_problem(problem)
    d0 = np.array([d.start for d in dp.design])
    alone = [DesignNLP(model, replace(dp, speeds_hz=(f,))).objective(d0)
             for f in dp.speeds_hz]
    for w, want in (((1.0, 1.0), 0.5 * (alone[0] + alone[1])),
                    ((5.0, 5.0), 0.5 * (alone[0] + alone[1])),
                    ((1.0, 3.0), 0.25 * alone[0] + 0.75 * alone[1])):
        p = replace(dp, weights=w)
        assert speed_weights(p).sum() == pytest.approx(1.0, rel=1e-15)
        assert DesignNLP(model, p).objective(d0) == pytest.approx(want, rel=1e-10)


def test_design_labels_say_what_the_value_is():
    """Tied, mirrored and scaled variables: the label is an equation whose terms all equal
    the value (it read 'a+b' for tied mounts, as if the value were a sum)."""
    from enginemount.design.problem import DesignVariable as V

    assert V("a", 0, 1, 0.5).label == "a"
    assert V(("a", "b"), 0, 1, 0.5).label == "a = b"
    assert V(("a", "b"), 0, 1, 0.5, (1.0, -1.0)).label == "a = -b"
    assert V(("a", "b"), 0, 1, 0.5, (2.0, 1.0)).label == "a/2 = b"
    assert V(("a",), 0, 1, 0.5, (-0.5,)).label == "-a/0.5"
    # each term is the value: parameters[i] = factors[i] * value
    v = V(("a", "b", "c"), 0, 1, 0.5, (1.0, -2.0, 0.25))
    assert v.label == "a = -b/2 = c/0.25"
    value = 0.3
    params = {n: w * value for n, w in zip(v.parameters, v.weights, strict=True)}
    assert params["a"] == value and -params["b"] / 2 == value and params["c"] / 0.25 == value
