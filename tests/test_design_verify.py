"""The optimiser's independent verification of the static limits and ratios: the
deflections are those of an analytic case, and an optimum that breaks a limit is not
reported as a success."""

from dataclasses import replace

import numpy as np

from enginemount.design.messages import OBJECTIVE_RTOL, verdict_text
from enginemount.design.nlp import DesignNLP, threads_supported
from enginemount.design.optimizer import optimize_mounts
from enginemount.design.problem import RatioBound
from enginemount.design.result import OptimizationResult
from enginemount.design.spec import design_problem
from enginemount.design.verdict import verify_optimum
from enginemount.design.verification import (
    ModeRow,
    RatioRow,
    StabilityCheck,
    StaticRow,
    Verification,
)
from enginemount.design.verify import instability_factors, ratio_check, static_limit_check
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from fixtures import paper_design


def _paper_data():
    """The bundled paper-engine optimisation problem (paper-engine-design-study's
    ``optimize`` as a file of its own)."""
    return paper_design()


def _paper_problem(**analysis):
    data = _paper_data()
    data["analysis"].pop("lti_presolve", None)
    data["analysis"].update({"speeds_hz": [5.35, 5.45], "intervals": 8, "degree": 3,
                             "starts": 1, **analysis})
    return parse_problem(data)


def _total_mass(data):
    eng = data["engine"]
    return (eng["frame"]["mass"] + eng["crankshaft"]["mass"]
            + sum(c["piston_mass"] for c in eng["cylinders"]))


def test_gravity_sag_of_four_equal_mounts_is_weight_over_four_k():
    """Symmetric engine, pistons symmetric along e1, four equal mounts: every mount sags
    m g / (4 k_z) and nothing else (the analytic case)."""
    problem = _paper_problem()
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    values = model.values()
    k_z = values[model.parameters.index("mounts.symmetric.stiffness.z")]
    g = values[model.parameters.index("gravity")]
    sag = _total_mass(_paper_data()) * g / (4 * k_z)
    rows, ok = static_limit_check(model, values, dp)
    z = [r for r in rows if r.axis == "z"]
    assert len(z) == 4 and all(r.load_case == "gravity" for r in z)
    np.testing.assert_allclose([r.deflection_m for r in z], -sag, rtol=1e-9)
    assert ok == (sag <= z[0].max_m * (1 + 1e-6))
    tight = replace(dp, static_limits=(), max_static_deflection=0.99 * sag)
    rows, ok = static_limit_check(model, values, tight)
    assert not ok and sum(not r.ok for r in rows) == 4      # the four z rows only
    loose = replace(dp, static_limits=(), max_static_deflection=1.01 * sag)
    assert static_limit_check(model, values, loose)[1]


def test_ratio_check_reads_the_design_values():
    problem = _paper_problem()
    model = model_for(problem)
    values = model.values()
    kz = "mounts.symmetric.stiffness.z"
    ky = "mounts.symmetric.stiffness.y"
    q = values[model.parameters.index(ky)] / values[model.parameters.index(kz)]
    dp = design_problem(problem.analysis)
    rows, ok = ratio_check(model, values, replace(dp, ratios=(RatioBound(ky, kz, 0.5 * q,
                                                                           2 * q),)))
    assert ok and rows[0].ratio == q
    assert not ratio_check(model, values, replace(dp, ratios=(RatioBound(ky, kz, 1.1 * q),)))[1]


def _start_case():
    """The paper-engine problem at its start design, as a result handed to the
    verification: ``(model, dp, nlp, result(claimed objective), check)``, the stability
    check on the design speeds themselves (fast)."""
    problem = _paper_problem()
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    nlp = DesignNLP(model, dp)
    dm = nlp.dmap
    d = np.array(dm.start, dtype=float)
    sp, w = nlp.grid()
    f = nlp.evaluate(dm.to_x(d), sp, w)[0]
    j = nlp.instability_factors(dm.to_x(d), dp.speeds_hz)
    dense = np.asarray(dp.speeds_hz, dtype=float)

    def result(claimed=f):
        return OptimizationResult(True, "test", "Solve_Succeeded", 0, 0.0, dm.names, d, d,
                                  f, claimed, (), j, j, None, 0, accuracy=1e-9)

    def check(v):
        jj, err = instability_factors(model, v, dense, 1e-9)
        return StabilityCheck(dense, jj, err)

    return model, dp, nlp, result, check


