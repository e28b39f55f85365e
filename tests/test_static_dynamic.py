"""Static and dynamic apart (issue 23, item 5): order 0, the static part of a force, is not
a vibration. The RMS and peaks of ``response`` and ``compare`` and every objective of
``optimize`` are of the dynamic part (orders > 0); the static part is reported beside
them. Checked against a harmonic solution written here, against the closed integral of
p dV (the mean gas torque) and by adding a constant force to a forcing, which must not
change any dynamic number (exactly so in the ``paper`` formulation, whose K is
constant: the constant force's response is the constant ``K^-1 F0``)."""

import contextlib
import csv
import io
import json
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import yaml

from enginemount.cli import main
from enginemount.design.nlp import DesignNLP
from enginemount.design.spec import design_problem
from enginemount.design.verify import objective_value
from enginemount.models import formulation as make_formulation
from enginemount.models.base import build_model
from enginemount.periodic.system import PeriodicSystem
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.response.forced import compare, forced_response
from fixtures import study_view

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
F0 = np.array([30.0, -20.0, 50.0, 7.0, -3.0, 4.0])      # a constant load, N and N m


def single_cylinder(formulation="paper", peak_bar=40.0, analysis=None):
    """The bundled single-cylinder engine with a two-stroke gas table (a smooth
    combustion hump: a linear table's kinks slow the collocation's convergence) and
    linear mounts: nothing holds the mean gas torque, so the mounts carry it at order 0."""
    data = study_view("single-cylinder-study", "compare")
    data["formulation"] = formulation
    if formulation == "paper":               # its closed forms lump the con-rod
        data["engine"]["cylinders"][0]["conrod_mass"] = 0.0
    a = np.linspace(0.0, 360.0, 73)
    p = 1e4 + peak_bar * 1e5 * (1 + np.cos(np.radians(a - 10.0))) / 2
    data["engine"]["gas"] = {"bore": 0.08, "pressure": {"crank_angle_deg": a.tolist(),
                                                         "pressure_Pa": p.tolist()}}
    data["analysis"] = analysis or {"kind": "response", "speed_hz": 14.0, "intervals": 32}
    return data


def closed_integral_torque(data) -> float:
    """Mean gas torque, N m: the closed integral of p dV over the 360-deg cycle over 2 pi
    (a Stieltjes sum of the table's periodic interpolation against the exact volume above
    the piston, from the slider-crank written here; V_c and x_TDC cancel)."""
    eng = data["engine"]
    cyl = eng["cylinders"][0]
    gas = eng["gas"]
    theta = np.linspace(0.0, 360.0, 400_001)
    p = np.interp(theta, gas["pressure"]["crank_angle_deg"], gas["pressure"]["pressure_Pa"],
                  period=360.0)
    tdc = 90.0 - cyl["phase_deg"]            # a two-stroke cylinder's one TDC
    th = np.radians(theta + tdc + cyl["phase_deg"])
    r, length = eng["crank_radius"], eng["conrod_length"]
    x = r * np.sin(th) + np.sqrt(length**2 - (r * np.cos(th)) ** 2)
    V = -np.pi * gas["bore"] ** 2 / 4 * x
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(V))) / (2 * np.pi)


def shifted_model(problem):
    """The problem's model with ``F0`` added to its forcing (``balanced`` subtracts a
    constant from F)."""
    return build_model(problem.plant, make_formulation(problem.formulation), balanced=-F0)


def hand_system(model, values, omega, F1):
    """Constant M, D, K (the model's at t = 0; the paper formulation's K is constant)
    forced by ``F0 + Re(F1 exp(i omega t))``."""
    s = model.system(values)
    c = s.evaluate([0.0])
    t = ca.SX.sym("t")
    p = ca.SX.sym("p", values.size)
    F = ca.DM(F0) + ca.DM(F1.real) * ca.cos(omega * t) - ca.DM(F1.imag) * ca.sin(omega * t)
    fun = ca.Function("coefficients", [t, p], [ca.DM(c.M[0]), ca.DM(c.D[0]), ca.DM(c.K[0]), F],
                      ["t", "p"], ["M", "D", "K", "F"])
    return PeriodicSystem.from_function(fun, s.period, values), c.M[0], c.D[0], c.K[0]


