"""Gas forces: periodic interpolation of the pressure table against numpy, the mean
(indicated) torque against a direct quadrature of the closed integral of p dV, the sign
of the frame's torque, a response against the exact harmonic solution, the static
load cases' drive torque (none unless asked for, ``mean_gas``), and bad inputs (exit 2
naming the key)."""

import contextlib
import copy
import io
import json
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import yaml

from enginemount.cli import main
from enginemount.errors import ProblemError
from enginemount.models.gas import mean_gas_torque, pressure_expr
from enginemount.plant.engine import GasPressure
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.response.forced import constant_system, forced_response
from enginemount.response.static import LoadCase, static_load
from fixtures import inline4

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
TDC_1342 = [90.0, 630.0, 270.0, 450.0]     # firing order 1-3-4-2 of inline4-study


def pressure_table(n=73, peak=50e5, at=15.0, width=30.0, base=1e4):
    """A smooth-looking combustion peak after firing TDC, periodic over 720 deg."""
    a = np.linspace(0.0, 720.0, n)
    wrapped = (a - at + 360.0) % 720.0 - 360.0
    return a.tolist(), (base + peak * np.exp(-(wrapped / width) ** 2)).tolist()


def inline4_gas(cycle="four_stroke", kind=None, **gas):
    data = inline4()
    data["engine"]["cycle"] = cycle
    a, p = pressure_table()
    data["engine"]["gas"] = {"bore": "86 mm", "pressure": {"crank_angle_deg": a,
                                                           "pressure_Pa": p}} | gas
    for c, tdc in zip(data["engine"]["cylinders"], TDC_1342, strict=True):
        c["firing_tdc_deg"] = tdc
    data["analysis"] = kind or {"kind": "response", "speed_hz": 20.0, "orders": 4}
    return data


def exact_x(cyl, gamma):
    """Slider-crank piston distance from the crank axis, written here independently."""
    th = gamma + np.radians(cyl.phase_deg + cyl.bank_deg)
    lr, l2 = cyl.crank_radius, cyl.conrod_length
    return lr * np.sin(th) + np.sqrt(l2**2 - (lr * np.cos(th)) ** 2)


def closed_integral_p_dV(cyl, samples=400_000):
    """The closed integral of p dV over the cycle: a Stieltjes sum of p (numpy's periodic
    interpolation) against the differences of the exact volume above the piston,
    V = V_c + A (x_TDC - x) (it grows as the piston nears the crank axis; V_c cancels)."""
    gas = cyl.gas
    theta = np.linspace(0.0, gas.period_deg, samples + 1)
    a, p = np.asarray(gas.crank_angle_deg), np.asarray(gas.pressure_Pa)
    pr = np.interp(theta, a, p, period=gas.period_deg)
    V = -np.pi * gas.bore**2 / 4 * exact_x(cyl, np.radians(theta + cyl.firing_tdc_deg))
    return float(np.sum(0.5 * (pr[1:] + pr[:-1]) * np.diff(V)))


def gas_only_force(problem, t):
    """The model's F with gas minus the same model's F without: the gas part, (6, m)."""
    with_gas = model_for(problem)
    bare = copy.deepcopy(problem.source)
    bare["engine"].pop("gas", None)
    for c in bare["engine"]["cylinders"]:
        c.pop("gas", None)
    without = model_for(parse_problem(bare))
    v = with_gas.values()
    return (np.array(with_gas.functions["F"].map(len(t))(t, v))
            - np.array(without.functions["F"].map(len(t))(t, without.values())))


