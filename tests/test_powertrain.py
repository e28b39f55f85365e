"""Issue 24 item 4: load cases with a gear ratio (the mounts react the powertrain's output
torque) and cylinder-pressure maps by speed and load, read at every speed of a swept
analysis."""

from __future__ import annotations

import copy
import functools
import json

import numpy as np
import pytest

from enginemount.analyses.static import load_cases
from enginemount.errors import ProblemError
from enginemount.models.gas import mean_gas_torque
from enginemount.preparation.model import model_for, operating_case
from enginemount.preparation.plausibility import warnings_for
from enginemount.problem import parse_problem
from enginemount.response.static import LoadCase, static_load
from fixtures import pressure_table as table

R, L2 = 0.043, 0.145


def inline4(gas=None, **top):
    cyls = [{"piston_mass": 0.38, "offset": x, "phase_deg": p, "conrod_mass": 0.52,
             "conrod_cg": 0.038, "firing_tdc_deg": tdc}
            for x, p, tdc in ((0.135, 0, 90), (0.045, 180, 630), (-0.045, 180, 270),
                              (-0.135, 0, 450))]
    data = {"name": "powertrain", "engine": {
        "frame": {"mass": 125.0, "inertia": [[5.8, 0, 0.25], [0, 9.6, 0], [0.25, 0, 8.9]]},
        "crankshaft": {"mass": 14.5, "inertia": [[0.03, 0, 0], [0, 0.262, 0], [0, 0, 0.255]],
                       "axis_offset": [0.0, 0.02, -0.09]},
        "crank_radius": R, "conrod_length": L2, "cycle": "four_stroke", "cylinders": cyls},
        "mounts": [{"position": [x, y, z], "stiffness": {"x": 1.2e5, "y": 0.9e5, "z": 2.2e5}}
                   for x, z in ((0.26, 0.05), (-0.3, -0.12)) for y in (0.2, -0.2)],
        "analysis": {"kind": "modes"}} | top
    if gas is not None:
        data["engine"]["gas"] = gas
    return data


# ---- gear ratio ---------------------------------------------------------------------


def test_a_gear_ratio_multiplies_the_torque_the_mounts_react():
    data = inline4(load_cases=[{"name": "first gear", "drive_torque_Nm": 200,
                                "gear_ratio": 3.5},
                               {"name": "same", "drive_torque_Nm": 700}],
                   analysis={"kind": "static"})
    problem = parse_problem(data)
    first, same = load_cases(problem.analysis, 0.0, problem.load_cases)
    assert first.reaction_torque_Nm == 700.0 and first.drive_torque_Nm == 200.0
    F_s, M = np.zeros(6), np.eye(6)
    np.testing.assert_array_equal(static_load(first, F_s, M), static_load(same, F_s, M))
    assert static_load(first, F_s, M)[3] == -700.0          # the frame receives -G T
    import enginemount

    s = enginemount.run(problem).summary()
    case = s["load_cases"][0]
    assert case["gear_ratio"] == 3.5 and case["output_torque_Nm"] == 700.0
    np.testing.assert_allclose(case["mounts"][0]["force_N"],
                               s["load_cases"][1]["mounts"][0]["force_N"], rtol=1e-14)
    assert s["mount_loads"]["load_cases"][1]["output_torque_Nm"] == 700.0


def test_the_operating_point_holds_the_output_torque_and_the_forcing_its_engine_torque():
    """With gas and a curved mount linearised at a first-gear case, the equilibrium holds
    -G T, while what comes out of F(t) is the engine's -T: order 0 of the forcing is then
    the mean gas torque's shortfall against T, 0 for ``mean_gas``."""
    data = inline4({"bore": 0.086, "pressure": table(6e6)},
                   load_cases=[{"name": "first gear", "drive_torque_Nm": "mean_gas",
                                "gear_ratio": 3.2}], operating_point="first gear")
    data["mounts"][0].pop("stiffness")
    data["mounts"][0] |= {"stiffness": {"x": 1.2e5, "y": 0.9e5}, "curve": {"z": {
        "deflection": [-0.01, -0.005, 0.0, 0.005, 0.01],
        "force": [-4000.0, -1500.0, 0.0, 1500.0, 4000.0]}}}
    problem = parse_problem(data)
    T = mean_gas_torque(problem.plant)
    case = operating_case(problem)
    assert case.reaction_torque_Nm == pytest.approx(3.2 * T, rel=1e-14)
    model = model_for(problem)
    assert model.operating_point["balanced_drive_torque_Nm"] == pytest.approx(T)
    speed = float(problem.plant.speed_hz)
    t = np.arange(720) / (720 * speed) * 2
    F = np.array(model.functions["F"].map(t.size)(t, model.values()))
    # the trapezoid mean of a kinked table: 1e-4 of T is the rule's error on 720 points
    assert abs(F[3].mean()) < 1e-3 * abs(T)


