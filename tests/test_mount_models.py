"""Mount models of issue 16 (items 4, 5): the YAML keys and their errors, the
force-deflection curves, the static equilibrium on them by Newton, the operating point
and the time-domain stand-in of hysteretic mounts, each against a hand computation."""

import copy

import numpy as np
import pytest
import scipy.optimize

from enginemount import ProblemError
from enginemount.analyses.runner import run_problem
from enginemount.errors import ModelError
from enginemount.models.averaged import mean_matrices
from enginemount.models.averaged import natural_frequencies as rigid_body_frequencies
from enginemount.plant.curves import DynamicTable, MountCurve
from enginemount.plant.elastomer import ElastomerMount
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.response.static import LoadCase, static_equilibrium
from fixtures import K1, K2, NODES, bilinear, engine, mount_list

G = 9.81
MASS = 100.0 + 10.0 + 2 * 0.4          # frame, crank, two pistons, kg


def curved(**extra):
    return {"symmetric": {"half_length": 0.3, "half_width": 0.2, "height": 0.1,
                          "stiffness": {"x": 1e5, "y": 1.5e5},
                          "curve": {"z": {"deflection": NODES,
                                          "force": bilinear(np.array(NODES)).tolist()}},
                          **extra}}


# ------------------------------------------------------------------ curves and tables
def test_pchip_keeps_a_straight_branch_and_is_monotone():
    c = MountCurve(tuple(NODES), tuple(bilinear(np.array(NODES)).tolist()))
    u = np.linspace(-0.0012, -0.0007, 7)
    np.testing.assert_allclose(c(u), bilinear(u), rtol=1e-13)
    np.testing.assert_allclose(c.tangent(u), K2, rtol=1e-12)
    np.testing.assert_allclose(c.tangent(np.linspace(0.0, 0.001, 5)), K1, rtol=1e-12)
    fine = np.linspace(NODES[0], NODES[-1], 2001)
    assert (np.diff(c(fine)) > 0).all() and (c.tangent(fine) >= 0).all()
    # outside the table: straight on with the end slope
    assert float(c(0.002)) == pytest.approx(float(c(0.001)) + K1 * 0.001, rel=1e-12)


def test_dynamic_table_is_linear_in_frequency_flat_beyond_and_static_at_zero():
    table = DynamicTable((10.0, 50.0), (None, None, (2e5, 3e5)), ((0.1, 0.3), None, None))
    from enginemount.plant.elastomer import LossFactor3
    from enginemount.plant.engine import Damping3, Stiffness3, Vector3

    m = ElastomerMount(Vector3(0.0, 0.0, 0.0), Stiffness3(1e5, 1e5, 1.5e5), Damping3(0, 0, 0),
                       LossFactor3(0.0, 0.05, 0.0), table)
    f = np.array([0.0, 5.0, 30.0, -30.0, 80.0])
    k = m.complex_stiffness(f)
    # x: static k, loss from the table (flat below 10 Hz, 0.2 at 30 Hz); none at 0 Hz
    np.testing.assert_allclose(k[0], 1e5 * (1 + 1j * np.array([0, 0.1, 0.2, -0.2, 0.3])))
    # y: static k, the constant loss factor
    np.testing.assert_allclose(k[1], 1e5 * (1 + 1j * 0.05 * np.sign(f)))
    # z: the stiffness table (static at 0 Hz), no loss
    np.testing.assert_allclose(k[2], [1.5e5, 2e5, 2.5e5, 2.5e5, 3e5])
    assert m.hysteretic and not m.nonlinear


# ------------------------------------------------------------------ equilibrium, tangent
def test_gravity_equilibrium_and_tangent_on_a_bilinear_curve_match_a_hand_computation():
    problem = parse_problem(engine(curved()))
    model = model_for(problem)
    # by hand: four equal mounts carry the weight in heave, 4 f(u) = -m g
    u = scipy.optimize.brentq(lambda x: 4 * bilinear(x) + MASS * G, -0.003, 0.0, xtol=1e-15)
    assert -0.0012 < u < -0.0007                       # on the straight K2 segment
    q = model.operating_point["q"]
    assert q[2] == pytest.approx(u, rel=1e-9)
    np.testing.assert_allclose(q[[0, 1, 3, 4, 5]], 0.0, atol=1e-12)
    v = model.values()
    for i in range(4):
        assert v[model.parameters.index(f"mounts[{i}].stiffness.z")] == pytest.approx(K2,
                                                                                    rel=1e-12)
        assert v[model.parameters.index(f"mounts[{i}].stiffness.x")] == 1e5
    # the modes see the right branch: heave at sqrt(4 K2 / m)
    M, K = mean_matrices(model, v)
    f = rigid_body_frequencies(M, K)
    heave = np.sqrt(4 * K2 / MASS) / (2 * np.pi)
    assert np.min(np.abs(f - heave)) < 1e-9 * heave