@pytest.mark.parametrize("angles, pressures, period", [
    ([0.0, 30.0, 200.0, 720.0], [3e5, 6e6, 1e5, 3e5], 720.0),     # both ends given
    ([10.0, 30.0, 200.0, 700.0], [3e5, 6e6, 1e5, 2e4], 720.0),    # wrap-around segment
    ([5.0, 90.0, 350.0], [2e6, 0.0, -4e4], 360.0),                # two-stroke, negative p
    ([100.0, 400.0], [1e6, 2e6], 720.0),                         # two points
])
def test_periodic_interpolation_matches_numpy(angles, pressures, period):
    gas = GasPressure(0.08, tuple(angles), tuple(pressures), period)
    th = ca.SX.sym("th")
    f = ca.Function("p", [th], [pressure_expr(th, gas)])
    rng = np.random.default_rng(1)
    theta = np.r_[rng.uniform(-2 * period, 3 * period, 2000), angles, np.array(angles) + period,
                  np.array(angles) - 3 * period, 0.0, period, -1e-13, period * (1 - 1e-16)]
    got = np.array(f.map(theta.size)(theta)).ravel()
    a, p = np.array(angles), np.array(pressures)
    if a[0] == 0 and a[-1] == period:       # numpy's period= wants each point once
        a, p = a[:-1], p[:-1]
    want = np.interp(theta, a, p, period=period)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-6)


@pytest.mark.parametrize("cycle", ["four_stroke", "two_stroke"])
def test_mean_torque_is_the_closed_integral_of_p_dV_over_the_cycle(cycle):
    data = inline4_gas(cycle)
    if cycle == "two_stroke":      # a 360-deg table, one TDC per revolution
        a, p = pressure_table(n=37)
        data["engine"]["gas"]["pressure"] = {"crank_angle_deg": (np.array(a) / 2).tolist(),
                                             "pressure_Pa": p}
        for c in data["engine"]["cylinders"]:
            c["firing_tdc_deg"] = c["firing_tdc_deg"] % 360
    # one cylinder with its own table and a bank angle: the consistent model allows it
    data["engine"]["cylinders"][2]["bank_deg"] = 20.0
    data["engine"]["cylinders"][2]["firing_tdc_deg"] = 250.0
    data["engine"]["cylinders"][2]["gas"] = {"bore": 0.09, "pressure": {
        "crank_angle_deg": [0.0, 20.0, 180.0, 300.0], "pressure_Pa": [2e6, 4e6, 3e5, -5e4]}}
    problem = parse_problem(data)
    plant = problem.plant
    T = mean_gas_torque(plant)
    cycle_rad = 4 * np.pi if cycle == "four_stroke" else 2 * np.pi
    reference = sum(closed_integral_p_dV(c) for c in plant.engine.cylinders) / cycle_rad
    assert T > 0
    assert T == pytest.approx(reference, rel=1e-7)
    # the model's forcing: its mean roll torque is the reaction -T
    period = problem.revolutions / plant.speed_hz
    t = np.linspace(0.0, period, 20_001)
    Fg = gas_only_force(problem, t)
    mean = np.sum(0.5 * (Fg[3, 1:] + Fg[3, :-1])) / (t.size - 1)
    assert mean == pytest.approx(-T, rel=1e-5)
    assert np.abs(Fg[[0, 1, 2, 4, 5]]).max() < 1e-9 * np.abs(Fg[3]).max()


def test_constant_pressure_in_the_power_stroke_rolls_the_frame_negatively():
    """T = -p A dx/dgamma on the crank: positive in the power stroke (x falls); the frame
    receives -T about e1, as the static drive torque does."""
    data = inline4_gas()
    data["engine"]["cylinders"] = data["engine"]["cylinders"][:1]
    data["engine"]["cylinders"][0]["offset"] = 0.0
    P0 = 20e5
    data["engine"]["gas"]["pressure"] = {"crank_angle_deg": [0.0, 180.0, 181.0, 719.0],
                                         "pressure_Pa": [P0, P0, 0.0, 0.0]}
    problem = parse_problem(data)
    cyl = problem.plant.engine.cylinders[0]
    omega = 2 * np.pi * problem.plant.speed_hz
    theta = np.linspace(5.0, 175.0, 50)          # deg after firing TDC (gamma = 90 deg)
    Fg = gas_only_force(problem, np.radians(theta + 90.0) / omega)
    assert (Fg[3] < 0).all()
    # and it is p A dx/dgamma, with dx/dgamma by central differences of the exact x
    g = np.radians(theta + 90.0)
    h = 1e-6
    dx = (exact_x(cyl, g + h) - exact_x(cyl, g - h)) / (2 * h)
    np.testing.assert_allclose(Fg[3], P0 * np.pi * 0.086**2 / 4 * dx, rtol=1e-6)
    T = mean_gas_torque(problem.plant)
    work = P0 * np.pi * 0.086**2 / 4 * 2 * cyl.crank_radius       # p A stroke
    assert T > 0 and T == pytest.approx(work / (4 * np.pi), rel=2e-3)
    Q = static_load(LoadCase("drive", gravity=False, drive_torque_Nm=T), np.zeros(6),
                    np.eye(6))
    assert np.sign(Q[3]) == np.sign(Fg[3].mean()) == -1