def test_an_optimum_that_breaks_a_static_limit_fails_verification():
    """A design handed to the verification (as the SLSQP baseline's is) that sags more
    than the limit: success false, and the message names the mount and the limit."""
    model, dp, nlp, result, check = _start_case()
    values = nlp.dmap.values(nlp.dmap.start)
    sag = -min(r.deflection_m for r in static_limit_check(model, values, replace(
        dp, static_limits=(), max_static_deflection=1.0))[0])
    for limit, broken in ((0.9 * sag, True), (1.1 * sag, False)):
        dpl = replace(dp, static_limits=(), max_static_deflection=limit)
        out = verify_optimum(model, dpl, result(), nlp, check, None)
        rows = out.verification.static_limits
        assert [r.ok for r in rows if r.axis == "z"] == [not broken] * 4
        assert ("static deflection of mount" in out.message) == broken
        if broken:
            assert not out.success and f"limit {1e3 * limit:.3f} mm" in out.message


def test_an_objective_the_analysis_path_does_not_reproduce_fails_verification():
    """The optimiser's objective against shooting's: a result whose objective is 10 %
    off (as the mount_rms_sum objective was by half until 2026-12-17) fails, naming both
    values; the true value verifies."""
    model, dp, nlp, result, check = _start_case()
    f = result().objective_final
    dpl = replace(dp, static_limits=(), max_static_deflection=None)
    for claimed, agrees in ((f, True), (1.1 * f, False)):
        out = verify_optimum(model, dpl, result(claimed), nlp, check, None)
        ver = out.verification
        assert ver.objective_agrees == agrees
        assert (ver.objective_relative_difference <= OBJECTIVE_RTOL) == agrees
        assert ("objective by shooting," in out.message) == (not agrees)
        if agrees:
            assert out.success and "; verified:" in out.message
        else:
            assert not out.success
            assert f"{claimed:.6g} N^2" in out.message
            assert f"{ver.objective_by_shooting:.6g} N^2" in out.message


def test_verdict_on_a_mode_window_names_the_mode_its_numbers_and_the_window():
    from enginemount.design.problem import ModeWindow

    problem = replace(_design_problem_for_verdict(),
                      mode_windows=(ModeWindow("roll", 3.0, 12.0),
                                    ModeWindow("bounce", None, None, 0.9)))
    rows = [ModeRow("roll", 1.44, 0.436, False), ModeRow("bounce", 8.0, 0.8, False)]
    text = verdict_text(problem, _ver([0.9] * 3, [0.0] * 3, mode_windows=rows))
    # both broken windows, the count first
    assert text.startswith("; verification FAILED (2 checks): the dominant roll mode "
                           "(1.4400 Hz, energy fraction 0.436) breaks its window "
                           "(frequency outside [3.0, 12.0] Hz); no mode holds most of the "
                           "roll energy")
    assert ("min_energy_fraction (e.g. 0.6) to decouple it; the dominant bounce mode "
            "(8.0000 Hz, energy fraction 0.800) breaks its window (energy fraction below "
            "0.9)") in text
    rows[0] = replace(rows[0], frequency_hz=5.0, ok=True)
    text = verdict_text(problem, _ver([0.9] * 3, [0.0] * 3, mode_windows=rows))
    assert text.endswith("the dominant bounce mode (8.0000 Hz, energy fraction 0.800) breaks "
                         "its window (energy fraction below 0.9)")
    # only the broken condition is named; a window that already asks for decoupling
    # gets no advice to add it
    both = replace(problem, mode_windows=(ModeWindow("roll", 1.0, 12.0, 0.6),))
    row = [ModeRow("roll", 1.44, 0.45, False)]
    text = verdict_text(both, _ver([0.9] * 3, [0.0] * 3, mode_windows=row))
    assert "breaks its window (energy fraction below 0.6)" in text
    assert "frequency" not in text.split("breaks")[1] and "give its window" not in text


