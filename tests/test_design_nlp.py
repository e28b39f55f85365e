"""The mount-design NLP's building blocks against independent computations: the
stability aggregate (conservative, tight, exact gradient), the Gauss-Legendre and RK4
monodromy graphs against the Floquet engine, the linear-solve collocation against the
analysis path, the modal constraints' Jacobian, and every NLP gradient against central
differences."""

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from enginemount.design.aggregate import aggregate_gradient, ks_overestimate, ks_value
from enginemount.design.collocation import collocation_graph
from enginemount.design.modal import blended_modes, blended_modes_jacobian, identified_modes
from enginemount.design.monodromy_block import monodromy_graph
from enginemount.design.nlp import DesignNLP, default_sharpness
from enginemount.design.spec import design_problem
from enginemount.monodromy.driver import floquet
from enginemount.monodromy.integrators.rk4 import monodromy_rk4
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.response.periodic import periodic_response
from fixtures import paper_design


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, (6, 6), elements=st.floats(-3, 3)),
       st.floats(0.5, 1.5), st.sampled_from([10.0, 1e3, 1e4]))
def test_aggregate_is_conservative_and_tight(X, rho_max, r):
    b = np.abs(np.linalg.eigvals(X))
    ks = ks_value(b, r)
    top = np.log(np.maximum(b.max(), 1e-300))
    assert top - 1e-12 <= ks <= top + ks_overestimate(b.size, r) + 1e-12
    if ks <= np.log(rho_max):                 # the constraint holds ...
        assert np.all(b <= rho_max * (1 + 1e-12))   # ... so every modulus is bounded


def test_default_sharpness_keeps_the_overestimate_inside_a_quarter_margin():
    for rho in (0.9, 0.999, 0.99999):
        r = default_sharpness(rho, 12)
        assert ks_overestimate(12, r) == pytest.approx(0.25 * abs(np.log(rho)))


def test_aggregate_gradient_against_finite_differences():
    rng = np.random.default_rng(7)
    X = rng.normal(size=(6, 6))
    for r in (5.0, 200.0):
        G = aggregate_gradient(X, r)
        h = 1e-7
        for k in range(0, 36, 7):
            E = np.zeros(36)
            E[k] = h
            dX = E.reshape(6, 6, order="F")
            fd = (ks_value(np.abs(np.linalg.eigvals(X + dX)), r)
                  - ks_value(np.abs(np.linalg.eigvals(X - dX)), r)) / (2 * h)
            assert G[k] == pytest.approx(fd, rel=1e-5, abs=1e-8)


@pytest.fixture(scope="module")
def paper_model():
    problem = parse_problem(paper_design())
    return problem, model_for(problem)


def _symbols(model, speed):
    pv = model.parameters
    i = pv.index("speed_hz")
    p0 = pv.values.copy()
    p0[i] = speed
    p, f = ca.MX.sym("p", p0.size), ca.MX.sym("f")
    return p0, p, f, ca.vertcat(p[:i], f, p[i + 1:])


def test_monodromy_graphs_match_the_floquet_engine(paper_model):
    _, model = paper_model
    p0, p, f, pf = _symbols(model, 5.6)
    ref = floquet(model.system(p0), accuracy=1e-12, method="gauss16")
    Xg = np.array(ca.Function("X", [p, f], [monodromy_graph(model.coefficients, pf, f, 8,
                                                            "gauss16")])(p0, 5.6))
    mod = np.sort(np.abs(np.linalg.eigvals(Xg)))
    assert np.abs(mod - np.sort(np.abs(ref.multipliers))).max() < 1e-10
    # RK4 graph = the numpy RK4 kernel with the same steps (the same method, to round-off)
    Xr = np.array(ca.Function("X", [p, f], [monodromy_graph(model.coefficients, pf, f, 64,
                                                            "rk4")])(p0, 5.6))
    np.testing.assert_allclose(Xr, monodromy_rk4(model.system(p0), 64)[0], atol=1e-10)


def test_collocation_graph_matches_the_analysis_path(paper_model):
    _, model = paper_model
    p0, p, f, pf = _symbols(model, 5.5)
    q, _, frac, w = collocation_graph(model.coefficients, pf, f, 16, 4)
    qn = np.array(ca.Function("q", [p, f], [q])(p0, 5.5))
    ref = periodic_response(model.system(p0), "shooting", samples=512)
    # the shooting solution at the collocation points, by its Fourier series
    c = np.fft.rfft(ref.q, axis=1) / ref.q.shape[1]
    k = np.arange(c.shape[1])
    series = np.real(c[:, :1]) + 2 * np.real(
        c[:, 1:, None] * np.exp(2j * np.pi * k[1:, None] * frac[None, :])).sum(1)
    assert np.abs(qn - series).max() < 1e-6 * np.abs(series).max()
    assert w.sum() == pytest.approx(1.0)