def test_gas_response_matches_the_exact_harmonic_solution():
    """Constant coefficients (time-averaged M, D, K): the response to the gas torque alone
    (the response with gas minus the one without; the equations are linear) is, order by
    order, X = (K - W^2 M + i W D)^-1 F_k, with F_k from an FFT of the torque evaluated
    here with numpy's interpolation and the exact x."""
    problem = parse_problem(inline4_gas())
    bare = copy.deepcopy(problem.source)
    bare["engine"].pop("gas")
    model, model0 = model_for(problem), model_for(parse_problem(bare))
    v = model.values({"speed_hz": 20.0})
    opts = {"revolutions": 2, "intervals": 144, "degree": 5, "samples": 288}
    s = constant_system(model.system(v))
    r = forced_response(model, v, system=s, **opts)
    v0 = model0.values({"speed_hz": 20.0})
    r0 = forced_response(model0, v0, system=constant_system(model0.system(v0)), **opts)
    q = r.response.q - r0.response.q
    c = s.evaluate([0.0])
    M, D, K = c.M[0], c.D[0], c.K[0]
    # the gas torque over one cycle, independently
    n = 2**16
    gamma = np.arange(n) * (4 * np.pi / n)
    torque = np.zeros(n)
    for cyl in problem.plant.engine.cylinders:
        gas = cyl.gas
        theta = np.degrees(gamma) - cyl.firing_tdc_deg
        p = np.interp(theta, gas.crank_angle_deg, gas.pressure_Pa, period=720.0)
        dx = np.gradient(exact_x(cyl, gamma), gamma, edge_order=2)
        torque += p * np.pi * gas.bore**2 / 4 * dx
    Fk = np.fft.rfft(torque) / n
    Q = np.fft.rfft(q, axis=-1) / q.shape[-1]
    omega = 2 * np.pi * 20.0
    worst = 0.0
    for k in range(0, 13):               # orders 0 to 6 in half orders
        W = 0.5 * k * omega
        F = np.zeros(6, complex)
        F[3] = Fk[k]
        X = np.linalg.solve(K - W**2 * M + 1j * W * D, F)
        worst = max(worst, np.abs(Q[:, k] - X).max())
    scale = np.abs(q).max()
    assert worst < 1e-6 * scale        # measured 1.2e-8


