"""Round-off shown as 0 (issue 25): a value below ``ROUND_OFF`` times the largest of its
own quantity is written and printed as 0 by the static table, the sensitivity table and
the report page, while ``summary.json`` keeps the value computed. The zeros are checked
against exact zeros of independent reasoning: forces across a plane of symmetry, and
derivatives of the modes with respect to products of inertia that the revolution's
average removes (the averaged mass matrix does not move when they do)."""

from __future__ import annotations

import copy
import csv
import json
from pathlib import Path

import numpy as np
import pytest

import enginemount
from enginemount.models.averaged import mean_matrices
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.report.roundoff import (
    ROUND_OFF,
    quantile_rows_shown,
    round_off_zeroed,
    sensitivity_rows_shown,
)
from fixtures import study_view

ROOT = Path(__file__).resolve().parents[1]


def test_the_floor_is_relative_to_each_group_and_keeps_non_numbers():
    v = np.array([400.0, -1.6e-14, 3.0, 1e-9, np.nan, -np.inf, 0.0])
    got = round_off_zeroed(v)
    # the infinity is no scale: the largest finite magnitude, 400, is
    assert got[1] == 0.0 and got[3] == 1e-9 and got[0] == 400.0 and got[2] == 3.0
    assert np.isnan(got[4]) and got[5] == -np.inf and got[6] == 0.0
    assert v[1] == -1.6e-14                       # a copy: the input is kept
    # just above and just below the floor of the group's largest magnitude
    big = 2.0
    assert round_off_zeroed([big, 1.01 * ROUND_OFF * big])[1] != 0
    assert round_off_zeroed([big, 0.99 * ROUND_OFF * big])[1] == 0
    # each group its own scale: a group of small values is not round-off of another's
    g = round_off_zeroed([[1e-14, 1.0], [2e-15, 3e-30]], groups=[["a", "b"], ["a", "b"]])
    assert g.tolist() == [[1e-14, 1.0], [2e-15, 0.0]]
    with pytest.raises(ValueError, match="groups"):
        round_off_zeroed([1.0, 2.0], groups=["a"])


@pytest.fixture(scope="module")
def symmetric_static():
    """The paper engine on its mounts symmetric about the x-z plane, braking at 1 g:
    the lateral (y) mount forces are zero in exact arithmetic."""
    data = study_view("paper-engine-forced-study", "response")
    data.pop("tolerances", None)
    data["analysis"] = {"kind": "static", "load_cases": [
        {"name": "gravity"}, {"name": "brake", "acceleration_g": [1.0, 0.0, 0.0]}]}
    return enginemount.run(parse_problem(data))


def test_the_static_table_writes_forces_zero_by_symmetry_as_0(symmetric_static, tmp_path):
    r = symmetric_static
    F = np.array([e.force for e in r.equilibria])
    D = np.array([e.deflection for e in r.equilibria])
    rows = r.tables()["static"].rows
    got_f = np.array([row[5:8] for row in rows]).reshape(F.shape)
    got_d = np.array([row[2:5] for row in rows]).reshape(D.shape)
    # exact zeros by symmetry: the y forces and deflections of every load case
    np.testing.assert_array_equal(got_f[:, :, 1], 0.0)
    np.testing.assert_array_equal(got_d[:, :, 1], 0.0)
    assert np.abs(F[:, :, 1]).max() <= 1e-12 * np.abs(F).max()     # round-off, not 0 ...
    # ... and every other entry written as computed, bit for bit
    keep = np.abs(F) >= ROUND_OFF * np.abs(F).max()
    np.testing.assert_array_equal(got_f[keep], F[keep])
    np.testing.assert_array_equal(got_d[np.abs(D) >= ROUND_OFF * np.abs(D).max()],
                                  D[np.abs(D) >= ROUND_OFF * np.abs(D).max()])
    enginemount.write(r, tmp_path / "out")
    with open(tmp_path / "out" / "static.csv") as fh:
        brake = [row for row in csv.DictReader(fh) if row["load_case"] == "brake"]
    assert {row["force_y_N"] for row in brake} == {"0.0"}
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    kept = [m["force_N"][1] for c in summary["load_cases"] if c["name"] == "brake"
            for m in c["mounts"]]
    assert kept == F[1, :, 1].tolist()            # the summary keeps what was computed