def test_without_gravity_the_operating_point_is_rest_and_the_soft_branch():
    model = model_for(parse_problem(engine(curved(), gravity=0.0)))
    v = model.values()
    assert v[model.parameters.index("mounts[0].stiffness.z")] == pytest.approx(K1, rel=1e-12)


def test_operating_point_names_a_problem_level_load_case():
    cases = [{"name": "bump", "gravity": True, "acceleration_g": [0, 0, 0.3]}]
    model = model_for(parse_problem(engine(curved(), load_cases=cases,
                                           operating_point="bump")))
    # -m a with a = 0.3 g e3 (the vehicle accelerates up): the load is m (g + 0.3 g0) down
    W = MASS * (G + 0.3 * 9.80665)
    u = scipy.optimize.brentq(lambda x: 4 * bilinear(x) + W, -0.003, 0.0, xtol=1e-15)
    assert -0.0012 < u < -0.0007                       # the straight K2 segment
    assert model.operating_point["load_case"] == "bump"
    assert model.operating_point["q"][2] == pytest.approx(u, rel=1e-9)


def test_static_kind_solves_every_case_on_the_curves_with_newton():
    cases = [{"name": "gravity"}, {"name": "torque", "drive_torque_Nm": 30.0}]
    problem = parse_problem(engine(curved(), kind="static", load_cases=cases))
    result = run_problem(problem)
    eq = {e.case.name: e for e in result.equilibria}
    u = scipy.optimize.brentq(lambda x: 4 * bilinear(x) + MASS * G, -0.003, 0.0, xtol=1e-15)
    assert eq["gravity"].q[2] == pytest.approx(u, rel=1e-9)
    np.testing.assert_allclose(eq["gravity"].force[:, 2], bilinear(u), rtol=1e-9)
    # the torque case: the mounts' forces balance the load (sum T^T f = Q)
    e = eq["torque"]
    model = model_for(problem)
    els = model.parameters.describe(model.values()).mount_list()
    resid = sum(np.asarray(el.T(), float).T @ f for el, f in zip(els, e.force, strict=True))
    np.testing.assert_allclose(resid, e.load, atol=1e-9 * np.abs(e.load).max())
    for d, f in zip(e.deflection, e.force, strict=True):
        assert f[2] == pytest.approx(float(bilinear(d[2])), rel=1e-6, abs=1e-9)


def test_an_equilibrium_beyond_the_curve_table_is_a_model_error():
    short = curved()
    short["symmetric"]["curve"]["z"] = {"deflection": [-0.0002, 0.0, 0.001],
                                        "force": [-40.0, 0.0, 200.0]}
    with pytest.raises(ModelError, match=r"mounts\[0\] along z .* outside its curve's table"):
        model_for(parse_problem(engine(short)))


def test_linear_mounts_keep_the_linear_solve():
    from enginemount.plant.engine import Damping3, Mount, Stiffness3, Vector3

    m = Mount(Vector3(0, 0, -0.1), Stiffness3(1e5, 1e5, 2e5), Damping3(0, 0, 0))
    from enginemount.plant.mounts import mount_element

    Km = np.asarray(mount_element(m).K(), float) + np.diag([0, 0, 0, 1.0, 1.0, 1.0])
    eq = static_equilibrium(LoadCase("g"), Km, np.r_[0, 0, -50.0, 0, 0, 0], np.zeros((6, 6)),
                            [m])
    np.testing.assert_array_equal(eq.q, np.linalg.solve(Km, np.r_[0, 0, -50.0, 0, 0, 0]))


