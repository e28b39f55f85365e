"""``kind: balance``: free forces and moments on rigid supports by order, against closed
forms written here (the textbook harmonic method: each cylinder's reciprocating mass
pushes its supports with ``m r w^2 (cos theta + A2 cos 2 theta + ...)`` along its axis,
each rotating mass with ``m r w^2`` along its radius; moments ``(D + x_i e1) x F_i``),
not taken from the model's kinetic energy:

- an inline-4's second-order vertical force, ``4 m r w^2 A2(lambda)``;
- a boxer-4's second-order yaw couple, ``2 s m r w^2 A2``, its forces and first-order
  couple zero;
- a 60 degree V6's first- and second-order forces and couples, shared and split pins;
- the zeros of an inline-6 (forces and couples below order 6, inertia torque below 3);
- counterweights by balance ratio or mass and radius, a two-plane (couple) unbalance,
  and the gas forces giving no net force.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import enginemount
from enginemount.errors import ProblemError
from enginemount.preparation.free_forces import ROUND_OFF, free_forces, gross_scales
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem

F_HZ = 50.0
W = 2 * np.pi * F_HZ
R, L2 = 0.043, 0.145
LAM = R / L2

MOUNTS = [{"position": [x, y, -0.1], "stiffness": {"x": 1e5, "y": 1e5, "z": 2e5}}
          for x in (0.3, -0.3) for y in (0.2, -0.2)]


def engine(cylinders, rotors=(), axis_offset=(0.0, 0.02, -0.09), unbalance_radius=0.0,
           **analysis):
    """A plausible engine (every inertia physical, the crank axisymmetric) with the
    given cylinders and ``kind: balance`` at 50 Hz."""
    return {"name": "balance-test", "engine": {
        "frame": {"mass": 120.0, "inertia": [[6.0, 0, 0], [0, 10.0, 0], [0, 0, 9.0]]},
        "crankshaft": {"mass": 15.0, "inertia": [[0.03, 0, 0], [0, 0.26, 0], [0, 0, 0.26]],
                       "axis_offset": list(axis_offset), "unbalance_radius": unbalance_radius},
        "crank_radius": R, "conrod_length": L2, "cylinders": list(cylinders),
        "rotors": list(rotors)},
        "mounts": MOUNTS, "analysis": {k: v for k, v in ({"kind": "balance", "speed_hz": F_HZ,
                                                           "orders": 6} | analysis).items()
                                       if v is not None}}


def cyl(offset, phase, bank=0.0, piston=0.38, rod=0.52, cg=0.038, **extra):
    return {"piston_mass": piston, "offset": offset, "phase_deg": phase, "bank_deg": bank,
            "conrod_mass": rod, "conrod_cg": cg} | extra


def run(data):
    problem = parse_problem(data)
    model = model_for(problem)
    spec = problem.analysis
    return free_forces(model, spec.speeds(), spec.orders, spec.samples, problem.revolutions)


def a2(lam):
    """Second harmonic of the piston acceleration over r w^2: the series to lambda^7 (the
    remainder is 0.045 lambda^9, checked against an FFT of the exact travel)."""
    return lam + lam**3 / 4 + 15 * lam**5 / 128 + 35 * lam**7 / 512


A2_REMAINDER = 0.06 * LAM**9


def m_rec(c):
    return c["piston_mass"] + c["conrod_mass"] * c["conrod_cg"] / L2


def harmonic_method(data, order):
    """Complex amplitudes (force (3,), moment about the origin (3,)) of ``order`` (1 or 2)
    by the harmonic method (module docstring)."""
    e = data["engine"]
    D = np.array(e["crankshaft"]["axis_offset"])
    F, M = np.zeros(3, complex), np.zeros(3, complex)
    for c in e["cylinders"]:
        phi, beta = np.radians(c["phase_deg"]), np.radians(c["bank_deg"])
        n = np.array([0.0, np.sin(beta), np.cos(beta)])
        m2 = c["conrod_mass"] * c["conrod_cg"] / L2
        theta0 = phi + beta - np.pi / 2                  # theta = gamma + theta0
        coef = 1.0 if order == 1 else a2(LAM)
        f = m_rec(c) * R * W**2 * coef * np.exp(1j * order * theta0) * n
        if order == 1:      # the con-rod's crank-pin share turns with the pin
            f = f + (c["conrod_mass"] - m2) * R * W**2 * np.exp(1j * phi) * np.array(
                [0.0, 1.0, -1j])
        F += f
        M += np.cross(D + np.array([c["offset"], 0, 0]), f)
    ru = e["crankshaft"]["unbalance_radius"]
    if order == 1 and ru:
        f = e["crankshaft"]["mass"] * ru * W**2 * np.array([0.0, 1.0, -1j])
        F += f
        M += np.cross(D, f)
    return F, M


INLINE4 = [cyl(0.135, 0), cyl(0.045, 180), cyl(-0.045, 180), cyl(-0.135, 0)]


def test_inline4_second_order_vertical_force():
    data = engine(INLINE4)
    fr = run(data)
    scale = 4 * m_rec(INLINE4[0]) * R * W**2
    got = fr.force[0, 1]                               # order 2
    assert abs(abs(got[2]) - scale * a2(LAM)) <= scale * A2_REMAINDER + 1e-9 * abs(got[2])
    assert np.cos(np.angle(got[2])) == pytest.approx(-1.0, abs=1e-12)   # -cos 2 gamma
    floor = fr.floor_force_N[0]
    assert np.abs(fr.force[0, 0]).max() < floor                # first order cancels
    assert np.abs(got[:2]).max() < floor                       # nothing along e1 or e2
    # about the centre of mass, the inline-4 (mirror symmetric) has no pitch or yaw couple
    assert np.abs(fr.moment_cm[0, :, 1:]).max() < fr.floor_moment_N_m[0]
    # the summary keeps [order][axis] and writes round-off as 0
    s = enginemount.run(parse_problem(data)).summary()
    assert np.shape(s["free_force_N"]) == (6, 3) and s["orders"].tolist() == [1, 2, 3, 4, 5, 6]
    assert not np.any(s["free_force_N"][0]) and not np.any(s["free_force_phase_deg"][0])
    assert s["free_force_N"][1][2] == pytest.approx(abs(got[2]), rel=1e-14)


def test_inline4_inertia_torque_against_finite_differences():
    fr = run(engine(INLINE4))
    gamma = 2 * np.pi * np.arange(512) / 512
    h = 1e-4
    tau = np.zeros_like(gamma)
    for c in INLINE4:
        def x(g, c=c):
            th = g + np.radians(c["phase_deg"])
            return R * np.sin(th) + np.sqrt(L2**2 - (R * np.cos(th)) ** 2)
        dx = (x(gamma + h) - x(gamma - h)) / (2 * h)
        ddx = (x(gamma + h) - 2 * x(gamma) + x(gamma - h)) / h**2
        tau += m_rec(c) * W**2 * dx * ddx
    ref = 2 * np.fft.rfft(tau)[1:7] / gamma.size
    assert np.abs(fr.inertia_torque[0] - ref).max() < 1e-6 * np.abs(ref).max()
    # the classic leading term of the second order, 4 * m r^2 w^2 / 2
    assert abs(ref[1]) == pytest.approx(2 * m_rec(INLINE4[0]) * R**2 * W**2, rel=0.02)


def test_boxer_four_second_order_yaw_couple():
    s = 0.1                      # x1 - x2 = x3 - x4
    cyls = [cyl(0.15, 0, 90), cyl(0.05, 180, -90), cyl(-0.05, 180, 90), cyl(-0.15, 0, -90)]
    fr = run(engine(cyls))
    m = m_rec(cyls[0])
    yaw = fr.moment_cm[0, 1, 2]
    bound = 2 * s * m * R * W**2 * A2_REMAINDER
    assert abs(abs(yaw) - 2 * s * m * R * W**2 * a2(LAM)) <= bound + 1e-9 * abs(yaw)
    assert np.abs(fr.force[0, :2]).max() < fr.floor_force_N[0]      # orders 1, 2: no force
    assert np.abs(fr.moment_cm[0, 0, 1:]).max() < fr.floor_moment_N_m[0]   # no 1st couple
    assert abs(fr.moment_cm[0, 1, 1]) < fr.floor_moment_N_m[0]         # no 2nd pitch


@pytest.mark.parametrize("split_deg", [0.0, 60.0])
def test_v6_first_and_second_order_forces_and_couples(split_deg):
    cyls = []
    for x, phase in ((0.12, 0.0), (0.0, 240.0), (-0.12, 120.0)):
        cyls.append(cyl(x + 0.011, phase, 30.0, piston=0.45, rod=0.6, cg=0.045))
        cyls.append(cyl(x - 0.011, phase + split_deg, -30.0, piston=0.45, rod=0.6, cg=0.045))
    data = engine(cyls, axis_offset=(0.01, 0.0, -0.05), unbalance_radius=0.002)
    fr = run(data)
    for order in (1, 2):
        F, M = harmonic_method(data, order)
        scale = 6 * m_rec(cyls[0]) * R * W**2
        tol = (1e-9 if order == 1 else A2_REMAINDER) * scale
        assert np.abs(fr.force[0, order - 1] - F).max() <= tol + fr.floor_force_N[0]
        assert np.abs(fr.moment[0, order - 1] - M).max() <= 0.2 * tol + fr.floor_moment_N_m[0]
    # the couples are really there: a V6 on three crank throws is not balanced
    assert np.abs(fr.moment_cm[0, 0, 1:]).max() > 1e6 * fr.floor_moment_N_m[0]


def test_inline6_zeros():
    offsets = (0.25, 0.15, 0.05, -0.05, -0.15, -0.25)
    phases = (0, 120, 240, 240, 120, 0)
    data = engine([cyl(x, p) for x, p in zip(offsets, phases, strict=True)], orders=12)
    fr = run(data)
    orders = fr.orders
    sixes = np.isclose(orders % 6, 0)
    threes = np.isclose(orders % 3, 0)
    ff, fm = fr.floor_force_N[0], fr.floor_moment_N_m[0]
    assert np.abs(fr.force[0, ~sixes]).max() < ff
    assert np.abs(fr.moment_cm[0, ~sixes]).max() < fm
    assert np.abs(fr.inertia_torque[0, ~threes]).max() < fm
    # order 6 is the first the six cylinders do not cancel
    assert abs(fr.force[0, 5, 2]) > 1e6 * ff
    assert np.abs(fr.inertia_torque[0, threes]).min() > fm
    assert np.abs(fr.inertia_torque[0, [2, 5]]).min() > 1e5 * fm      # orders 3 and 6
    s = enginemount.run(parse_problem(data)).summary()
    assert not np.any(np.asarray(s["free_force_N"])[~sixes])        # reported as 0


def test_counterweights_by_balance_ratio_and_by_mass_and_radius():
    beta = 0.5
    one = cyl(0.0, 0.0, rod=0.0, cg=0.0, counterweight={"balance_ratio": beta})
    fr = run(engine([one], axis_offset=(0, 0, 0)))
    m = one["piston_mass"]
    first = fr.force[0, 0]
    assert abs(first[2]) == pytest.approx((1 - beta) * m * R * W**2, rel=1e-12)
    assert abs(first[1]) == pytest.approx(beta * m * R * W**2, rel=1e-12)
    # the same counterweight as a mass at another radius: the same forces
    r_cw = 0.06
    by_mass = cyl(0.0, 0.0, rod=0.0, cg=0.0,
                  counterweight={"mass": beta * m * R / r_cw, "radius": r_cw})
    other = run(engine([by_mass], axis_offset=(0, 0, 0)))
    ratio = cyl(0.0, 0.0, rod=0.0, cg=0.0, counterweight={"balance_ratio": beta,
                                                          "radius": r_cw})
    same = run(engine([ratio], axis_offset=(0, 0, 0)))
    assert np.abs(other.force - fr.force).max() < 1e-9 * np.abs(fr.force).max()
    assert np.abs(same.force - other.force).max() < 1e-12 * np.abs(fr.force).max()


def test_a_two_plane_shaft_gives_a_pure_couple():
    a, mu, e = 0.1, 0.3, 0.02
    shaft = {"mass": 2.0, "inertia": [[0.002, 0, 0], [0, 0.01, 0], [0, 0, 0.01]],
             "position": [0.0, 0.1, -0.1], "axis": [1, 0, 0], "speed_ratio": -1,
             "unbalance": [{"mass": mu, "radius": e, "phase_deg": 0, "axial": a},
                           {"mass": mu, "radius": e, "phase_deg": 180, "axial": -a}]}
    base = engine(INLINE4)
    with_shaft = copy.deepcopy(base)
    with_shaft["engine"]["rotors"] = [shaft]
    d_force = run(with_shaft).force - run(base).force
    d_moment = run(with_shaft).moment - run(base).moment
    couple = 2 * a * mu * e * W**2
    assert np.abs(d_force).max() < 1e-9 * couple
    assert np.abs(d_moment[0, 0, 1:]) == pytest.approx([couple, couple], rel=1e-9)
    assert abs(d_moment[0, 0, 0]) < 1e-9 * couple and np.abs(d_moment[0, 1:]).max() < \
        1e-9 * couple


GAS = {"bore": 0.086, "pressure": {"crank_angle_deg": [0, 20, 60, 180, 360],
                                   "pressure_Pa": [4e6, 5e6, 1.5e6, 2e5, 4e6]}}


def test_gas_forces_give_no_net_force_only_their_torque_about_e1():
    base = engine(INLINE4)
    gas = copy.deepcopy(base)
    gas["engine"]["gas"] = GAS
    with_gas, without = run(gas), run(base)
    assert np.abs(with_gas.force - without.force).max() < 1e-9 * np.abs(without.force).max()
    diff = with_gas.moment - without.moment
    assert np.abs(diff[..., 1:]).max() < 1e-9 * np.abs(diff).max()
    assert np.abs(diff[0, 1, 0]) > 100.0                      # order 2 about e1, N m
    from enginemount.models.gas import mean_gas_torque

    plant = parse_problem(gas).plant
    # the mean by the FFT (the trapezoidal rule over the table's kinks) against the
    # Gauss integral: within the error estimate
    scale = np.abs(with_gas.moment).max()
    assert abs(with_gas.mean_moment[0, 0] + mean_gas_torque(plant)) <= \
        with_gas.error_estimate * scale
    assert with_gas.error_estimate < 1e-3
    assert np.abs(with_gas.mean_force).max() < 1e-9 * np.abs(without.force).max()


def test_amplitudes_and_phases_rebuild_the_forcing():
    data = engine(INLINE4[:3], speeds_hz=[20.0, 50.0], speed_hz=None, orders=20)
    problem = parse_problem(data)
    model = model_for(problem)
    s = enginemount.run(problem).summary()
    gamma = 0.7
    k = np.asarray(s["orders"])
    for i, f in enumerate(s["speeds_hz"]):
        F = np.array(model.functions["F"](gamma / (2 * np.pi * f),
                                          model.values({"speed_hz": f}))).ravel()
        for stem, part in (("free_force_N", F[:3]), ("free_moment_N_m", F[3:])):
            amp = np.asarray(s[stem])[i]
            phase = np.radians(np.asarray(s[stem.rsplit("_", 1)[0].removesuffix("_N")
                                            + "_phase_deg"])[i])
            mean = np.asarray(s["mean_force_N" if "force" in stem else "mean_moment_N_m"])[i]
            rebuilt = mean + (amp * np.cos(k[:, None] * gamma + phase)).sum(axis=0)
            assert np.abs(rebuilt - part).max() < 1e-8 * np.abs(amp).max()
    assert np.shape(s["free_moment_cm_N_m"]) == (2, 20, 3)


def test_a_four_stroke_engine_has_half_orders_and_the_floor_is_a_round_off_floor():
    data = engine(INLINE4, orders=3)
    data["engine"]["cycle"] = "four_stroke"
    fr = run(data)
    assert fr.orders.tolist() == [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    assert np.abs(fr.force[0, [0, 2, 4]]).max() < fr.floor_force_N[0]   # no gas: no halves
    force, moment = gross_scales(parse_problem(data).plant)
    assert fr.floor_force_N[0] == pytest.approx(ROUND_OFF * force)
    assert force >= 4 * m_rec(INLINE4[0]) * R * W**2 and moment > 0


@pytest.mark.parametrize("analysis, match", [
    ({"speeds_hz": [10.0, 20.0]}, r"analysis\.speeds_hz: give either speed_hz"),
    ({"speed_hz": None}, r"analysis\.speed_hz: missing required key"),
    ({"samples": 24}, r"analysis\.samples: must be >= 64"),
    ({"orders": 20, "samples": 64}, r"analysis\.samples: must be more than 4 times"),
    ({"order": 3}, r"analysis\.order: unknown key"),
])
def test_bad_balance_keys_name_the_key(analysis, match):
    data = engine(INLINE4, **analysis)
    with pytest.raises(ProblemError, match=match):
        parse_problem(data)


@pytest.mark.parametrize("counterweight, match", [
    ({"balance_ratio": 0.5, "mass": 1.0}, r"counterweight: give either balance_ratio"),
    ({"mass": 1.0}, r"counterweight\.radius: missing required key"),
    ({"balance_ratio": -0.5}, r"counterweight\.balance_ratio: must lie in \[0, 2\]"),
    ({"mass": 1.0, "radius": 0.0}, r"counterweight\.radius: must be > 0"),
    ({"balance_ratio": 0.0}, r"counterweight\.balance_ratio: gives no counterweight"),
])
def test_bad_counterweights_name_the_key(counterweight, match):
    data = engine([cyl(0.0, 0.0, rod=0.0, cg=0.0, counterweight=counterweight)])
    with pytest.raises(ProblemError, match=r"engine\.cylinders\[0\]\." + match):
        parse_problem(data)


def test_the_free_forces_by_speed_come_in_dB_beside_the_linear_figure():
    """Over a grid: balance_by_speed_db.png's curves are 20 log10 of the linear figure's
    (dB re 1 N and re 1 N m), the speed axis in rpm where the speeds were typed in rpm."""
    import matplotlib

    matplotlib.use("Agg")
    from enginemount.report.figure import speed_axes_in

    data = engine(INLINE4, speed_hz=None, orders=4,
                  speeds_hz={"start": "1200 rpm", "stop": "3600 rpm", "step": "1200 rpm"})
    result = enginemount.run(parse_problem(data))
    figs = result.figures()
    assert {"balance_by_speed", "balance_by_speed_db"} <= set(figs)
    lin, db = figs["balance_by_speed"], figs["balance_by_speed_db"]
    for fig in (lin, db):
        speed_axes_in(fig, "rpm")
        assert fig.axes[-1].get_xlabel() == "speed (rpm)"
    for a_lin, a_db in zip(lin.axes, db.axes, strict=True):
        assert "dB re 1 N" in a_db.get_ylabel() and "dB" not in a_lin.get_ylabel()
        lines = list(zip(a_lin.get_lines(), a_db.get_lines(), strict=True))
        assert lines
        for l_lin, l_db in lines:
            np.testing.assert_allclose(l_db.get_xdata(), l_lin.get_xdata())
            np.testing.assert_allclose(l_db.get_ydata(), 20 * np.log10(l_lin.get_ydata()),
                                       rtol=1e-12)