def test_the_report_s_static_table_shows_the_round_off_as_0():
    from enginemount.report.sections import kind_tables

    loads = {"mounts": ["a", "b"], "load_cases": [
        {"name": "brake", "force_N": [[-4.1e4, -6.0e-16, -1.3e4], [-4.1e4, 6.0e-16, -6.9e4]],
         "deflection_m": [[-0.02, -3.1e-20, -0.006], [-0.02, 3.1e-20, -0.034]]}]}
    page = kind_tables({"mount_loads": loads})
    assert "e-16" not in page and "e-20" not in page
    assert "<td>-4.1e+04</td><td>0</td><td>-1.3e+04</td>" in page


def test_sensitivities_zero_by_the_revolution_s_average_are_shown_as_0(tmp_path):
    data = study_view("inline4-near-tongue-study", "sensitivity", drop=("tolerances",))
    data["analysis"] = {"kind": "sensitivity", "speeds_hz": [8.5], "outputs": ["modes"],
                        "parameters": ["engine.crankshaft.inertia.*"]}
    problem = parse_problem(data)
    # independently: the averaged mass matrix, of which the modes are, does not move
    # with the crankshaft's products of inertia (they turn with it and average out)
    model = model_for(problem)
    v = model.values()
    M0, _ = mean_matrices(model, v)
    zero = []
    for name in ("xx", "xy", "xz", "yz"):
        w = v.copy()
        w[model.parameters.index(f"engine.crankshaft.inertia.{name}")] += 0.1
        moved = np.abs(mean_matrices(model, w)[0] - M0).max() / np.abs(M0).max()
        if moved <= 1e-14:
            zero.append(f"engine.crankshaft.inertia.{name}")
        else:
            assert name == "xx" and moved > 1e-6
    assert zero == [f"engine.crankshaft.inertia.{n}" for n in ("xy", "xz", "yz")]
    r = enginemount.run(problem)
    raw = r.summary()["sensitivities"]
    shown = sensitivity_rows_shown(raw)
    for a, b in zip(raw, shown, strict=True):
        if a["parameter"] in zero:
            assert b["derivative"] == 0.0           # computed: round-off, not exactly 0
        else:
            assert b["derivative"] == a["derivative"] and a["derivative"] != 0
    assert any(a["derivative"] != 0 for a in raw if a["parameter"] in zero)
    enginemount.write(r, tmp_path / "out")
    with open(tmp_path / "out" / "sensitivity.csv") as fh:
        csv_rows = list(csv.DictReader(fh))
    assert {row["derivative"] for row in csv_rows if row["parameter"] in zero} == {"0.0"}
    page = (tmp_path / "out" / "report.html").read_text()
    table = page[page.index("Largest elasticities"):page.index("</table>",
                                                               page.index("Largest"))]
    assert "e-1" not in table and "e-2" not in table and "e-3" not in table
    assert " Hz per kg*m**2</td>" in table          # every number with its unit


def test_an_output_that_is_round_off_has_no_elasticity():
    rows = [{"parameter": "k", "output": "static_deflection", "mount": 1, "axis": a,
             "value": y, "output_unit": "m", "parameter_unit": "N/m", "derivative": g,
             "elasticity": 1e5 * g / y} for a, y, g in (("y", 3e-21, 1e-9), ("z", -5e-3, 2e-8))]
    shown = sensitivity_rows_shown(rows)
    assert shown[0]["value"] == 0.0 and shown[0]["elasticity"] is None
    assert shown[0]["derivative"] == 1e-9         # its own scale: a derivative of y
    assert shown[1] == rows[1]