# ------------------------------------------------------------------ stand-in
def test_standin_damping_is_k_eta_over_the_mode_frequency_and_is_warned():
    mounts = {"symmetric": {"half_length": 0.3, "half_width": 0.2, "height": 0.1,
                            "stiffness": {"x": 1e5, "y": 1.5e5, "z": 2e5},
                            "damping": {"x": 10.0, "y": 10.0, "z": 10.0},
                            "loss_factor": {"z": 0.2}}}
    problem = parse_problem(engine(mounts, kind="multipliers") | {
        "analysis": {"kind": "multipliers", "speed_hz": 30.0}})
    model = model_for(problem)
    v = model.values()
    M, K = mean_matrices(model, v)
    f = rigid_body_frequencies(M, K)
    heave = np.sqrt(4 * 2e5 / MASS) / (2 * np.pi)
    assert np.min(np.abs(f - heave)) < 1e-9 * heave
    # z springs store all of the heave mode's strain energy: c = k eta / (2 pi f_heave)
    for m in model.operating_point["mounts"]:
        assert m["standin_hz"][2] == pytest.approx(heave, rel=1e-9)
        c = m["equivalent_damping_N_s_per_m"]
        assert c[2] == pytest.approx(2e5 * 0.2 / (2 * np.pi * heave), rel=1e-9)
        assert c[0] == c[1] == 0.0
    C = np.array(model.functions["C_mounts"](v))
    assert C[2, 2] == pytest.approx(4 * (10.0 + 2e5 * 0.2 / (2 * np.pi * heave)), rel=1e-9)
    # the stand-in follows the loss factor and the stiffness (a chart axis, the optimiser)
    v2 = model.values({"mounts[0].loss_factor.z": 0.4, "mounts[0].stiffness.z": 3e5})
    C2 = np.array(model.functions["C_mounts"](v2))
    assert C2[2, 2] - C[2, 2] == pytest.approx((3e5 * 0.4 - 2e5 * 0.2) / (2 * np.pi * heave),
                                               rel=1e-9)
    result = run_problem(problem)
    assert any("equivalent viscous dampers" in w for w in result.warnings)


# ------------------------------------------------------------------ input errors


CURVE = {"deflection": [-0.001, 0.0, 0.001], "force": [-200.0, 0.0, 200.0]}
ERRORS = [
    ({"curve": {"z": {"deflection": [-0.001, 0.002, 0.001], "force": [-1.0, 0.0, 1.0]}}},
     r"mounts\[0\]\.curve\.z\.deflection: the deflections must be strictly increasing"),
    ({"curve": {"z": {"deflection": [-0.001, 0.001], "force": [-1.0, 1.0]}}},
     r"mounts\[0\]\.curve\.z\.deflection: must contain the deflection 0"),
    ({"curve": {"z": {"deflection": [-0.001, 0.0, 0.001], "force": [-1.0, 0.5, 1.0]}}},
     r"mounts\[0\]\.curve\.z\.force: must be 0 at deflection 0"),
    ({"curve": {"z": {"deflection": [-0.001, 0.0, 0.001], "force": [1.0, 0.0, 2.0]}}},
     r"mounts\[0\]\.curve\.z\.force: the forces must be strictly increasing"),
    ({"curve": {"z": {"deflection": [-0.001, 0.0, 0.001], "force": [-1.0, 0.0]}}},
     r"mounts\[0\]\.curve\.z\.force: must have one force per deflection"),
    ({"curve": {"z": CURVE}}, r"mounts\[0\]\.curve\.z: give either curve\.z or stiffness\.z"),
    ({"loss_factor": {"z": -0.1}}, r"mounts\[0\]\.loss_factor\.z: must be >= 0"),
    ({"loss_factor": {"w": 0.1}}, r"mounts\[0\]\.loss_factor\.w: unknown key"),
    ({"dynamic": {"frequency_hz": [10, 5], "loss_factor": [0.1, 0.2]}},
     r"mounts\[0\]\.dynamic\.frequency_hz: the frequencies must be strictly increasing"),
    ({"dynamic": {"frequency_hz": [5, 10], "loss_factor": [0.1]}},
     r"mounts\[0\]\.dynamic\.loss_factor: must have one loss factor per frequency"),
    ({"dynamic": {"frequency_hz": [5, 10], "stiffness": {"z": [1e5, -1.0]}}},
     r"mounts\[0\]\.dynamic\.stiffness: z: every stiffness must be > 0"),
    ({"dynamic": {"frequency_hz": [5, 10]}}, r"mounts\[0\]\.dynamic: give a stiffness or"),
    ({"dynamic": {"frequency_hz": [5, 10], "loss_factor": [0.1, 0.2]},
      "loss_factor": {"x": 0.1}}, r"mounts\[0\]\.loss_factor\.x: the axis has a loss-factor"),
]