def test_an_output_turning_against_the_crank_loads_the_mounts_the_other_way():
    """gear_ratio -3.5 (a countershaft transaxle): the frame receives +3.5 T about e1, the
    load of a drive torque of -700 N m on the engine alone."""
    data = inline4(load_cases=[{"name": "transaxle", "drive_torque_Nm": 200,
                                "gear_ratio": -3.5},
                               {"name": "same", "drive_torque_Nm": -700}],
                   analysis={"kind": "static"})
    problem = parse_problem(data)
    first, same = load_cases(problem.analysis, 0.0, problem.load_cases)
    F_s, M = np.zeros(6), np.eye(6)
    assert static_load(first, F_s, M)[3] == 700.0
    np.testing.assert_array_equal(static_load(first, F_s, M), static_load(same, F_s, M))


def test_a_gear_ratio_of_zero_is_refused():
    with pytest.raises(ProblemError, match=r"load_cases\[0\]\.gear_ratio: must not be 0"):
        parse_problem(inline4(load_cases=[{"name": "n", "drive_torque_Nm": 1,
                                           "gear_ratio": 0}]))


# ---- pressure maps ------------------------------------------------------------------


@functools.lru_cache(maxsize=16)
def _model(text: str):
    return model_for(parse_problem(json.loads(text)))


def gas_torque(data, speed_hz, samples=1440):
    """The gas part of the model's roll forcing at ``speed_hz`` over a cycle: the
    forcing with gas minus the same engine's without (each model built once)."""
    out = []
    for d in (data, {**data, "engine": {k: v for k, v in data["engine"].items()
                                        if k != "gas"}}):
        model = _model(json.dumps(d, sort_keys=True))
        t = 2 * np.arange(samples) / (samples * speed_hz)
        F = np.array(model.functions["F"].map(samples)(t, model.values({"speed_hz":
                                                                         speed_hz})))
        out.append(F[3])
    return out[0] - out[1]


def mapped(tables, load=None, speed=30.0):
    gas = {"bore": 0.086, "map": tables} | ({} if load is None else {"load": load})
    return inline4(gas, analysis={"kind": "balance", "speed_hz": speed})


def single(tab, speed=30.0):
    return inline4({"bore": 0.086, "pressure": tab},
                   analysis={"kind": "balance", "speed_hz": speed})


LOW, HIGH = table(4e6), table(7e6)
HIGH_COARSE = {"crank_angle_deg": HIGH["crank_angle_deg"][::2] + [720],
               "pressure_Pa": HIGH["pressure_Pa"][::2] + [HIGH["pressure_Pa"][0]]}


def test_a_map_is_read_linearly_in_speed_between_its_tables_and_held_outside():
    tables = [{"speed_hz": 20.0, **LOW}, {"speed_hz": 60.0, **HIGH_COARSE}]
    data = mapped(tables)
    lo, hi = gas_torque(single(LOW), 30.0), gas_torque(single(HIGH_COARSE), 30.0)
    scale = np.abs(hi).max()
    for f, w in ((20.0, 0.0), (30.0, 0.25), (45.0, 0.625), (60.0, 1.0), (10.0, 0.0),
                 (80.0, 1.0)):
        got = gas_torque(data, f)
        # the gas torque is linear in p, and does not depend on speed (one table)
        np.testing.assert_allclose(got, (1 - w) * lo + w * hi, rtol=0, atol=1e-9 * scale)
    # the mean torque of the map read at the plant's speed, the same blend
    plant = parse_problem(data).plant
    t_lo, t_hi = (mean_gas_torque(parse_problem(single(x)).plant) for x in (LOW, HIGH_COARSE))
    assert mean_gas_torque(plant) == pytest.approx(0.75 * t_lo + 0.25 * t_hi, rel=1e-12)