def test_a_static_load_case_holds_what_it_names(tmp_path):
    """A load case without a drive torque holds none, gas or not (until issue 23 it took
    the mean gas torque); ``drive_torque_Nm: mean_gas`` asks for it; a value is kept."""
    data = inline4_gas(kind={"kind": "static", "load_cases": [
        {"name": "gravity"}, {"name": "drive", "drive_torque_Nm": "mean_gas"},
        {"name": "given", "drive_torque_Nm": "50 N m"}]})
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    T = mean_gas_torque(parse_problem(data).plant)
    assert s["mean_gas_torque_Nm"] == pytest.approx(T, rel=1e-12)
    gravity, drive, given = s["load_cases"]
    assert gravity["drive_torque_Nm"] == 0.0
    assert drive["drive_torque_Nm"] == pytest.approx(T, rel=1e-12)
    assert given["drive_torque_Nm"] == 50.0
    # gravity alone: K_mounts q = F_static; each torque adds K_mounts dq = -T e4
    model = model_for(parse_problem(data))
    K = np.array(model.functions["K_mounts"](model.values()))
    F_s = np.array(model.functions["F_static"](model.values())).ravel()
    np.testing.assert_allclose(gravity["q"], np.linalg.solve(K, F_s), rtol=1e-9, atol=1e-15)
    for case, torque in ((drive, T), (given, 50.0)):
        dq = np.linalg.solve(K, -np.eye(6)[3] * torque)
        np.testing.assert_allclose(np.array(case["q"]) - np.array(gravity["q"]), dq,
                                   rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("where", ["load_cases", "analysis"])
def test_mean_gas_needs_gas_forces(where):
    """``mean_gas`` on an engine without gas is exit 2 naming the key."""
    case = {"name": "drive", "drive_torque_Nm": "mean_gas"}
    data = inline4_gas(kind={"kind": "static", "load_cases": [case]})
    data["engine"].pop("gas")
    if where == "load_cases":
        data["load_cases"], data["analysis"] = [case], {"kind": "static"}
    with pytest.raises(ProblemError, match=r"load_cases\[0\]\.drive_torque_Nm: mean_gas is "
                                           r"the mean torque of the gas forces, and the "
                                           r"engine has none"):
        parse_problem(data)
    with pytest.raises(ProblemError, match=r"drive_torque_Nm: must be a number, or 'VALUE "
                                           r"UNIT' such as '150 N m'; cannot read 'mean' "
                                           r"\(or mean_gas: the mean gas torque\)"):
        parse_problem(inline4_gas(kind={"kind": "static", "load_cases": [
            {"name": "drive", "drive_torque_Nm": "mean"}]}))


def test_response_and_compare_report_the_mean_torque(tmp_path):
    for kind in ({"kind": "response", "speed_hz": 20.0, "orders": 2, "intervals": 32},
                 {"kind": "compare", "speed_hz": 20.0, "orders": 2, "intervals": 32}):
        data = inline4_gas(kind=kind)
        f = tmp_path / f"{kind['kind']}.yaml"
        f.write_text(yaml.safe_dump(data))
        out = tmp_path / kind["kind"]
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert main(["run", str(f), "--out", str(out)]) == 0
        s = json.loads((out / "summary.json").read_text())
        T = mean_gas_torque(parse_problem(data).plant)
        assert s["mean_gas_torque_Nm"] == pytest.approx(T, rel=1e-12)
        assert f"mean gas (indicated) torque on the crank {T:.6g} N m" in buf.getvalue()


def _set(path, value):
    def edit(d):
        node = d
        for p in path[:-1]:
            node = node[p]
        if value is _DROP:
            del node[path[-1]]
        else:
            node[path[-1]] = value
        return d
    return edit


_DROP = object()
G = ("engine", "gas")
P = (*G, "pressure")
C0 = ("engine", "cylinders", 0)

BAD = [
    (_set((*P, "pressure_Pa"), [1e5] * 72), r"engine\.gas\.pressure\.pressure_Pa: must have one "
                                            r"entry per crank angle \(73\)"),
    (_set((*P, "crank_angle_deg"), [0.0, 10.0, 10.0] + list(np.linspace(20, 720, 70))),
     r"engine\.gas\.pressure\.crank_angle_deg\[2\]: must be > the previous angle"),
    (_set((*P, "crank_angle_deg"), list(np.linspace(0, 730, 73))),
     r"crank_angle_deg\[72\]: must lie in \[0, 720\] deg"),
    (_set((*P, "crank_angle_deg"), list(np.linspace(-10, 720, 73))),
     r"crank_angle_deg\[0\]: must lie in \[0, 720\]"),
    (_set((*P, "pressure_Pa"), [-2e5] + [1e5] * 72), r"pressure_Pa\[0\]: must be >= -100000 Pa"),
    (_set((*P, "pressure_Pa"), [2e5] + [1e5] * 72), r"pressure_Pa\[72\]: must equal "
                                                    r"pressure_Pa\[0\]"),
    (_set((*P, "pressure_Pa"), [float("nan")] * 73), r"pressure_Pa\[0\]: must be finite"),
    (_set((*P, "pressure_Pa"), "5 bar"), r"pressure_Pa: must be a list"),
    (_set((*P, "pressure_Pa"), ["5 kg"] * 73), r"pressure_Pa\[0\]: expected a pressure"),
    (_set((*P, "crank_angle_deg"), [0.0]), r"crank_angle_deg: must have at least 2 entries"),
    (_set((*P, "crank_angle_deg"), _DROP), r"engine\.gas\.pressure\.crank_angle_deg: missing"),
    (_set((*G, "bore"), 0.0), r"engine\.gas\.bore: must be > 0"),
    (_set((*G, "bore"), "86 bar"), r"engine\.gas\.bore: expected a length"),
    (_set((*G, "stroke"), 0.1), r"engine\.gas\.stroke: unknown key"),
    (_set((*C0, "firing_tdc_deg"), 100.0), r"engine\.cylinders\[0\]\.firing_tdc_deg: must be a "
                                           r"TDC of this cylinder, 90 or 450 deg"),
    (_set((*C0, "firing_tdc_deg"), 270.0), r"cylinders\[0\]\.firing_tdc_deg: must be a TDC"),
    (_set((*C0, "firing_tdc_deg"), _DROP), r"engine\.cylinders\[0\]\.firing_tdc_deg: missing "
                                           r"required key .*90 or 450 deg"),
    (_set((*C0, "firing_tdc_deg"), "1 m"), r"cylinders\[0\]\.firing_tdc_deg: expected an? angle"),
    (_set((*C0, "gas"), {"bore": 0.08, "pressure": {"crank_angle_deg": [0, 10],
                                                    "pressure_Pa": [1, 2, 3]}}),
     r"engine\.cylinders\[0\]\.gas\.pressure\.pressure_Pa: must have one entry per crank "
     r"angle \(2\)"),
    (_set((*C0, "gas"), {"bore": -1.0, "pressure": {"crank_angle_deg": [0, 10],
                                                    "pressure_Pa": [1, 2]}}),
     r"engine\.cylinders\[0\]\.gas\.bore: must be > 0"),
]


@pytest.mark.parametrize("edit, message", BAD)
def test_bad_gas_inputs_name_the_key(edit, message):
    with pytest.raises(ProblemError, match=message):
        parse_problem(edit(inline4_gas()))


def test_two_stroke_gas_table_covers_360_deg_and_defaults_the_tdc():
    data = inline4_gas("two_stroke")
    with pytest.raises(ProblemError, match=r"crank_angle_deg\[37\]: must lie in \[0, 360\] deg"):
        parse_problem(data)
    a, p = pressure_table(n=37)
    data["engine"]["gas"]["pressure"] = {"crank_angle_deg": (np.array(a) / 2).tolist(),
                                         "pressure_Pa": p}
    for c in data["engine"]["cylinders"]:
        del c["firing_tdc_deg"]
    cyls = parse_problem(data).plant.engine.cylinders
    assert [c.firing_tdc_deg for c in cyls] == [90.0, 270.0, 270.0, 90.0]
    assert all(c.gas.period_deg == 360.0 for c in cyls)


def test_a_bad_gas_input_is_exit_2_with_one_line_and_nothing_written(tmp_path):
    data = inline4_gas()
    data["engine"]["cylinders"][1]["firing_tdc_deg"] = 631.0
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data))
    out = tmp_path / "o"
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        assert main(["run", str(f), "--out", str(out)]) == 2
    lines = [x for x in err.getvalue().splitlines() if x.strip()]
    assert len(lines) == 1 and "engine.cylinders[1].firing_tdc_deg" in lines[0]
    assert not out.exists()