def test_quantile_rows_take_the_scale_of_their_output():
    stats = ("nominal", "mean", "std", "min", "q05", "q50", "q95", "max")
    rows = [{"output": "static_deflection", "unit": "m", "axis": "y",
             **dict.fromkeys(stats, 4e-20), "samples": 8},
            {"output": "static_deflection", "unit": "m", "axis": "z",
             **dict.fromkeys(stats, -5e-3), "samples": 8},
            {"output": "mode_energy_fraction", "unit": "1", **dict.fromkeys(stats, 1e-13),
             "samples": 8}]
    shown = quantile_rows_shown(copy.deepcopy(rows))
    assert all(shown[0][k] == 0.0 for k in stats) and shown[0]["samples"] == 8
    assert shown[1] == rows[1] and shown[2] == rows[2]


def test_derivatives_of_j_zero_by_evenness_are_shown_as_0():
    """j is even in the crankshaft's products of inertia with its axis (xy, xz) about 0:
    central differences of the adaptive Floquet engine (accuracy 1e-13) at +-0.01 kg m^2
    vanish to round-off while j's curvature does not; the exact derivatives, round-off
    of j's other derivatives per kg m^2, are shown as 0, the others as computed."""
    from enginemount.monodromy.driver import floquet

    data = study_view("inline4-near-tongue-study", "sensitivity", drop=("tolerances",))
    data["analysis"] = {"kind": "sensitivity", "speeds_hz": [8.25],
                        "outputs": ["instability_factor"],
                        "parameters": ["engine.crankshaft.inertia.*"]}
    problem = parse_problem(data)
    model = model_for(problem)
    v = model.values()

    def j(name, dv):
        w = v.copy()
        w[model.parameters.index(f"engine.crankshaft.inertia.{name}")] += dv
        system = model.system(model.parameters.at(w, "speed_hz", 8.25))
        r = floquet(system, accuracy=1e-13)
        return r.instability_factor, r.error_estimate

    h = 0.01
    for name in ("xy", "xz"):
        (lo, e_lo), (mid, _), (hi, e_hi) = j(name, -h), j(name, 0.0), j(name, h)
        # odd part: within the two evaluations' own error estimates (and round-off)
        assert abs(hi - lo) <= e_lo + e_hi + 1e3 * np.finfo(float).eps
        assert abs(hi - 2 * mid + lo) / h ** 2 >= 1e-4          # j does depend on it
    rows = enginemount.run(problem).summary()["sensitivities"]
    shown = {r["parameter"]: r["derivative"] for r in sensitivity_rows_shown(rows)}
    raw = {r["parameter"]: r["derivative"] for r in rows}
    for name in ("xy", "xz"):
        assert shown[f"engine.crankshaft.inertia.{name}"] == 0.0
    for name in ("xx", "yy", "zz"):
        key = f"engine.crankshaft.inertia.{name}"
        assert shown[key] == raw[key] and abs(raw[key]) > 1e-6


def test_force_tables_of_a_response_write_forces_zero_by_symmetry_as_0(tmp_path):
    """The paper engine's forced response (mounts symmetric about the x-z plane, forcing
    in that plane): its mount forces along x are zero in exact arithmetic and come out
    as ~1e-14 N beside forces of hundreds of N. forces.csv writes them 0; every other
    force cell is written as computed, and the times are kept."""
    data = study_view("paper-engine-forced-study", "response")
    data.pop("tolerances", None)
    data["analysis"].update(intervals=16, degree=3)
    r = enginemount.run(parse_problem(data))
    table = r.tables()["forces"]
    enginemount.write(r, tmp_path / "out")
    with open(tmp_path / "out" / "forces.csv") as fh:
        written = list(csv.reader(fh))
    assert tuple(written[0]) == tuple(table.columns)
    forces = [k for k, c in enumerate(table.columns) if c.endswith("_N")]
    computed = np.array([[row[k] for k in forces] for row in table.rows])
    got = np.array([[float(row[k]) for k in forces] for row in written[1:]])
    floor = ROUND_OFF * np.abs(computed).max()
    small = np.abs(computed) < floor
    x = [i for i, k in enumerate(forces) if table.columns[k].endswith("_x_N")]
    assert small[:, x].all() and np.abs(computed[:, x]).max() > 0   # round-off, not 0
    np.testing.assert_array_equal(got[small], 0.0)
    np.testing.assert_array_equal(got[~small], computed[~small])
    t = [float(row[0]) for row in written[1:]]
    assert t == [row[0] for row in table.rows]