def test_a_map_is_read_linearly_in_load_between_two_loads():
    tables = [{"speed_hz": 20.0, "load": 1.0, **HIGH}, {"speed_hz": 20.0, "load": 0.2, **LOW},
              {"speed_hz": 50.0, "load": 0.2, **HIGH_COARSE}]
    data = mapped(tables, load=0.8)
    # at 35 Hz: load 1.0 holds its one table (HIGH), load 0.2 is halfway LOW..HIGH_COARSE
    want = 0.75 * gas_torque(single(HIGH), 35.0) + 0.25 * (
        0.5 * gas_torque(single(LOW), 35.0) + 0.5 * gas_torque(single(HIGH_COARSE), 35.0))
    np.testing.assert_allclose(gas_torque(data, 35.0), want, rtol=0,
                               atol=1e-9 * np.abs(want).max())


def test_a_map_with_one_table_is_that_table():
    one = gas_torque(mapped([{"speed_hz": 40.0, **LOW}]), 25.0)
    np.testing.assert_allclose(one, gas_torque(single(LOW), 25.0), rtol=0,
                               atol=1e-12 * np.abs(one).max())


def test_speeds_outside_the_map_are_warned_with_the_key_and_the_typed_unit():
    data = mapped([{"speed_hz": "1500 rpm", **LOW}, {"speed_hz": "4000 rpm", **HIGH}])
    data["analysis"] = {"kind": "balance", "speeds_hz": {"start": "1000 rpm",
                                                         "stop": "3000 rpm",
                                                         "step": "500 rpm"}}
    problem = parse_problem(data)
    w = [x for x in warnings_for(problem, model_for(problem)) if ".map" in x]
    assert w == ["the analysis runs down to 1000 rpm, below the speeds of engine.gas.map "
                 "(1500 rpm to 4000 rpm), where the map holds its end tables: add tables at "
                 "those speeds"]


def test_each_table_of_a_map_is_checked_for_plausibility():
    coarse = {"crank_angle_deg": [0, 30, 90, 360, 720],
              "pressure_Pa": [4e6, 5e6, 1e6, 1e5, 4e6]}
    data = mapped([{"speed_hz": 20.0, **LOW}, {"speed_hz": 40.0, **coarse}])
    problem = parse_problem(data)
    w = warnings_for(problem, model_for(problem))
    assert any(x.startswith("engine.gas.map[1] has points up to 360 deg apart") for x in w)
    assert not any("engine.gas.map[0]" in x for x in w)


@pytest.mark.parametrize("gas, match", [
    ({"bore": 0.086}, r"engine\.gas\.pressure: missing required key \(or give map"),
    ({"bore": 0.086, "pressure": LOW, "map": [{"speed_hz": 20.0, **LOW}]},
     r"engine\.gas\.map: give either pressure"),
    ({"bore": 0.086, "pressure": LOW, "load": 1.0}, r"engine\.gas\.load: is where a map"),
    ({"bore": 0.086, "map": [{"speed_hz": 20.0, **LOW}, {"speed_hz": 20.0, **HIGH}]},
     r"engine\.gas\.map\[1\]\.speed_hz: the map has a table at this speed and load"),
    ({"bore": 0.086, "map": [{"speed_hz": 20.0, "load": 1, **LOW},
                             {"speed_hz": 30.0, **HIGH}]},
     r"engine\.gas\.map\[1\]\.load: missing required key"),
    ({"bore": 0.086, "map": [{"speed_hz": 20.0, "load": 1, **LOW},
                             {"speed_hz": 30.0, "load": 0.5, **HIGH}]},
     r"engine\.gas\.load: missing required key \(the load to read the map at, from 0\.5"),
    ({"bore": 0.086, "load": 1.2, "map": [{"speed_hz": 20.0, "load": 1, **LOW},
                                          {"speed_hz": 30.0, "load": 0.5, **HIGH}]},
     r"engine\.gas\.load: must lie within the map's loads \(from 0\.5 to 1"),
    ({"bore": 0.086, "map": [{"speed_hz": 20.0, **LOW},
                             {"speed_hz": 30.0, "crank_angle_deg": [0, 10, 5],
                              "pressure_Pa": [1, 2, 3]}]},
     r"engine\.gas\.map\[1\]\.crank_angle_deg\[2\]: must be > the previous angle"),
    ({"bore": 0.086, "map": [{"speed_hz": -20.0, **LOW}]},
     r"engine\.gas\.map\[0\]\.speed_hz: must be > 0"),
])
def test_bad_maps_name_the_key(gas, match):
    with pytest.raises(ProblemError, match=match):
        parse_problem(inline4(copy.deepcopy(gas)))


def test_a_load_case_without_gear_ratio_is_the_engine_alone():
    assert LoadCase("x", drive_torque_Nm=10.0).reaction_torque_Nm == 10.0