def test_blended_modes_equal_a_decoupled_mode_and_bound_the_fraction_below():
    rng = np.random.default_rng(3)
    for scale in (0.0, 0.05, 0.5):
        A = np.diag([1.0, 2.0, 3.5, 5.0, 7.0, 9.0]) * 1e4
        B = rng.normal(size=(6, 6)) * scale * 1e4
        K = A + B @ B.T
        M = np.diag([100.0, 100, 100, 5, 8, 8])
        lam_d, e_d = identified_modes(K, M, range(6))
        lam_b, e_b = blended_modes(K, M, range(6))
        assert np.all(e_b <= e_d + 1e-12)                 # conservative decoupling
        if scale == 0.0:                                  # decoupled: the mode itself
            np.testing.assert_allclose(lam_b, lam_d, rtol=1e-12)


def test_blended_modes_jacobian_against_finite_differences():
    rng = np.random.default_rng(11)
    A, B = rng.normal(size=(6, 6)), rng.normal(size=(6, 6))
    K, M = A @ A.T + 6 * np.eye(6), B @ B.T + 6 * np.eye(6)
    dofs = [2, 3, 5]
    JLK, JLM, JEK, JEM = blended_modes_jacobian(K, M, dofs)
    h = 1e-6
    for a, b in ((0, 0), (1, 3), (4, 2)):
        E = np.zeros((6, 6))
        E[a, b] = E[b, a] = h
        sym = E.ravel(order="F")
        for mat, JL, JE in (("K", JLK, JEK), ("M", JLM, JEM)):
            Kp, Km = (K + E, K - E) if mat == "K" else (K, K)
            Mp, Mm = (M + E, M - E) if mat == "M" else (M, M)
            lp, ep = blended_modes(Kp, Mp, dofs)
            lm, em = blended_modes(Km, Mm, dofs)
            np.testing.assert_allclose(JL @ sym, (lp - lm) / 2, rtol=1e-5, atol=1e-9)
            np.testing.assert_allclose(JE @ sym, (ep - em) / 2, rtol=1e-4, atol=1e-9)


def _individual_mounts(data, damping_vars=False):
    sym = data["mounts"]["symmetric"]
    A2, A1, H = sym["half_length"], sym["half_width"], sym["height"]
    data["mounts"] = [{"position": [sx * A2, sy * A1, -H], "stiffness": dict(sym["stiffness"]),
                       "damping": dict(sym["damping"])} for sx in (1, -1) for sy in (1, -1)]
    return data


@pytest.mark.parametrize("candidates", [False, True])
def test_every_nlp_gradient_against_finite_differences(candidates):
    """With the frequency window on the blend and on every candidate mode
    (design/windows.py)."""
    data = _individual_mounts(paper_design())
    data["analysis"].update({
        "speeds_hz": [5.45, 5.6], "intervals": 6, "degree": 3,
        "design": [
            {"parameter": ["mounts[0].stiffness.z", "mounts[1].stiffness.z"],
             "lower": 5e5, "upper": 6e6, "start": 2.3e6},
            {"parameter": "mounts[2].stiffness.y", "lower": 5e5, "upper": 6e6, "start": 1.7e6},
            {"parameter": ["mounts[0].position.y", "mounts[1].position.y"], "factors": [1, -1],
             "lower": 0.5, "upper": 0.9, "start": 0.72},
            {"parameter": "mounts[3].damping.z", "lower": 100, "upper": 2e4, "start": 1500}],
        "load_cases": [{"name": "full load", "drive_torque_Nm": 2.0e4,
                        "acceleration_g": [0.3, 0.5, 0]}],
        "static_limits": [{"load_case": "full load", "max_deflection": {"z": 0.05, "y": 0.05}}],
        "ratios": [{"numerator": "mounts[2].stiffness.y", "denominator": "mounts[0].stiffness.z",
                    "min": 0.2, "max": 5}],
        "modes": [{"mode": "bounce", "min_hz": 1.0, "max_hz": 6.0, "min_energy_fraction": 0.5}],
        "natural_frequencies_hz": {"max": 9.0}})
    problem = parse_problem(data)
    assert problem.name == data["name"]       # tied parameters leave the problem's name alone
    model = model_for(problem)
    dp = replace(design_problem(problem.analysis), window_candidates=candidates)
    nlp = DesignNLP(model, dp)
    d0 = np.array([2.3e6, 1.7e6, 0.72, 1500.0])
    vals = nlp.dmap.values(d0)
    pv = model.parameters
    assert vals[pv.index("mounts[1].position.y")] == pytest.approx(-0.72)   # mirrored
    assert vals[pv.index("mounts[1].stiffness.z")] == pytest.approx(2.3e6)  # tied
    G, J = nlp.gradient(d0), nlp.jacobian(d0)
    # rows: 4 x 2 static, 1 ratio, 6 natural frequencies, the bounce window (on the
    # blend, or on each of the 6 modes) and its fraction
    assert J.shape[0] == 2 + len(nlp.bounds.labels)
    assert len(nlp.bounds.labels) == 4 * 2 + 1 + 6 + (6 if candidates else 1) + 1
    def central(fun, i, h):
        e = np.zeros_like(d0)
        e[i] = h
        return (np.asarray(fun(d0 + e)) - np.asarray(fun(d0 - e))) / (2 * h)

    for i in range(d0.size):
        # Richardson-extrapolated central differences (the objective is strongly curved
        # near the resonance: plain central differences converge like h^2 from 1e-2)
        h = 1e-5 * d0[i]
        fd_f, fd_g = ((4 * central(fun, i, h / 2) - central(fun, i, h)) / 3
                      for fun in (nlp.objective, nlp.constraints))
        assert G[i] == pytest.approx(fd_f, rel=1e-5)
        np.testing.assert_allclose(J[:, i], fd_g, rtol=2e-4, atol=1e-6 * np.abs(fd_g).max())