def test_threaded_speeds_give_the_serial_values_and_gradients():
    """The NLP's speeds on two threads (CasADi's threaded map) against one at a time:
    the same values and gradients, and the same evaluation counts."""
    problem = _paper_problem(speeds_hz=[5.35, 5.45, 5.5])
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    serial, threaded = DesignNLP(model, dp), DesignNLP(model, dp, threads=2)
    assert threaded.threads == (2 if threads_supported() else 1)
    sp, w = serial.grid()
    x = serial.dmap.to_x(serial.dmap.start) * 1.01
    for gradients in (False, True):
        a = serial.speed_values(x, sp, gradients)
        b = threaded.speed_values(x, sp, gradients)
        assert len(a) == len(b) == (4 if gradients else 2)
        for u, v in zip(a, b, strict=True):
            assert u.shape == v.shape
            np.testing.assert_array_equal(v, u)      # bit for bit
            assert v.flags.c_contiguous == u.flags.c_contiguous
    assert serial.evaluations == threaded.evaluations


def test_threaded_speeds_give_the_same_optimum():
    """The whole solve (LTI pre-solve and the time-varying NLP) on one and on two
    threads: the same iterates, so the same optimum bit for bit. (Products with the
    per-speed gradient arrays must see the same memory layout: a transposed view takes
    another BLAS path and moved this optimum by 2e-8 N s/m before it was fixed.)"""
    problem = _paper_problem(speeds_hz=[5.35, 5.45, 5.5], lti_presolve=True, max_iter=15)
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    one = optimize_mounts(model, dp, verify=False, threads=1)
    two = optimize_mounts(model, dp, verify=False, threads=2)
    np.testing.assert_array_equal(two.optimum, one.optimum)
    assert two.iterations == one.iterations and two.history == one.history


def test_a_singular_mount_stiffness_is_a_failed_row_not_an_exception():
    problem = _paper_problem()
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    values = np.array(model.values(), dtype=float)
    for axis in "xyz":
        values[model.parameters.index(f"mounts.symmetric.stiffness.{axis}")] = 0.0
    rows, ok = static_limit_check(model, values, dp)
    assert not ok and [r.summary() for r in rows] == [
        {"load_case": "gravity", "ok": False,
         "error": "the mount stiffness matrix is singular: no static equilibrium (the engine "
                  "floats free in some direction)"}]


def _ver(j, err, stable=True, **more):
    """A :class:`Verification` of three speeds (its stability flag ``stable``; the
    objective agreeing within 1e-9 unless ``more`` says otherwise)."""
    base = {"natural_frequencies_hz": None, "natural_frequencies_satisfied": True,
            "objective_optimizer": 1.0, "objective_optimizer_initial": 2.0,
            "objective_method": "collocation", "objective_by_shooting": 1.0,
            "objective_reference": 1.0,
            "objective_reference_label": "the objective by shooting",
            "objective_relative_difference": 1e-9,
            "instability_factor_initial_design": np.ones(3)}
    j = np.array(j)
    return Verification(np.array([5.0, 5.1, 5.2]), j, np.array(err), float(j.max()), stable,
                        **(base | more))


def test_verdict_names_the_speed_that_breaks_rho_max_whatever_the_other_estimates():
    """j exceeds rho_max + its own error estimate at one speed while a larger estimate
    elsewhere would cover it: a stability failure at that speed (this branch once fell
    into the natural-frequency message and raised on a problem without those bounds)."""
    problem = _design_problem_for_verdict()
    j, err = [0.9, 0.9995, 0.9], [1e-9, 1e-9, 1e-2]
    stable_ok = StabilityCheck(np.array([5.0, 5.1, 5.2]), np.array(j),
                               np.array(err)).passes(problem.rho_max)
    assert not stable_ok
    text = verdict_text(problem, _ver(j, err, stable_ok))
    assert "max |multiplier| = 0.999500" in text and "5.1000 Hz" in text


