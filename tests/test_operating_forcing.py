"""The forced response about an operating point (issue 16's operating-point defect): the
drive torque the operating point already holds is not applied again as order-0 forcing.

On the bundled full-load inline-4 (curved, hysteretic mounts, gas forces), solved here
with fewer harmonics than the bundled run: the response with the operating point's
balance (the code) against the one without it (``balanced_forcing`` patched out, the
behaviour before), checked against a linear solve, statics and the orders."""

import copy
from pathlib import Path

import numpy as np
import pytest

import enginemount.preparation.model as preparation
from enginemount.models.gas import mean_gas_torque
from enginemount.preparation.model import balanced_forcing, model_for, operating_case
from enginemount.problem import parse_problem
from enginemount.response.forced import response_at
from enginemount.response.static import LoadCase
from fixtures import study_view

ROOT = Path(__file__).resolve().parents[1]
SPEED = 3500 / 60
OPTS = {"method": "harmonic_balance", "orders": 8, "revolutions": 2, "harmonics": 48}


def full_load(formulation=None, drive_torque=None, operating_point=True):
    data = study_view("inline4-gas-full-load-study", "response")   # load_cases[0]: full load
    if formulation:
        data["formulation"] = formulation
    if formulation == "paper":                 # its closed forms lump the con-rods
        for c in data["engine"]["cylinders"]:
            c["conrod_mass"] = 0.0
    if drive_torque is not None:
        data["load_cases"][0]["drive_torque_Nm"] = drive_torque
    if not operating_point:
        data.pop("operating_point")
    return parse_problem(data)


def solve(problem, monkeypatch=None):
    """Response at 3500 rpm; with ``monkeypatch``, without the operating point's
    balance (the forcing as before the fix)."""
    if monkeypatch is not None:
        with monkeypatch.context() as m:
            m.setattr(preparation, "balanced_forcing", lambda plant, case: None)
            model = model_for(problem)
    else:
        model = model_for(problem)
    return model, response_at(model, SPEED, **OPTS)


def mean(x):
    return x.mean(axis=-1)


def test_the_balance_is_the_frame_s_reaction_to_the_operating_point_s_drive_torque():
    problem = full_load()
    case = operating_case(problem)
    T = mean_gas_torque(problem.plant)
    assert case.drive_torque_Nm == T                      # drive_torque_Nm: mean_gas
    np.testing.assert_array_equal(balanced_forcing(problem.plant, case),
                                  [0, 0, 0, -T, 0, 0])
    assert balanced_forcing(problem.plant, LoadCase("gravity")) is None
    bare = copy.deepcopy(problem.source)
    bare["engine"].pop("gas")
    for c in bare["engine"]["cylinders"]:
        c.pop("gas", None)
    for c in bare["load_cases"]:                          # no gas to take mean_gas from
        c["drive_torque_Nm"] = T
    assert balanced_forcing(parse_problem(bare).plant, case) is None   # no gas in F(t)


@pytest.mark.parametrize("formulation", ["paper", "consistent"])
def test_the_response_is_the_deviation_from_the_operating_point(formulation, monkeypatch):
    problem = full_load(formulation)
    model, new = solve(problem)
    _, old = solve(problem, monkeypatch)
    assert model.operating_point["balanced_drive_torque_Nm"] == mean_gas_torque(problem.plant)
    T = mean_gas_torque(problem.plant)
    # mean roll: about -6.1 mrad before, ~0 now relative to the operating point
    assert mean(old.response.q)[3] < -5e-3
    assert abs(mean(new.response.q)[3]) < 1e-5 * abs(mean(old.response.q)[3])
    # order 0 of the transmitted forces: no repeated torque reaction
    f_old, f_new = old.forces.mount_orders, new.forces.mount_orders
    assert f_old[..., 0].max() > 100.0
    assert f_new[..., 0].max() < 1e-5 * f_old[..., 0].max()
    assert old.forces.total_orders[1][0, 0] == pytest.approx(T, rel=1e-4)   # statics
    assert abs(new.forces.total_orders[1][0, 0]) < 1e-5 * T
    scale = f_old.max()
    diff = np.abs(f_new[..., 1:] - f_old[..., 1:]).max()
    if formulation == "paper":
        # K is constant: the constant load's response is K^-1 Q alone, so the two differ
        # by that linear solve and in no order >= 0.5.
        K = np.array(model.functions["K"](0.0, model.values({"speed_hz": SPEED})))
        dq = np.linalg.solve(K, np.eye(6)[3] * -T)
        np.testing.assert_allclose(old.response.q - new.response.q, dq[:, None] *
                                   np.ones_like(new.response.q), rtol=0,
                                   atol=1e-9 * np.abs(dq).max())
        assert diff < 1e-9 * scale
    else:
        # K(t) has an inertial part: a static roll under it is excited at order 2 too.
        # That parametric part of the old response is small (measured 3.4e-2 N against
        # 48 N of order 2 with 256 harmonics; left out like that of gravity's sag).
        assert diff < 2e-3 * scale


def test_an_explicit_drive_torque_leaves_its_shortfall_in_order_0():
    problem = full_load("paper", drive_torque=100.0)
    _, r = solve(problem)
    T = mean_gas_torque(problem.plant)
    # the mounts carry at order 0 the part of the mean gas torque that the operating
    # point's 100 N m does not hold (statics of the roll moment)
    assert r.forces.total_orders[1][0, 0] == pytest.approx(T - 100.0, rel=1e-4)


def test_without_an_operating_point_the_mean_gas_torque_stays_in_order_0():
    problem = full_load("paper", operating_point=False)      # linearised at gravity
    model, r = solve(problem)
    assert "balanced_drive_torque_Nm" not in model.operating_point
    assert r.forces.total_orders[1][0, 0] == pytest.approx(mean_gas_torque(problem.plant),
                                                           rel=1e-4)


def test_an_operating_point_without_a_drive_torque_holds_none():
    """A load case holds what it names: without ``drive_torque_Nm`` the operating point
    is gravity on the curves alone (until issue 23 it took the mean gas torque), so the
    forcing keeps the whole mean gas torque, and the mounts carry it at order 0."""
    data = copy.deepcopy(full_load("paper").source)
    del data["load_cases"][0]["drive_torque_Nm"]
    problem = parse_problem(data)
    assert operating_case(problem).drive_torque_Nm == 0.0
    model, r = solve(problem)
    assert "balanced_drive_torque_Nm" not in model.operating_point
    # the ground receives the frame's reaction, -T about e1 (statics of the roll moment)
    assert r.forces.mean_total()[1][0] == pytest.approx(-mean_gas_torque(problem.plant),
                                                        rel=1e-4)