def test_static_limit_rows_equal_the_static_load_case(paper_model):
    """The NLP's deflections are those of response/static.py for the same load case."""
    from enginemount.models.averaged import mean_matrices
    from enginemount.response.static import LoadCase, static_equilibrium

    data = _individual_mounts(paper_design())
    data["analysis"].update({
        "speeds_hz": [5.5], "design": [{"parameter": "mounts[0].stiffness.z", "lower": 5e5,
                                        "upper": 6e6, "start": 2.0e6}],
        "load_cases": [{"name": "brake", "drive_torque_Nm": 1.0e4,
                        "acceleration_g": [-0.8, 0.2, 0]}],
        "static_limits": [{"load_case": "brake", "max_deflection": {"x": 1, "y": 1, "z": 1},
                           "mounts": [1, 3]}]})
    problem = parse_problem(data)
    model = model_for(problem)
    nlp = DesignNLP(model, design_problem(problem.analysis))
    g = nlp.static_values(nlp.dmap.to_x([2.0e6]))[0] * nlp.bounds.scale   # physical, m
    values = nlp.dmap.values(np.array([2.0e6]))
    values[model.parameters.index("speed_hz")] = 5.5
    Mbar, _ = mean_matrices(model, values)
    K = np.array(model.functions["K_mounts"](values), dtype=float)
    F = np.array(model.functions["F_static"](values), dtype=float).ravel()
    eq = static_equilibrium(LoadCase("brake", True, 1.0e4, (-0.8, 0.2, 0.0)), K, F, Mbar,
                            model.parameters.describe(values).mount_list())
    np.testing.assert_allclose(g, eq.deflection[[0, 2]].ravel(), rtol=1e-8, atol=1e-12)


def test_rk4_and_gauss_nlps_agree(paper_model):
    """Both monodromies of the NLP (RK4, the reference, and Gauss-Legendre, the default)
    give the same stability aggregate and gradient to their discretisation error; the
    objective does not depend on the integrator."""
    from dataclasses import replace

    problem, model = paper_model
    dp = replace(design_problem(problem.analysis), speeds_hz=(5.5, 5.65), intervals=6,
                 degree=3)
    d = np.array([2.3e6, 1.7e6, 1500.0, 900.0])
    gauss, rk4 = DesignNLP(model, dp), DesignNLP(model, replace(dp, integrator="rk4"))
    assert gauss.steps < rk4.steps / 10
    assert gauss.objective(d) == pytest.approx(rk4.objective(d), rel=1e-12)
    # the aggregate is scaled by the margin |log rho_max| = 1e-3: 1e-4 here is 1e-7 in j
    np.testing.assert_allclose(gauss.constraints(d), rk4.constraints(d), atol=1e-4)
    np.testing.assert_allclose(gauss.jacobian(d), rk4.jacobian(d), rtol=1e-3,
                               atol=1e-3 * np.abs(gauss.jacobian(d)).max())