def test_table_rule_takes_forces_moments_lengths_and_zeroes_the_phase_of_a_zero():
    """table_shown: each of _N, _N_m and _m is one quantity of the table; a rate
    (_N_per_m) is none; the phase of an amplitude written 0 becomes 0, other phases and
    the amplitudes above the floor are kept bit for bit."""
    from enginemount.report.roundoff import table_shown
    from enginemount.report.tables import Table

    cols = ("speed_hz", "stiffness_z_N_per_m", "mount1_x_N", "mount1_phase_x_deg",
            "mount1_z_N", "mount1_phase_z_deg", "moment_x_N_m", "deflection_z_m")
    rows = [[5.0, 1e-9, 5.2e-15, -62.99, 400.0, 12.5, 7e-15, 3e-17],
            [6.0, 2e6, 3.0, 41.0, 350.0, -8.0, 1e-3, 0.01]]
    got = table_shown(Table(cols, rows)).rows
    assert got[0] == [5.0, 1e-9, 0.0, 0.0, 400.0, 12.5, 7e-15, 0.0]
    assert got[1] == rows[1]
    assert rows[0][2] == 5.2e-15                    # the input table is kept


def test_angles_fractions_and_negative_zeros_of_a_table():
    """Mode shapes in rad, energy fractions and phases in deg are quantities of the rule
    too (the trial's modes.csv printed 1.07e-16 rad, energy fractions of 3e-33 and -0.0);
    error estimates and multipliers are not."""
    from enginemount.report.roundoff import table_shown
    from enginemount.report.tables import Table

    cols = ("mode", "shape_phi1_rad", "shape_phi3_rad", "energy_u1_dimless",
            "energy_phi3_dimless", "free_moment_x_phase_deg", "error_estimate_dimless")
    rows = [[1, 1.0724643e-16, 0.8, 3.0e-33, -0.0, -1.347e-14, 1e-13],
            [2, 0.6, -0.0, 0.99, 4.2e-54, 120.0, 2e-12]]
    got = table_shown(Table(cols, rows)).rows
    assert got[0] == [1, 0.0, 0.8, 0.0, 0.0, 0.0, 1e-13]
    assert got[1] == [2, 0.6, 0.0, 0.99, 0.0, 120.0, 2e-12]
    assert all(str(x) != "-0.0" for r in got for x in r)


def test_the_console_line_of_a_static_part_shows_round_off_of_its_total_as_0():
    """A response's printed static part (the trial saw ``[7.2e-13 ...] N``): a mean below
    the round-off floor of the total's largest sample is printed 0; the means above it
    as computed. The floor counts that scale (round_off_zeroed's ``scale``)."""
    assert round_off_zeroed([1e-13, 3.0], scale=400.0).tolist() == [0.0, 3.0]
    assert round_off_zeroed([1e-13, 3e-13]).tolist() == [1e-13, 3e-13]   # own scale only
    data = study_view("paper-engine-forced-study", "response")
    data["analysis"].update(intervals=16, degree=3)
    r = enginemount.run(parse_problem(data))
    mf, _ = r.response.forces.mean_total()
    scale = np.abs(r.response.forces.total_force).max()
    assert any(0 < abs(x) < ROUND_OFF * scale for x in mf)       # round-off, not 0
    line = next(x for x in r.lines() if "static part" in x)
    printed = [float(x) for x in line.split("total force mean [")[1].split("]")[0].split()]
    for computed, shown in zip(mf, printed, strict=True):
        if abs(computed) < ROUND_OFF * scale:
            assert shown == 0.0
        else:
            assert shown == pytest.approx(computed, rel=1e-3)