def test_verdict_on_a_one_sided_ratio_and_on_what_holds():
    problem = _design_problem_for_verdict()
    row = RatioRow("a", "b", 2.5, None, 2.0, False)
    text = verdict_text(problem, _ver([0.9] * 3, [0.0] * 3, ratios=[row]))
    assert text.endswith("a / b = 2.5 above its maximum 2.0")
    held = replace(row, ratio=1.5, ok=True)
    text = verdict_text(problem, _ver([0.9] * 3, [0.0] * 3, ratios=[held]))
    assert text.startswith("; verified:") and text.endswith("within 1.0e-09, ratios hold")
    # what holds names the checks the problem has, no others
    both = replace(problem, natural_frequency_bounds_hz=(None, 9.0))
    text = verdict_text(both, _ver([0.9] * 3, [0.0] * 3, ratios=[held],
                                   static_limits=[StaticRow("gravity", True)]))
    assert text.endswith(", static limits, ratios and natural frequency bounds hold")
    text = verdict_text(problem, _ver([0.9] * 3, [0.0] * 3))
    assert text.endswith("within 1.0e-09")
    # an agreement inside the gate but within a decade of it says so
    text = verdict_text(problem, _ver([0.9] * 3, [0.0] * 3,
                                      objective_relative_difference=4e-4))
    assert text.endswith("within 4.0e-04 (near the 0.001 limit: more collocation intervals "
                         "would give margin)")


def test_verdict_lists_every_failed_check_stability_first():
    problem = _design_problem_for_verdict()
    ratio = RatioRow("a", "b", 0.1, 0.3, None, False)
    statics = [StaticRow("gravity", d <= 3e-4, m, "z", -d, 3e-4)
               for m, d in ((1, 7.8e-4), (2, 7.9e-4), (3, 2e-4))]
    ver = _ver([0.9, 1.2, 0.9], [0.0] * 3, False, ratios=[ratio], static_limits=statics)
    text = verdict_text(problem, ver)
    assert text.startswith("; verification FAILED (3 checks): max |multiplier| = 1.200000")
    assert ("; static deflection of mount 2 along z under 'gravity' is -0.790 mm, limit "
            "0.300 mm (the worst of 2 broken static limits); a / b = 0.1 below its minimum "
            "0.3") in text
    # a load case without an equilibrium does not hide the limits broken in others
    statics.append(StaticRow("brake", False, error="the mount stiffness is singular"))
    ver = _ver([0.9] * 3, [0.0] * 3, static_limits=statics)
    text = verdict_text(problem, ver)
    assert text == ("; verification FAILED: static load case 'brake': the mount stiffness "
                    "is singular; static deflection of mount 2 along z under 'gravity' is "
                    "-0.790 mm, limit 0.300 mm (the worst of 2 broken static limits)")


def _design_problem_for_verdict():
    problem = _paper_problem()
    return design_problem(problem.analysis)


def test_the_optimum_as_parameter_values_follows_ties_mirrors_and_factors():
    """OptimizeAnalysis.design_values (what the run's warnings describe) against the
    NLP's own map of the design to parameter values, with a tied, a mirrored and a
    scaled variable."""
    from types import SimpleNamespace

    from enginemount.analyses.optimize import OptimizeAnalysis
    from enginemount.design.problem import DesignVariable
    from enginemount.design.terms import design_map

    problem = _paper_problem()
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    design = (DesignVariable(("mounts.symmetric.stiffness.z", "mounts.symmetric.stiffness.x"),
                             1e5, 5e6, 2e6),
              DesignVariable(("mounts.symmetric.half_width", "mounts.symmetric.half_length"),
                             0.1, 3.0, 0.7, (1.0, -2.0)),
              DesignVariable("mounts.symmetric.damping.y", 10.0, 1e4, 900.0, (0.5,)))
    dp = replace(dp, design=design)
    d = np.array([1.7e6, 0.8, 1200.0])
    res = OptimizeAnalysis({}, SimpleNamespace(optimum=d), design, ("",) * 3, (), None, None,
                           None, dp.objective, dp.rho_max, "")
    want = design_map(model, dp).values(d)
    np.testing.assert_array_equal(res.design_values(model), want)
    i = model.parameters.index
    assert want[i("mounts.symmetric.half_length")] == -1.6
    assert want[i("mounts.symmetric.damping.y")] == 600.0
