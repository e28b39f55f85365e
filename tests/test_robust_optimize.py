"""Robust optimisation (issue 25 item 4): the realisations against the Monte Carlo's own
draws, the scenario NLP's rows and gradients against the nominal NLP at the realised
design and central differences, the robust optimum's Monte Carlo against an independent
count by Floquet sweeps of its sampled designs, and bad input."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

import enginemount
from enginemount.cli import main
from enginemount.design.nlp import DesignNLP
from enginemount.design.spec import design_problem_of
from enginemount.monodromy.driver import floquet
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.response.static import static_equilibrium
from enginemount.uncertainty.sampling import sample_design, unit_points
from enginemount.uncertainty.scenarios import Scenario, ScenarioNLP, perturbations, realisations
from fixtures import paper_design

ROOT = Path(__file__).resolve().parents[1]
PAPER = paper_design()


def paper(robust=None, tolerances=None, **analysis):
    """The paper engine with its two rates designed on two speeds, a coarse mesh."""
    data = copy.deepcopy(PAPER)
    for key in ("lti_presolve", "static_limits"):
        data["analysis"].pop(key, None)
    data["analysis"].update({"speeds_hz": [5.5, 5.9], "intervals": 8, "degree": 3,
                             "max_iter": 60, "starts": 1, **analysis})
    data["analysis"]["design"] = data["analysis"]["design"][:2]
    data["tolerances"] = tolerances if tolerances is not None else [
        {"parameter": "mounts.symmetric.stiffness.*", "relative": "10 %", "group": "batch"},
        {"parameter": "mounts.symmetric.damping.*", "relative": "20 %"}]
    if robust is not None:
        data["analysis"]["robust"] = robust
    return data


def test_realisations_at_the_file_values_are_the_monte_carlos_draws():
    """a * v0 + b equals SampleDesign.values (kind: robustness's draws) for every
    distribution, relative and absolute."""
    tol = [{"parameter": "mounts.symmetric.stiffness.z", "relative": 0.1},
           {"parameter": "mounts.symmetric.stiffness.y", "relative": 0.1,
            "distribution": "normal"},
           {"parameter": "mounts.symmetric.stiffness.x", "relative": 0.2,
            "distribution": "lognormal"},
           {"parameter": "mounts.symmetric.height", "absolute": "5 mm"},
           {"parameter": "mounts.symmetric.half_width", "absolute": "5 mm",
            "distribution": "normal"},
           {"parameter": "mounts.symmetric.damping.z", "absolute": 100.0,
            "distribution": "lognormal"}]
    p = parse_problem(paper(tolerances=tol))
    model = model_for(p)
    design = sample_design(model, p.tolerances)
    u = unit_points(64, design.dimension, 5)[:, :design.dimension]
    a, b = perturbations(design, u)
    got = realisations(model.values(), a, b)
    np.testing.assert_allclose(got, design.values(u), rtol=1e-13, atol=1e-15)


@pytest.fixture(scope="module")
def nlp_at_one_speed():
    p = parse_problem(paper(speeds_hz=[5.5]))
    model = model_for(p)
    return model, DesignNLP(model, design_problem_of(p, model))


def test_scenario_rows_are_the_nominal_rows_of_the_realised_design(nlp_at_one_speed):
    """A scenario that scales the designed rates by a is the nominal NLP at the design
    a * d (each variable sets one rate); its gradient agrees with central differences."""
    model, nlp = nlp_at_one_speed
    dm = nlp.dmap
    idx = [model.parameters.index(n) for n in dm.names]
    a, b = np.ones(dm.base.size), np.zeros(dm.base.size)
    a[idx] = [1.07, 0.94]
    snlp = ScenarioNLP(model, nlp, [Scenario(a, b, (5.7,), "test")])
    x = dm.to_x(np.array([2.3e6, 1.9e6]))
    speeds, weights = nlp.grid()
    f, g, df, dg = snlp.evaluate(x, speeds, weights, True)
    moved = nlp.evaluate(dm.to_x(dm.to_d(x) * a[idx]), np.r_[speeds, 5.7], [1.0, 0.0])[1]
    n0 = nlp.constraint_count(1)
    assert g.size == snlp.constraint_count(1) == n0 + 2
    np.testing.assert_allclose(g[n0:], moved, rtol=1e-10, atol=1e-12)
    lo, hi = snlp.bounds_g(1)
    assert lo.size == hi.size == g.size
    h = 1e-5
    for k in range(len(x)):
        e = np.zeros_like(x)
        e[k] = h
        fd = (snlp.evaluate(x + e, speeds, weights)[1]
              - snlp.evaluate(x - e, speeds, weights)[1]) / (2 * h)
        np.testing.assert_allclose(dg[:, k], fd, rtol=1e-5, atol=1e-7)


def test_the_mean_objective_is_the_mean_over_its_scenarios(nlp_at_one_speed):
    model, nlp = nlp_at_one_speed
    dm = nlp.dmap
    idx = [model.parameters.index(n) for n in dm.names]
    scen = []
    for s in (0.9, 1.1):
        a = np.ones(dm.base.size)
        a[idx] = s
        scen.append(Scenario(a, np.zeros(dm.base.size), (), f"x{s}", True))
    snlp = ScenarioNLP(model, nlp, scen, mean=True)
    x = dm.to_x(np.array([2.3e6, 1.9e6]))
    speeds, weights = nlp.grid()
    f = snlp.evaluate(x, speeds, weights)[0]
    each = [nlp.evaluate(dm.to_x(dm.to_d(x) * s), speeds, weights)[0] for s in (0.9, 1.1)]
    assert f == pytest.approx(np.mean(each), rel=1e-10)


@pytest.fixture(scope="module")
def robust_run():
    """The robust run, the rates typed in N/mm (the same values: 2060 N/mm = 2.06e6 N/m),
    so that its summary's tolerances are in the unit typed."""
    data = paper(robust={"probability": 0.1, "exchange_samples": 16, "samples": 64,
                         "seed": 2, "rounds": 1})
    data["mounts"]["symmetric"]["stiffness"] = dict.fromkeys("xyz", "2060 N/mm")
    p = parse_problem(data)
    return p, enginemount.run(p, workers=1, progress=False)


def _independent_violations(model, chk, rho_max):
    """A Floquet analysis of each realisation, one system at a time (accuracy 1e-9), at
    the check's speeds and at the speed between them where the check's refinement found
    its largest j: which break the stability constraint, and which are too close to
    rho_max to tell."""
    broken, unsure = [], []
    for v, between in zip(chk.values, chk.speed_between_hz, strict=True):
        speeds = [*chk.speeds_hz, *([between] if np.isfinite(between) else [])]
        j = np.array([floquet(model.system(model.parameters.at(v, "speed_hz", f)),
                              accuracy=1e-9).instability_factor for f in speeds])
        broken.append(bool(np.any(j > rho_max + 1e-9)))
        unsure.append(bool(np.any(np.abs(j - rho_max) < 1e-5)))
    return np.array(broken), np.array(unsure)


def test_the_robust_optimum_meets_its_probability_by_an_independent_count(robust_run):
    p, r = robust_run
    rec = r.robust
    s = r.summary()["robust"]
    model = model_for(p)
    # the loop acted: the nominal optimum breaks a constraint in some realisations
    assert rec.nominal_check.violated.sum() > 0
    assert len(rec.rounds) >= 2 and rec.scenarios >= 1
    for chk in (rec.check, rec.nominal_check):
        broken, unsure = _independent_violations(model, chk, p.analysis.rho_max)
        np.testing.assert_array_equal(broken[~unsure], chk.violated[~unsure])
    # the realisations are the Monte Carlo's draws about the optimum's values
    tol = [t for t in p.tolerances]
    values = r.design_values(model)
    design = sample_design(model, tol)
    u = unit_points(64, design.dimension, 3)[:, :design.dimension]
    a, b = perturbations(design, u)
    np.testing.assert_allclose(rec.check.values, realisations(values, a, b), rtol=1e-13)
    pv = s["probability_violation"]
    assert pv["count"] == int(rec.check.violated.sum()) and pv["samples"] == 64
    assert s["probability_met"] == ("met" if pv["confidence_interval"][1] <= 0.1 else
                                    "not_demonstrated" if pv["value"] <= 0.1 else "not_met")
    assert r.result.success == (s["probability_met"] == "met" and r.result.verification.passed)
    # the design kept has the fewest broken realisations of the exchange sample
    kept = rec.rounds[s["chosen_round"]].violations
    assert kept == min(e.violations for e in rec.rounds)


def test_static_limits_hold_across_the_realisations_when_asked():
    """The static check of the violations module is the static equilibrium's."""
    from enginemount.uncertainty.robust_design import Draws, check_realisations

    # 20.0 mm at the nominal rates: a limit of 20 mm is broken by about half the draws
    data = paper(static_limits=[{"load_case": "gravity", "max_deflection": {"z": 0.02}}])
    p = parse_problem(data)
    model = model_for(p)
    dp = design_problem_of(p, model)
    draws = Draws.of(sample_design(model, p.tolerances), 16, 1)
    chk = check_realisations(model, dp, model.values(), draws, [5.5], accuracy=1e-6,
                             design="test")
    for v, broken in zip(chk.values, chk.broken[:, 1], strict=True):
        vv = model.parameters.at(v, "speed_hz", 5.5)
        from enginemount.models.averaged import mean_matrices

        M, _ = mean_matrices(model, vv)
        K = np.array(model.functions["K_mounts"](vv), dtype=float)
        Fs = np.array(model.functions["F_static"](vv), dtype=float).ravel()
        eq = static_equilibrium(dp.static_limits[0].case, K, Fs, M,
                                model.parameters.describe(vv).mount_list(), on_curves=False)
        assert broken == bool(np.any(np.abs(eq.deflection[:, 2]) > 0.02 * (1 + 1e-6)))
    assert 0 < chk.broken[:, 1].sum() < 16


@pytest.mark.parametrize("change, key", [
    ({"robust": {"probability": 0.01}, "tolerances": []}, "analysis.robust.tolerances"),
    ({"robust": {"probability": 0.99}}, "analysis.robust.probability"),
    ({"robust": {"probability": 0.01, "objective": "worst"}}, "analysis.robust.objective"),
    ({"robust": {"probability": 0.01, "tolerances": [
        {"parameter": "mounts.symmetric.stifness.z", "relative": 0.1}]}},
     "analysis.robust.tolerances[0].parameter"),
])
def test_bad_robust_input_is_exit_2_naming_the_key(change, key, tmp_path, capsys):
    data = paper(robust=change["robust"], tolerances=change.get("tolerances"))
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(data))
    code = main(["run", str(f), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and key in err, err
    assert "Traceback" not in err and not (tmp_path / "out").exists()


def test_the_summary_and_files_of_a_robust_run(robust_run, tmp_path):
    p, r = robust_run
    from enginemount.report.writing import write_outputs

    write_outputs(r, tmp_path / "out")
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    rob = s["robust"]
    for k in ("probability_violation", "probability_met", "monte_carlo",
              "monte_carlo_nominal_optimum", "exchange_rounds", "nominal_optimum"):
        assert k in rob
    assert (tmp_path / "out" / "optimized.yaml").exists()
    page = (tmp_path / "out" / "report.html").read_text()
    assert "Robust design under the tolerances" in page and "nominal optimum" in page
    # the tolerances in the unit typed at the parameter's key: the rates in N/mm (by
    # hand, 1 N/mm = 1000 N/m), the dampings, typed as plain numbers, in SI
    rows = {t["parameter"]: t for t in rob["tolerances"]}
    for t in r.robust.tolerances:
        row = rows[t.parameter]
        if ".stiffness." in t.parameter:
            assert row["unit"] == "N/mm"
            assert 1e3 * row["half_width"] == pytest.approx(t.half_width, rel=1e-12)
        else:
            assert row["unit"] == "N*s/m" and row["half_width"] == t.half_width
    assert {t["unit"] for t in rob["tolerances"]} == {"N/mm", "N*s/m"}


def test_a_tongue_between_the_check_speeds_breaks_the_realisations_it_reaches():
    """Check speeds 5.5 and 5.9 Hz step over the paper engine's tongue near 5.6 Hz: the
    refinement between them finds it in each realisation that a dense independent sweep
    (0.005 Hz, one system at a time) sees above rho_max, and in no other."""
    from enginemount.monodromy.driver import floquet_many
    from enginemount.uncertainty.robust_design import Draws, check_realisations

    p = parse_problem(paper())
    model = model_for(p)
    dp = design_problem_of(p, model)
    draws = Draws.of(sample_design(model, p.tolerances), 12, 5)
    chk = check_realisations(model, dp, model.values(), draws, [5.5, 5.9], accuracy=1e-8,
                             design="between")
    rho = p.analysis.rho_max
    clean = ~np.any(chk.j > rho + chk.error + 1e-9, axis=1)   # the grid alone sees nothing
    dense = np.linspace(5.5, 5.9, 81)
    pv = model.parameters
    for v, broken, f in zip(chk.values[clean], chk.broken[clean, 0],
                            chk.speed_between_hz[clean], strict=True):
        j = np.array([r.instability_factor for r in floquet_many(
            [model.system(pv.at(v, "speed_hz", x)) for x in dense], 1e-9,
            keep_monodromy=False)])
        if abs(j.max() - rho) > 1e-4:                         # clear either way
            assert broken == (j.max() > rho)
        if broken:
            assert 5.5 < f < 5.9 and floquet(model.system(pv.at(v, "speed_hz", f)),
                                             accuracy=1e-9).instability_factor > rho
    caught = int(chk.broken[clean, 0].sum())
    assert caught > 0
    # every realisation the grid passes and the refinement breaks is counted between
    # speeds; those the grid breaks too may or may not have a tongue between them
    assert np.all(chk.beyond_between[clean] == chk.broken[clean, 0])
    assert chk.summary(0.95)["beyond_rho_max_between_speeds"] == int(chk.beyond_between.sum())
    assert chk.summary(0.95)["refinement_candidates_skipped"] == 0


def test_a_refinement_that_fails_fails_its_realisation_alone(monkeypatch):
    """Where the block's refinement between speeds raises, each realisation is refined
    alone; the one that raises again is a failed realisation with its message, the
    others are as computed without the failure."""
    import enginemount.uncertainty.violations as violations
    from enginemount.uncertainty.robust_design import Draws, check_realisations

    p = parse_problem(paper())
    model = model_for(p)
    dp = design_problem_of(p, model)
    args = (model, dp, model.values(), Draws.of(sample_design(model, p.tolerances), 6, 5),
            [5.5, 5.9])
    good = check_realisations(*args, accuracy=1e-8, design="good")
    real, bad = violations.between_points, good.values[2]

    def flaky(model, values, speeds, parts, **kw):
        if len(values) > 1 or np.array_equal(values[0], bad):
            raise ArithmeticError("refinement failed here")
        return real(model, values, speeds, parts, **kw)

    monkeypatch.setattr(violations, "between_points", flaky)
    got = check_realisations(*args, accuracy=1e-8, design="flaky")
    assert got.failed.tolist() == [False, False, True, False, False, False]
    assert "refinement between speeds: refinement failed here" in got.messages[2]
    keep = ~got.failed
    for name in ("j", "j_between", "broken", "score"):
        np.testing.assert_array_equal(getattr(got, name)[keep], getattr(good, name)[keep])


def test_the_check_of_realisations_is_the_same_on_local_workers():
    """The Monte Carlo's blocks give the same arrays serially and on two local lanes."""
    from enginemount.execution.local import LocalExecutor
    from enginemount.uncertainty.robust_design import Draws, check_realisations

    p = parse_problem(paper())
    model = model_for(p)
    dp = design_problem_of(p, model)
    args = (model, dp, model.values(), Draws.of(sample_design(model, p.tolerances), 40, 4),
            [5.5, 5.7])
    one = check_realisations(*args, accuracy=1e-6, design="serial")
    with LocalExecutor(workers=2) as ex:
        two = check_realisations(*args, accuracy=1e-6, design="lanes", executor=ex)
    for name in ("j", "error", "broken", "score", "failed", "j_between", "speed_between_hz",
                 "beyond_between", "refine_skipped"):
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name))
    assert 0 < one.violated.sum() < 40


def test_the_check_of_realisations_shows_a_progress_bar(capsys):
    """As the Monte Carlo of kind: robustness: a bar over the realisations, shown when
    the run's context asks for progress, silent when it does not."""
    from enginemount.execution.context import RunContext
    from enginemount.uncertainty.robust_design import Draws, check_realisations

    p = parse_problem(paper())
    model = model_for(p)
    dp = design_problem_of(p, model)
    args = (model, dp, model.values(), Draws.of(sample_design(model, p.tolerances), 4, 1),
            [5.5])
    quiet = check_realisations(*args, accuracy=1e-6, design="quiet",
                               context=RunContext(progress=False))
    assert "realisations" not in capsys.readouterr().err
    shown = check_realisations(*args, accuracy=1e-6, design="shown",
                               context=RunContext(progress=True))
    err = capsys.readouterr().err
    assert "realisations (shown)" in err and "/4 " in err        # of 4 realisations
    np.testing.assert_array_equal(quiet.j, shown.j)