def test_rms_peak_and_mean_are_those_of_a_harmonic_solution_by_hand():
    """q = K^-1 F0 + Re(X e^{i w t}), (K - w^2 M + i w D) X = F1; mount k pushes the ground
    with k u + c u', u = [I, -skew(r)] q, all written here: the RMS is |f_1| / sqrt(2),
    the peak |f_1| (orders > 0 only), the mean k u_0 (order 0)."""
    data = single_cylinder()
    problem = parse_problem(data)
    model = model_for(problem)
    f = 14.0
    values = model.values({"speed_hz": f})
    omega = 2 * np.pi * 3 * f                                  # order 3
    F1 = np.array([40.0, 25j, -60.0 + 10j, 5.0, 3j, -2.0])
    system, M, D, K = hand_system(model, values, omega, F1)
    r = forced_response(model, values, system=system, intervals=32)
    X = np.linalg.solve(K - omega**2 * M + 1j * omega * D, F1)
    q0 = np.linalg.solve(K, F0)
    rms, peak, mean, moment = [], [], [], np.zeros(3)
    for m in data["mounts"]:
        x, y, z = m["position"]
        T = np.array([[1, 0, 0, 0, z, -y], [0, 1, 0, -z, 0, x], [0, 0, 1, y, -x, 0]])
        k = np.array([m["stiffness"][a] for a in "xyz"])
        c = np.array([m["damping"][a] for a in "xyz"])
        f1 = (k + 1j * omega * c) * (T @ X)
        rms.append(np.abs(f1) / np.sqrt(2))
        peak.append(np.abs(f1))
        mean.append(k * (T @ q0))
        moment += np.cross(m["position"], mean[-1])
    scale = np.max(peak)
    np.testing.assert_allclose(r.forces.rms, rms, rtol=0, atol=1e-7 * scale)
    # the peak is the largest of the samples: within cos(pi * 3 / samples) of |f_1| at
    # order 3 (256 samples of the period)
    n = r.forces.t.size
    assert np.all(r.forces.peak <= np.array(peak) + 1e-7 * scale)
    assert np.all(r.forces.peak >= np.array(peak) * np.cos(np.pi * 3 / n) - 1e-7 * scale)
    np.testing.assert_allclose(r.forces.mean, mean, rtol=0, atol=1e-7 * np.abs(mean).max())
    np.testing.assert_allclose(r.forces.mean_total()[0], np.sum(mean, axis=0), rtol=0,
                               atol=1e-7 * np.abs(mean).max())
    np.testing.assert_allclose(r.forces.mean_total()[1], moment, rtol=0,
                               atol=1e-7 * np.abs(moment).max())
    # the whole signal's mean square is the dynamic part's plus the static part's
    whole = np.mean(r.forces.mount_force**2, axis=-1)
    np.testing.assert_allclose(whole, r.forces.rms**2 + r.forces.mean**2, rtol=1e-12)


def test_a_constant_force_does_not_change_the_dynamic_part():
    """Paper formulation (constant K), the engine's own forcing with the gas: adding F0
    moves every mean and no RMS, peak or order > 0."""
    problem = parse_problem(single_cylinder())
    model, shifted = model_for(problem), shifted_model(problem)
    a = forced_response(model, model.values({"speed_hz": 14.0}), intervals=32)
    b = forced_response(shifted, shifted.values({"speed_hz": 14.0}), intervals=32)
    fa, fb = a.forces, b.forces
    for x, y in ((fa.rms, fb.rms), (fa.peak, fb.peak), (fa.rms_total(), fb.rms_total()),
                 (fa.peak_total(), fb.peak_total()),
                 (fa.mount_orders[..., 1:], fb.mount_orders[..., 1:])):
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9 * np.abs(fa.peak).max())
    # the means move by the mounts' share of F0: K_mounts q0 = F0, so the total force
    # and moment move by F0's force and its moment about A
    dF, dM = (np.subtract(u, v) for u, v in zip(fb.mean_total(), fa.mean_total(),
                                                strict=True))
    np.testing.assert_allclose(dF, F0[:3], rtol=1e-7)
    np.testing.assert_allclose(dM, F0[3:], rtol=1e-7)


def test_compare_differences_are_of_the_dynamic_parts():
    """The time-varying and constant models differ by the same dynamic amount whatever
    constant force is added (both move by the same K^-1 F0)."""
    problem = parse_problem(single_cylinder())
    model, shifted = model_for(problem), shifted_model(problem)
    a = compare(model, [14.0], intervals=32)
    b = compare(shifted, [14.0], intervals=32)
    assert a.total_force_difference[0] > 1e-3          # the models do differ
    for name in ("mount_difference", "total_force_difference", "total_moment_difference"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-7, atol=1e-10)
    # the DOFs that move (this engine leaves fore-aft, pitch and yaw still: their
    # differences are ratios of round-off)
    q = a.varying[0].response.q
    moving = np.std(q, axis=1) > 1e-6 * np.std(q, axis=1).max()
    assert moving.sum() == 3
    np.testing.assert_allclose(b.dof_difference[0, moving], a.dof_difference[0, moving],
                               rtol=1e-7, atol=1e-10)     # heave: the models agree to 2e-12