@pytest.mark.parametrize("extra, message", ERRORS)
def test_bad_mount_input_names_the_key(extra, message):
    mounts = mount_list()
    mounts[0] = mounts[0] | extra
    with pytest.raises(ProblemError, match=message):
        parse_problem(engine(mounts))


def test_a_missing_stiffness_axis_without_a_curve_names_the_key():
    mounts = mount_list()
    mounts[1]["stiffness"] = {"x": 1e5, "y": 1e5}
    with pytest.raises(ProblemError, match=r"mounts\[1\]\.stiffness\.z: missing required key"):
        parse_problem(engine(mounts))
    mounts[1]["curve"] = {"z": CURVE}
    parse_problem(engine(mounts))          # the curve gives z


@pytest.mark.parametrize("top, message", [
    ({"operating_point": "cruise"}, r"operating_point: unknown load case 'cruise'"),
    ({"load_cases": [{"name": "a"}, {"name": "a"}]}, r"load_cases\[1\]\.name: 'a' is given"),
    ({"load_cases": [{"name": "a", "drive_torque": 1}]}, r"load_cases\[0\]\.drive_torque: "
                                                         r"unknown key"),
    ({"operating_point": 3, "load_cases": [{"name": "a"}]}, r"operating_point: must be the"),
])
def test_bad_load_cases_and_operating_point_name_the_key(top, message):
    with pytest.raises(ProblemError, match=message):
        parse_problem(engine(mount_list()) | top)


def test_static_needs_load_cases_somewhere_and_hysteretic_mounts_refuse_collocation():
    with pytest.raises(ProblemError, match=r"analysis\.load_cases: missing required key"):
        parse_problem(engine(mount_list(), kind="static"))
    mounts = mount_list(loss_factor={"z": 0.1})
    data = engine(mounts)
    data["analysis"] = {"kind": "response", "speed_hz": 30.0, "method": "collocation"}
    with pytest.raises(ProblemError, match=r"analysis\.method: collocation cannot represent "
                                           r"the hysteretic mount mounts\[0\]"):
        parse_problem(data)
    del data["analysis"]["method"]
    assert parse_problem(copy.deepcopy(data)).analysis.method == "harmonic_balance"


def test_units_work_for_the_new_keys():
    mounts = mount_list()
    mounts[0]["stiffness"] = {"x": "100 N/mm", "y": 1e5}
    mounts[0]["curve"] = {"z": {"deflection": ["-1 mm", 0, "1 mm"],
                                "force": ["-0.2 kN", 0, 200]}}
    mounts[0]["dynamic"] = {"frequency_hz": ["300 rpm", 10], "stiffness": {"x": ["1e5 N/m",
                                                                              "120 N/mm"]}}
    p = parse_problem(engine(mounts))
    m = p.plant.mounts[0]
    assert m.curves[2].deflection == (-0.001, 0.0, 0.001) and m.curves[2].force[0] == -200.0
    assert m.dynamic.frequency_hz == (5.0, 10.0) and m.dynamic.stiffness[0] == (1e5, 1.2e5)
    with pytest.raises(ProblemError, match=r"mounts\[0\]\.curve\.z\.deflection\[0\]: expected "
                                           r"a length"):
        mounts[0]["curve"]["z"]["deflection"][0] = "1 N"
        parse_problem(engine(mounts))


@pytest.mark.parametrize("mounts, parameter, message", [
    ("list", "mounts[0].stiffness.z", r"mounts\[0\]\.curve\.z sets this stiffness"),
    ("symmetric", "mounts[0].loss_factor.z", "list the mounts"),
    ("table", "mounts[1].stiffness.y", r"mounts\[1\]\.dynamic\.stiffness sets this axis"),
    ("table on z", "mounts[1].stiffness.z", r"mounts\[1\]\.dynamic\.stiffness sets this"),
    ("loss table", "mounts[1].loss_factor.z",
     r"mounts\[1\]\.dynamic\.loss_factor sets this axis's loss_factor .*loss_factor\.z is "
     r"not used"),
])
def test_optimiser_refuses_mount_parameters_it_cannot_write_back(mounts, parameter, message):
    """Also a stiffness that a dynamic table (one list for every axis, or the axis's own)
    overrides at every vibration frequency: the forced response would not see it."""
    if mounts.startswith("table"):
        m = mount_list()
        tables = [1e5, 1.2e5] if mounts == "table" else {"z": [1e5, 1.2e5]}
        m[1]["dynamic"] = {"frequency_hz": [5.0, 10.0], "stiffness": tables}
    elif mounts == "loss table":
        m = mount_list()
        m[1]["dynamic"] = {"frequency_hz": [5.0, 10.0], "loss_factor": {"z": [0.1, 0.2]}}
    elif mounts == "list":
        m = mount_list(loss_factor={"z": 0.1})
        m[0]["stiffness"] = {"x": 1e5, "y": 1e5}
        m[0]["curve"] = {"z": CURVE}
    else:
        m = curved(loss_factor={"z": 0.1})
    data = engine(m)
    data["analysis"] = {"kind": "optimize", "speeds_hz": [30.0],
                        "design": [{"parameter": parameter, "lower": 0.0, "upper": 1e6,
                                    "start": 1.0}]}
    with pytest.raises(ProblemError, match=r"analysis\.design\[0\]\.parameter: .*" + message):
        parse_problem(data)