def test_both_formulations_receive_the_same_gas_forcing():
    """The gas force is assembled once (models/base.py) from the same x(gamma)."""
    data = inline4_gas()
    for c in data["engine"]["cylinders"]:
        c["conrod_mass"] = 0.0
    t = np.linspace(0.0, 0.1, 97)
    consistent = gas_only_force(parse_problem(data), t)
    data["formulation"] = "paper"
    paper = gas_only_force(parse_problem(data), t)
    np.testing.assert_allclose(paper, consistent, rtol=1e-12, atol=1e-9)
    assert np.abs(paper[3]).max() > 100.0


def test_a_parameter_override_must_keep_the_firing_tdc_a_tdc():
    """Sweeps and charts change parameters by name and re-check the plant: moving a gassed
    cylinder's phase away from its firing TDC is refused naming the key."""
    from dataclasses import replace

    from enginemount.plant.checks import check_plant

    plant = parse_problem(inline4_gas()).plant
    check_plant(plant)
    cyls = list(plant.engine.cylinders)
    cyls[1] = replace(cyls[1], phase_deg=170.0)
    moved = replace(plant, engine=replace(plant.engine, cylinders=tuple(cyls)))
    with pytest.raises(ProblemError, match=r"series\[0\]: engine\.cylinders\[1\]\.phase_deg: "
                                           r"must keep the firing TDC \(630 deg\) a TDC"):
        check_plant(moved, prefix="series[0]")


