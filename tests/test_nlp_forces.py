"""The optimiser's forces are the response's forces (issue 23, item 6).

For hysteretic mounts (loss factor, dynamic tables) the NLP's forced response is the
harmonic balance of ``kind: response`` written in CasADi (design/hill.py): its harmonics
against numpy's complex Hill solve (response/harmonic.py), its assembly against a
random complex Hill system for n = 1, 2, 7, its constant (LTI) form against the direct
per-harmonic solve, its objectives against the response path, its gradients against
central differences; and end to end, the summary's start and final objectives, speed by
speed, against ``kind: response`` run on the start problem and on ``optimized.yaml``
for viscous, loss-factor, dynamic-table and curve mounts."""

import copy
import json
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
import yaml

from enginemount import ProblemError
from enginemount.analyses.base import model_for
from enginemount.analyses.runner import check_problem, run_problem
from enginemount.cli import main
from enginemount.design.averaged import averaged_matrices
from enginemount.design.hill import hill_graph, hill_maps, hill_matrix
from enginemount.design.nlp import DesignNLP
from enginemount.design.spec import design_problem_of
from enginemount.design.verify import objective_value
from enginemount.problem import parse_problem
from enginemount.response.forced import over_revolutions
from enginemount.response.harmonic import harmonic_balance, harmonic_truncation, hill_solve
from test_mount_models import NODES, bilinear, engine, mount_list

DAMPING = {"x": 150.0, "y": 150.0, "z": 250.0}
TABLE = {"frequency_hz": [20.0, 60.0, 120.0], "stiffness": {"z": [2.2e5, 2.6e5, 3.1e5]},
         "loss_factor": {"x": [0.08, 0.1, 0.14], "z": [0.1, 0.15, 0.2]}}


def mounts_of(kind):
    """Four mounts of the two-cylinder engine of test_mount_models: viscous, with a loss
    factor, with dynamic tables (mounts 1 and 2), or with a z curve (mounts 1 and 2) and a
    loss factor."""
    if kind == "viscous":
        return mount_list(damping=dict(DAMPING))
    if kind == "loss":
        return mount_list(loss_factor={"x": 0.1, "y": 0.1, "z": 0.15})
    if kind == "table":
        m = mount_list(damping={"x": 20.0, "y": 20.0, "z": 20.0})
        for x in m[:2]:
            x["dynamic"] = copy.deepcopy(TABLE)
        return m
    m = mount_list(damping=dict(DAMPING), loss_factor={"x": 0.05, "y": 0.05, "z": 0.1})
    for x in m[:2]:
        x["stiffness"] = {"x": 1e5, "y": 1e5}
        x["curve"] = {"z": {"deflection": NODES, "force": bilinear(np.array(NODES)).tolist()}}
    return m


def optimize_data(kind, **analysis):
    """One variable, the z stiffness of the two mounts without tables or curves."""
    data = engine(mounts_of(kind))
    pair = [2, 3] if kind in ("table", "curve") else [0, 1]
    data["analysis"] = {"kind": "optimize", "speeds_hz": [25.0, 31.0], "intervals": 8,
                        "degree": 3, "rounds": 1,
                        "design": [{"parameter": [f"mounts[{i}].stiffness.z" for i in pair],
                                    "lower": 5e4, "upper": 4e5, "start": 2e5}], **analysis}
    return data


def two_stroke(mounts):
    """An engine of whole-order loads over one revolution (time-varying M(t))."""
    data = engine(mounts)
    data["engine"]["crankshaft"]["unbalance_radius"] = 0.002
    data["loads"] = [{"type": "moment", "amplitude": 40.0, "order": 1, "direction": [1, 0, 0]},
                     {"type": "force", "amplitude": 30.0, "order": 3, "phase_deg": 30,
                      "direction": [0, 0.3, 1], "point": [0.2, 0.0, 0.1]}]
    data["analysis"] = {"kind": "response", "speed_hz": 25.0}
    return parse_problem(data)