def test_harmonics_belong_to_harmonic_balance():
    data = engine(mount_list())
    data["analysis"] = {"kind": "response", "speed_hz": 30.0, "harmonics": 16}
    with pytest.raises(ProblemError, match=r"analysis\.harmonics: is the truncation of method: "
                                           r"harmonic_balance, not of collocation"):
        parse_problem(data)
    data["analysis"]["method"] = "harmonic_balance"
    assert parse_problem(data).analysis.harmonics == 16


def test_cli_bad_curve_is_exit_2_one_line_and_nothing_written(tmp_path, capsys):
    import yaml

    from enginemount.cli import main

    mounts = mount_list()
    mounts[2]["stiffness"] = {"x": 1e5, "y": 1e5}
    mounts[2]["curve"] = {"z": {"deflection": [-0.001, 0.0, 0.001], "force": [-1.0, 0.0, -2.0]}}
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(engine(mounts)))
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert not out.exists() and len(lines) == 1
    assert "mounts[2].curve.z.force: the forces must be strictly increasing" in lines[0]


def test_load_cases_need_an_engine():
    with pytest.raises(ProblemError, match=r"load_cases: static load cases need an engine"):
        parse_problem({"name": "s", "sdof": {}, "analysis": {"kind": "multipliers"},
                       "load_cases": [{"name": "a"}]})


def test_an_axis_without_a_dynamic_table_stays_a_design_variable():
    m = mount_list()
    m[1]["dynamic"] = {"frequency_hz": [5.0, 10.0], "stiffness": {"z": [1e5, 1.2e5]}}
    data = engine(m)
    data["analysis"] = {"kind": "optimize", "speeds_hz": [30.0],
                        "design": [{"parameter": "mounts[1].stiffness.y", "lower": 1e4,
                                    "upper": 1e6, "start": 1e5}]}
    assert parse_problem(data).analysis.design[0].parameter == "mounts[1].stiffness.y"


def test_a_symmetric_block_with_elastomer_keys_names_its_four_mounts():
    """Such a block is expanded into mounts[0..3]; its own names are unknown, and the
    message says which mount is where."""
    data = engine(curved(loss_factor={"z": 0.1}))
    data["analysis"] = {"kind": "optimize", "speeds_hz": [30.0],
                        "design": [{"parameter": "mounts.symmetric.half_length",
                                    "lower": 0.2, "upper": 0.4, "start": 0.3}]}
    from enginemount.analyses.runner import check_problem

    with pytest.raises(ProblemError, match=r"unknown parameter 'mounts.symmetric.half_length': "
                                           r".*four mounts, mounts\[0\] to mounts\[3\] "
                                           r"\(\+x\+y, \+x-y, -x\+y, -x-y\)"):
        check_problem(parse_problem(data))
    # listed mounts get no such hint (there is no symmetric block)
    listed = engine(mount_list())
    listed["analysis"] = dict(data["analysis"], design=[{
        "parameter": "mounts.symmetric.damping.z", "lower": 1.0, "upper": 2.0, "start": 1.5}])
    with pytest.raises(ProblemError) as err:
        check_problem(parse_problem(listed))
    assert "unknown parameter" in str(err.value) and "four mounts" not in str(err.value)
    m = model_for(parse_problem(dict(data, analysis={"kind": "modes"})))
    values = m.values()
    signs = [(np.sign(values[m.parameters.index(f"mounts[{i}].position.x")]),
              np.sign(values[m.parameters.index(f"mounts[{i}].position.y")])) for i in range(4)]
    assert signs == [(1, 1), (1, -1), (-1, 1), (-1, -1)]