def test_a_changed_bore_is_written_back_as_the_cylinder_s_own_table():
    from enginemount.problem.dump import set_parameter

    data = inline4_gas()
    set_parameter(data, "engine.cylinders[1].gas.bore", 0.09)
    # in the unit of the table it was copied from (issue 24: optimized.yaml in the
    # user's units)
    assert data["engine"]["cylinders"][1]["gas"]["bore"] == "90 mm"
    assert data["engine"]["gas"]["bore"] == "86 mm"
    cyls = parse_problem(data).plant.engine.cylinders
    assert [c.gas.bore for c in cyls] == pytest.approx([0.086, 0.09, 0.086, 0.086])
    assert cyls[1].gas.pressure_Pa == cyls[0].gas.pressure_Pa


def test_gas_leaves_the_homogeneous_problem_unchanged():
    problem = parse_problem(inline4_gas())
    bare = copy.deepcopy(problem.source)
    bare["engine"].pop("gas")
    with_gas, without = model_for(problem), model_for(parse_problem(bare))
    t = np.linspace(0.0, 0.05, 7)
    for name in ("M", "D", "K"):
        a = np.array(with_gas.functions[name].map(t.size)(t, with_gas.values()))
        b = np.array(without.functions[name].map(t.size)(t, without.values()))
        np.testing.assert_array_equal(a, b)


ODD = [None, True, "text", "60 bar", "1 m", [], [[]], {}, 0, -1.0, 1e300, -1e300,
       float("nan"), float("inf"), [1.0], [0.0, 0.0], [720.0, 0.0], "nan"]
GAS_PATHS = [(*P, "crank_angle_deg"), (*P, "pressure_Pa"), (*G, "bore"), P, G,
             (*C0, "firing_tdc_deg"), (*C0, "gas"), ("engine", "cylinders", 3, "firing_tdc_deg"),
             ("engine", "cycle"), (*P, "crank_angle_deg", 5), (*P, "pressure_Pa", 0)]


@pytest.mark.parametrize("path", GAS_PATHS, ids=lambda p: ".".join(map(str, p)))
def test_odd_values_at_the_gas_keys_are_exit_0_or_2_never_a_traceback(tmp_path, path):
    for k, value in enumerate(ODD):
        data = _set(path, value)(inline4_gas())
        f = tmp_path / f"p{k}.yaml"
        f.write_text(yaml.safe_dump(data))
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(["check", str(f)])
        assert code in (0, 2), (value, err.getvalue())
        if code == 2:
            lines = [x for x in err.getvalue().splitlines() if x.strip()]
            assert len(lines) == 1 and ".".join(map(str, path[:2])) in lines[0].replace(
                "[", ".").replace("]", ""), (value, lines)