def _graph(model, H, revolutions, constant=False):
    v = model.values()
    i = model.parameters.index("speed_hz")
    p, f = ca.MX.sym("p", v.size), ca.MX.sym("f")
    pf = ca.vertcat(p[:i], f, p[i + 1:])
    a, b, loads = hill_graph(model, pf, f, H, revolutions, constant)
    out = ca.Function("hill", [p, f], [a, b, *loads])(v, v[i])
    return v, [np.array(x) for x in out]


@pytest.mark.parametrize("kind", ["loss", "table", "viscous"])
@pytest.mark.parametrize("cycle", ["two_stroke", "four_stroke"])
def test_the_nlp_hill_system_is_the_response_hill_system(kind, cycle):
    """The CasADi real form's harmonics equal numpy's complex solve (the same samples,
    the same Z), and its mount forces equal the response's transmitted forces."""
    from test_harmonic import small_engine

    if cycle == "four_stroke":
        problem = small_engine(mounts_of(kind))
    else:
        problem = two_stroke(mounts_of(kind))
    model = model_for(problem)
    r = problem.revolutions
    H = 12 * r
    v, (a, b, Fr, Fi, _, _, fr, fi) = _graph(model, H, r)
    system = over_revolutions(model.system(v), r)
    mounts = model.parameters.describe(v).mount_list()
    Q = hill_solve(system, H, mounts)
    scale = np.abs(Q).max()
    assert np.abs(a + 1j * b - Q[:, H:]).max() <= 1e-12 * scale
    # forces: against the response's harmonic forces at the same truncation
    from enginemount.response.transmitted import transmitted_forces

    resp = harmonic_balance(system, mounts, r, harmonics=H // 2, multipliers=np.zeros(1))
    assert resp.resolution["harmonics"] == H
    tf = transmitted_forces(mounts, resp, 12, r)
    c = np.fft.fft(tf.total_force, axis=1)[:, :H + 1] / tf.t.size
    assert np.abs(Fr + 1j * Fi - c).max() <= 1e-10 * np.abs(c).max()
    cm = np.fft.fft(tf.mount_force, axis=2)[:, :, :H + 1] / tf.t.size      # (m, 3, l)
    nm = len(mounts)
    got = (fr + 1j * fi).reshape(3, H + 1, nm).transpose(2, 0, 1)
    assert np.abs(got - cm).max() <= 1e-10 * np.abs(cm).max()


@pytest.mark.parametrize("n", [1, 2, 7, 60])
def test_hill_maps_assemble_the_real_form_of_any_complex_hill_system(n):
    """Random coefficients of real signals: the real system's solution is the complex
    system's (Q_-l = conj Q_l), for n = 1, 2, 7 and 60."""
    rng = np.random.default_rng(n)
    H, S, W = 3, 64, 1.7
    samples = {k: rng.normal(size=(S, n, n)) for k in "MDK"}
    samples["M"] += 4 * np.eye(n)
    Zc = rng.normal(size=(H + 1, n, n)) + 1j * rng.normal(size=(H + 1, n, n))
    Zc[0] = 0
    F = rng.normal(size=(S, n))
    Ah = {k: np.fft.fft(x, axis=0) / S for k, x in samples.items()}
    ls = np.arange(-H, H + 1)
    idx = (ls[:, None] - ls[None, :]) % S
    lw = (ls * W)[None, :, None, None]
    Hm = -lw**2 * Ah["M"][idx] + 1j * lw * Ah["D"][idx] + Ah["K"][idx]
    for j, l in enumerate(ls):
        Hm[j, j] += Zc[l] if l >= 0 else np.conj(Zc[-l])
    A = Hm.transpose(0, 2, 1, 3).reshape(ls.size * n, ls.size * n)
    Q = np.linalg.solve(A, (np.fft.fft(F, axis=0) / S)[ls % S].reshape(-1)).reshape(-1, n).T
    m = np.arange(2 * H + 1)

    def wide(X):                                  # [Re X_0 .. Re X_2H, Im X_0 .. Im X_2H]
        return np.hstack([*X.real, *X.imag])

    Ar = np.array(hill_matrix(n, H, ca.DM(np.hstack(
        [wide(Ah["K"][m]), W * wide(Ah["D"][m]), W**2 * wide(Ah["M"][m]), wide(Zc)]))))
    assert hill_maps(n, H).shape == (n * (6 * (2 * H + 1) + 2 * (H + 1)),
                                     n * (2 * H + 1) ** 2)
    Fh = np.fft.fft(F, axis=0)[:H + 1] / S
    rhs = np.r_[Fh[0].real, np.c_[Fh[1:].real, Fh[1:].imag].reshape(-1, n).ravel()]
    Y = np.linalg.solve(Ar, rhs).reshape(n, -1, order="F")
    got = np.c_[Y[:, 0], Y[:, 1::2] + 1j * Y[:, 2::2]]
    np.testing.assert_allclose(got, Q[:, H:], rtol=0, atol=1e-11 * np.abs(Q).max())


def test_the_constant_hill_system_is_the_direct_solve_per_harmonic():
    """The LTI pre-solve's model: M, D, K averaged over 24 samples, per harmonic
    (K + Z_l - (l W)^2 M + i l W D) Q_l = F_l, Z_l of the loss factor."""
    problem = two_stroke(mounts_of("loss"))
    model = model_for(problem)
    H = 12
    v, (a, b, *_rest) = _graph(model, H, 1, constant=True)
    f = v[model.parameters.index("speed_hz")]
    Mb, Db, Kb = (np.array(x) for x in averaged_matrices(model.coefficients, ca.DM(v),
                                                         ca.DM(f)))
    system = model.system(v)
    S = 8 * H
    F = np.fft.fft(system.evaluate(np.arange(S) * (system.period / S)).F, axis=0) / S
    mounts = model.parameters.describe(v).mount_list()
    Cm = np.array(model.functions["C_mounts"](v))
    Cv = sum(np.asarray(m.T()).T @ np.diag(m.viscous_damping()) @ np.asarray(m.T())
             for m in mounts)
    X = np.zeros((F.shape[1], H + 1), dtype=complex)
    for l in range(H + 1):
        w = 2 * np.pi * f * l
        Z = sum(np.asarray(m.T()).T @ np.diag(m.complex_stiffness([l * f])[:, 0]
                                              - np.array(m.stiffness.as_list()))
                @ np.asarray(m.T()) for m in mounts)
        X[:, l] = np.linalg.solve(Kb + Z - w**2 * Mb + 1j * w * (Db - Cm + Cv), F[l])
    assert np.abs(X[:, 1]).max() > 1e-3 * np.abs(X).max()        # orders 1 and 3 loaded
    assert np.abs(a + 1j * b - X).max() <= 1e-11 * np.abs(X).max()


@pytest.mark.parametrize("kind", ["loss", "table"])
@pytest.mark.parametrize("objective, orders", [("total_mean_square", ()),
                                               ("mount_rms_sum", ()),
                                               ("order_mean_square", (2, 4))])
def test_the_nlp_objective_is_the_response_objective(kind, objective, orders):
    """By construction: the NLP's objective equals the response path's (harmonic balance
    in numpy, the response's transmitted forces and mean squares) at the NLP's
    truncation, and that truncation is the one kind: response's adaptive harmonic
    balance reaches at the start design."""
    problem = parse_problem(optimize_data(kind, objective=objective,
                                          **({"orders": list(orders)} if orders else {})))
    model = model_for(problem)
    dp = design_problem_of(problem, model)
    nlp = DesignNLP(model, dp)
    v0 = nlp.dmap.values(nlp.dmap.start)
    v0[nlp.dmap.i_speed] = dp.speeds_hz[0]
    system, mounts = model.system(v0), model.parameters.describe(v0).mount_list()
    assert nlp.harmonics == harmonic_truncation(system, mounts) == harmonic_balance(
        system, mounts, multipliers=np.zeros(1)).resolution["harmonics"] == 24
    for d in (nlp.dmap.start, 1.3 * nlp.dmap.start):
        ref = objective_value(model, nlp.dmap.values(d), dp)       # kind: response's
        assert nlp.objective(d) == pytest.approx(ref, rel=1e-9)


def test_harmonic_balance_nlp_gradients_against_finite_differences():
    """Tied stiffness, a mirrored position, a loss factor (it moves the stand-in too, which
    the harmonic balance takes out again) and a dashpot, through the table mounts."""
    data = optimize_data("table")
    data["mounts"][3]["loss_factor"] = {"y": 0.12}
    data["analysis"]["design"] += [
        {"parameter": ["mounts[0].position.y", "mounts[1].position.y"], "factors": [1, -1],
         "lower": 0.1, "upper": 0.3, "start": 0.2},
        {"parameter": "mounts[3].loss_factor.y", "lower": 0.01, "upper": 0.5, "start": 0.12},
        {"parameter": "mounts[2].damping.x", "lower": 1.0, "upper": 500, "start": 20.0}]
    problem = parse_problem(data)
    model = model_for(problem)
    nlp = DesignNLP(model, replace(design_problem_of(problem, model), harmonics=6))
    assert nlp.harmonics == 12
    d0 = np.array([2.3e5, 0.22, 0.15, 35.0])
    G = nlp.gradient(d0)

    def central(i, h):
        e = np.zeros_like(d0)
        e[i] = h
        return (nlp.objective(d0 + e) - nlp.objective(d0 - e)) / (2 * h)

    for i in range(d0.size):
        # Richardson-extrapolated; the steps are large enough for the round-off of the
        # objective (~1e-13 relative) not to swamp the small loss-factor derivative
        h = 2e-3 * d0[i]
        fd = (4 * central(i, h / 2) - central(i, h)) / 3
        assert G[i] == pytest.approx(fd, rel=1e-5, abs=1e-7 * np.abs(G).max())


def _response_objectives(data, speeds):
    """The objective per speed from ``kind: response``'s summary fields: mean squares of
    the total force and moment (L = 1 m) are the squares of their RMS."""
    d = copy.deepcopy(data)
    d["analysis"] = {"kind": "response", "speeds_hz": list(speeds)}
    s = run_problem(parse_problem(d)).summary()
    return np.array([np.sum(np.square(r["total_force_rms_N"]))
                     + np.sum(np.square(r["total_moment_rms_N_m"])) for r in s["per_speed"]]), \
        s["per_speed"]


@pytest.mark.slow
@pytest.mark.parametrize("kind, method", [("viscous", "collocation"),
                                          ("loss", "harmonic_balance"),
                                          ("table", "harmonic_balance"),
                                          ("curve", "harmonic_balance")])
def test_summary_objectives_are_kind_response_on_the_start_and_on_optimized_yaml(
        kind, method, tmp_path):
    f = tmp_path / f"{kind}.yaml"
    data = optimize_data(kind)
    f.write_text(yaml.safe_dump(data))
    assert main(["run", str(f), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    optimized = yaml.safe_load((tmp_path / "out" / "optimized.yaml").read_text())
    if kind == "curve":                  # the z tangents moved: optimized.yaml's model
        assert "re-linearised at the optimum" in s["message"]
    for key, problem in (("initial", data), ("final", optimized)):
        ref, per_speed = _response_objectives(problem, s["speeds_hz"])
        assert [r["method"] for r in per_speed] == [method] * 2
        np.testing.assert_allclose(s[f"objective_by_speed_{key}"], ref, rtol=1e-6)
        assert s[f"objective_{key}"] == pytest.approx(ref.mean(), rel=1e-6)
        np.testing.assert_allclose(s[f"total_force_rms_N_{key}"],
                                   [r["total_force_rms_N"] for r in per_speed], rtol=1e-6)
    ver = s["verification"]
    assert ver["objective_method"] == method
    assert (s["harmonic_balance_harmonics"] is None) == (method == "collocation")
    # the NLP's own value: the same harmonic balance (to round-off) or a coarse collocation
    assert ver["objective_relative_difference"] < (1e-10 if method != "collocation" else 1e-3)
    assert (ver["objective_by_shooting"] is None) == (method != "collocation")


def test_a_wrong_harmonic_balance_objective_fails_the_verification():
    """The optimiser's objective against the response's harmonic balance: 10 % off fails
    and names both values and the truncation to raise."""
    from enginemount.design.result import OptimizationResult
    from enginemount.design.verdict import verify_optimum
    from enginemount.design.verification import StabilityCheck
    from enginemount.design.verify import instability_factors

    problem = parse_problem(optimize_data("loss"))
    model = model_for(problem)
    dp = design_problem_of(problem, model)
    nlp = DesignNLP(model, dp)
    d = nlp.dmap.start
    f = nlp.objective(d)
    dense = np.asarray(dp.speeds_hz, dtype=float)

    def check(v):
        j, err = instability_factors(model, v, dense, 1e-9)
        return StabilityCheck(dense, j, err)

    for claimed, ok in ((f, True), (1.1 * f, False)):
        res = OptimizationResult(True, "test", "Solve_Succeeded", 0, 0.0, nlp.dmap.names, d,
                                 d, f, claimed, (), np.zeros(2), np.zeros(2), None, 0)
        out = verify_optimum(model, dp, res, nlp, check, None)
        assert out.verification.objective_agrees == ok and out.success == ok
        assert out.objective_final == pytest.approx(f, rel=1e-12)   # kind: response's
        if not ok:
            assert ("the objective by the response's harmonic balance (24 harmonics), "
                    f"{f:.6g} N^2, differs from the optimiser's {claimed:.6g} N^2"
                    in out.message)
            assert "analysis.harmonics" in out.message
        assert out.response_warnings == ()          # 24 harmonics meet the accuracy
    # one harmonic per revolution cannot hold the pistons' second order: the final
    # design's responses say so, with the speed, and the NLP has the same truncation
    few = replace(dp, harmonics=1)
    nlp = DesignNLP(model, few)
    f = nlp.objective(d)
    res = OptimizationResult(True, "test", "Solve_Succeeded", 0, 0.0, nlp.dmap.names, d, d,
                             f, f, (), np.zeros(2), np.zeros(2), {}, 0)
    out = verify_optimum(model, few, res, nlp, check, None)
    assert out.success and out.objective_final == pytest.approx(f, rel=1e-12)
    assert [w[:60] for w in out.response_warnings] == [
        "the optimum's forced response at 25 Hz (kind: response's): h",
        "the optimum's forced response at 31 Hz (kind: response's): h"]
    assert all("harmonic balance: truncation error estimate" in w
               and "analysis.harmonics = 1 set the truncation" in w
               for w in out.response_warnings)


def test_harmonics_belong_to_hysteretic_mounts():
    data = optimize_data("viscous", harmonics=8)
    with pytest.raises(ProblemError, match=r"analysis\.harmonics: is the truncation of the "
                                           r"harmonic balance"):
        check_problem(parse_problem(data))
    data = optimize_data("loss", harmonics=64)
    with pytest.raises(ProblemError, match=r"analysis\.harmonics"):
        parse_problem(data)
    problem = parse_problem(optimize_data("loss", harmonics=8))
    check_problem(problem)
    model = model_for(problem)
    assert DesignNLP(model, design_problem_of(problem, model)).harmonics == 16



def test_threaded_speeds_of_the_harmonic_balance_nlp_equal_the_serial_ones():
    """The dense LAPACK solve inside CasADi's threaded map: each column is the same
    arithmetic as one speed alone."""
    problem = parse_problem(optimize_data("table"))
    model = model_for(problem)
    dp = design_problem_of(problem, model)
    serial, threaded = DesignNLP(model, dp), DesignNLP(model, dp, threads=2)
    x = serial.dmap.to_x(serial.dmap.start) + 0.1
    for gradients in (False, True):
        a = serial.speed_values(x, [25.0, 28.0, 31.0], gradients)
        b = threaded.speed_values(x, [25.0, 28.0, 31.0], gradients)
        assert all(np.array_equal(u, v) for u, v in zip(a, b, strict=True))