def test_lti_graphs_equal_the_averaged_constant_system(paper_model):
    """The LTI (constant) monodromy is expm(A_bar T) of the revolution-averaged M, D, K,
    and its collocation response is the exact harmonic solution of that constant system
    under the true periodic forcing."""
    import scipy.linalg as sl

    _, model = paper_model
    f0 = 5.6
    p0, p, f, pf = _symbols(model, f0)
    sys_ = model.system(p0)
    c = sys_.evaluate(np.arange(24) / 24 * sys_.period)
    M, D, K = c.M.mean(0), c.D.mean(0), c.K.mean(0)
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    X = np.array(ca.Function("X", [p, f], [monodromy_graph(model.coefficients, pf, f, 12,
                                                           "gauss16", constant=True)])(p0, f0))
    np.testing.assert_allclose(X, sl.expm(A / f0), atol=1e-9 * np.abs(X).max())
    q, _, frac, _ = collocation_graph(model.coefficients, pf, f, 24, 4, constant=True)
    qn = np.array(ca.Function("q", [p, f], [q])(p0, f0))
    # exact: per harmonic k of the forcing, (K - (k w)^2 M + i k w D) Q_k = F_k
    ts = np.arange(256) / 256 / f0
    F = np.array([np.array(sys_.evaluate(np.array([t])).F).reshape(-1) for t in ts]).T
    Fk = np.fft.rfft(F, axis=1) / F.shape[1]
    w = 2 * np.pi * f0
    qex = np.zeros_like(qn)
    for k in range(Fk.shape[1] - 1):
        Qk = np.linalg.solve(K - (k * w) ** 2 * M + 1j * k * w * D, Fk[:, k])
        term = Qk[:, None] * np.exp(2j * np.pi * k * frac[None, :])
        qex += np.real(term) if k == 0 else 2 * np.real(term)
    assert np.abs(qn - qex).max() < 1e-6 * np.abs(qex).max()


def test_four_stroke_objective_covers_two_revolutions():
    """With engine.cycle: four_stroke the NLP's response and mean squares cover the two
    revolutions of the cycle (a half-order load): its objective equals the analysis
    path's by shooting over two revolutions, and the order objective picks the engine
    order from the two-revolution spectrum."""
    from dataclasses import replace

    from enginemount.design.verify import objective_value

    data = paper_design()
    data["engine"]["cycle"] = "four_stroke"
    data["loads"] = [{"type": "force", "amplitude": 2000.0, "order": 0.5,
                      "direction": [0, 0, 1], "point": [0.5, 0, 0]}]
    data["analysis"].update({"speeds_hz": [5.45, 5.6], "intervals": 24, "degree": 4})
    data["analysis"].pop("lti_presolve", None)
    problem = parse_problem(data)
    assert problem.revolutions == 2
    model = model_for(problem)
    dp = design_problem(problem.analysis, revolutions=problem.revolutions)
    d = np.array([2.3e6, 1.7e6, 1500.0, 900.0])
    got = {}
    for objective, orders in (("total_mean_square", ()), ("order_mean_square", (1,)),
                              ("order_mean_square", (0.5,)),
                              ("order_mean_square", (0.5, 1.5))):
        dpo = replace(dp, objective=objective, orders=orders)
        nlp = DesignNLP(model, dpo)
        ref = objective_value(model, nlp.dmap.values(d), dpo, method="shooting")
        got[orders] = nlp.objective(d)
        assert got[orders] == pytest.approx(ref, rel=1e-5)
    # half orders (four-stroke) are engine orders of their own: the half-order load's
    assert got[(0.5,)] > 0.01 * got[()] and got[(0.5, 1.5)] > got[(0.5,)]


@pytest.mark.parametrize("objective, orders", [("total_mean_square", ()),
                                               ("mount_rms_sum", ()),
                                               ("order_mean_square", (2, 4))])
def test_each_objective_equals_the_analysis_path(objective, orders):
    """The NLP's objective of each kind equals the analysis path's (forced_response by
    shooting: its mount forces, total force and moment) on four mounts that carry
    different forces: the sum over mounts and axes of each force's RMS, not of a
    root-sum-square over the mounts (the mount_rms_sum objective summed every mount's
    nodes against one row of weights until 2026-12-17, and came out at about half)."""

    from enginemount.design.verify import objective_value

    data = paper_design()
    sym = data["mounts"]["symmetric"]
    A2, A1, H = sym["half_length"], sym["half_width"], sym["height"]
    data["mounts"] = [{"position": [sx * A2, sy * A1, -H],
                       "stiffness": {"x": 2.0e6, "y": 1.6e6 + 3e5 * i, "z": 2.2e6 - 2e5 * i},
                       "damping": {"x": 1000.0, "y": 900.0, "z": 1200.0}}
                      for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1)))]
    data["analysis"].update({"speeds_hz": [5.45, 5.8], "intervals": 24, "degree": 4,
                             "design": [{"parameter": "mounts[0].stiffness.z",
                                         "lower": 5.0e5, "upper": 6.0e6, "start": 2.2e6}],
                             "objective": objective})
    data["analysis"].pop("lti_presolve", None)
    data["analysis"].pop("static_limits", None)
    if orders:
        data["analysis"]["orders"] = list(orders)
    problem = parse_problem(data)
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    nlp = DesignNLP(model, dp)
    d = np.array([2.9e6])
    ref = objective_value(model, nlp.dmap.values(d), dp, method="shooting")
    assert nlp.objective(d) == pytest.approx(ref, rel=1e-5)