def test_response_reports_the_mean_gas_torque_as_the_static_part(tmp_path):
    """The mounts carry the reaction of the mean gas torque at order 0 (nothing holds it):
    ``total_moment_mean_N_m`` is minus the closed integral of p dV over 2 pi, the RMS
    leaves it out, and RMS^2 + mean^2 is the mean square of the written time history."""
    data = single_cylinder()
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    out = tmp_path / "o"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["run", str(f), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    T = closed_integral_torque(data)
    assert s["mean_gas_torque_Nm"] == pytest.approx(T, rel=1e-6)
    mean_m, rms_m = np.array(s["total_moment_mean_N_m"]), np.array(s["total_moment_rms_N_m"])
    assert mean_m[0] == pytest.approx(-T, rel=1e-5)     # the ground receives -T about e1
    with open(out / "forces.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    for axis in "xyz":
        x = np.array([float(r[f"total_moment_{axis}_N_m"]) for r in rows])
        i = "xyz".index(axis)
        assert rms_m[i] == pytest.approx(np.sqrt(np.mean((x - x.mean()) ** 2)), rel=1e-9)
        assert rms_m[i] ** 2 + mean_m[i] ** 2 == pytest.approx(np.mean(x**2), rel=1e-9)
        assert s["total_moment_peak_N_m"][i] == pytest.approx(np.abs(x - x.mean()).max(),
                                                              rel=1e-9)
    np.testing.assert_allclose(np.sum(s["mount_force_mean_N"], axis=0),
                               s["total_force_mean_N"], rtol=1e-9, atol=1e-9)
    text = buf.getvalue()
    assert "dynamic part (orders > 0): total force RMS" in text
    assert "static part (order 0, not in the RMS): total force mean" in text


def _nlp_problem(formulation, objective, orders, include_static):
    data = single_cylinder(formulation, analysis={
        "kind": "optimize", "speeds_hz": [14.0], "intervals": 24, "degree": 4,
        "design": [{"parameter": "mounts[0].stiffness.z", "lower": 5e3, "upper": 2e5,
                    "start": 4e4}]})
    problem = parse_problem(data)
    dp = replace(design_problem(problem.analysis), objective=objective, orders=orders,
                 include_static=include_static)
    return data, problem, dp


@pytest.mark.parametrize("objective, orders", [("total_mean_square", ()),
                                               ("mount_rms_sum", ()),
                                               ("order_mean_square", (1, 2))])
def test_each_objective_is_of_the_dynamic_part_unless_asked(objective, orders):
    """The NLP's objective equals the analysis path's (forced_response by shooting), of
    the dynamic part by default and with the static part under ``include_static``; a
    constant force leaves the dynamic objective unchanged; the static part of
    ``total_mean_square`` is the mean gas torque squared (the closed integral of p dV):
    what no mount design changes."""
    data, problem, dp = _nlp_problem("paper", objective, orders, False)
    model, shifted = model_for(problem), shifted_model(problem)
    d = np.array([6e4])
    got = {}
    for inc in (False, True):
        dpi = replace(dp, include_static=inc)
        nlp = DesignNLP(model, dpi)
        got[inc] = nlp.objective(d)
        ref = objective_value(model, nlp.dmap.values(d), dpi, method="shooting")
        # the gas table's kinks slow the collocation's convergence: measured 1e-4 at 24
        # intervals (1e-5 at 64)
        assert got[inc] == pytest.approx(ref, rel=3e-4)
        if inc:
            static = ref - objective_value(model, nlp.dmap.values(d), dp, method="shooting")
    assert DesignNLP(shifted, dp).objective(d) == pytest.approx(got[False], rel=1e-9)
    assert got[True] > got[False]
    if objective != "mount_rms_sum":         # the mean total force is 0, the moment -T e1
        assert static == pytest.approx(closed_integral_torque(data) ** 2, rel=1e-4)


def test_optimize_with_the_static_part_reports_the_reduction_of_the_dynamic_part(tmp_path):
    """``include_static: true`` minimises the old objective (orders >= 0); the summary's
    ``objective_reduction`` stays that of the dynamic part, which the design changes,
    and the difference of the two objectives is the mean gas torque squared."""
    tied = [f"mounts[{i}].stiffness.z" for i in range(4)]
    data = single_cylinder(analysis={
        "kind": "optimize", "speeds_hz": [12.0, 16.0], "intervals": 24, "rounds": 1,
        "include_static": True, "max_iter": 30,
        "design": [{"parameter": tied, "lower": 1e4, "upper": 2e5, "start": 4e4}]})
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    out = tmp_path / "o"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        assert main(["run", str(f), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["objective_includes_static"] is True
    start, end = s["objective_dynamic_initial"], s["objective_dynamic_final"]
    assert s["objective_reduction"] == pytest.approx(1 - end / start, rel=1e-12)
    assert s["objective_reduction_with_static"] == pytest.approx(
        1 - s["objective_final"] / s["objective_initial"], rel=1e-12)
    # the dynamic part at the start by the analysis path (shooting)
    problem = parse_problem(data)
    model = model_for(problem)
    dp = replace(design_problem(problem.analysis), include_static=False)
    values = model.values({p: 4e4 for p in tied})
    assert start == pytest.approx(objective_value(model, values, dp, method="shooting"),
                                  rel=3e-4)
    # what the static part adds at either design: the mean gas torque squared (the
    # collocation's quadrature of the table's kinks: measured 8e-4)
    T2 = closed_integral_torque(data) ** 2
    assert s["objective_initial"] - start == pytest.approx(T2, rel=2e-3)
    assert s["objective_final"] - end == pytest.approx(T2, rel=2e-3)
    assert "its dynamic part (orders > 0), which the design changes" in buf.getvalue()
