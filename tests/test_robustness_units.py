"""``kind: robustness`` reports a parameter in the unit the user typed at its key (issue
25, "units as everywhere"): the tolerances of ``summary.json`` and the report page, and
the drawn columns of ``samples.csv``, against the SI run of the same problem converted by
hand factors (1 N/mm = 1000 N/m, 1 mm = 1e-3 m, 1 g = 1e-3 kg); the SI-typed problem
reports SI, and the speeds typed in rpm show in rpm where they are shown."""

from __future__ import annotations

import copy
import csv
from pathlib import Path

import numpy as np
import pytest

import enginemount
from enginemount.problem import parse_problem
from enginemount.problem.dump import parameter_unit
from enginemount.uncertainty.scalars import Scalar
from fixtures import study_view

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = study_view("inline4-near-tongue-study", "robustness")

#: SI value of one typed unit, by hand.
TO_SI = {"N/mm": 1e3, "mm": 1e-3, "g": 1e-3}


def _typed(data: dict) -> dict:
    """The same problem with mount 0's rates in N/mm, mount 1's position in mm and the
    frame's mass in g (the other values left in SI)."""
    out = copy.deepcopy(data)
    m0, m1 = out["mounts"][0], out["mounts"][1]
    m0["stiffness"] = {a: f"{v / 1e3!r} N/mm" for a, v in m0["stiffness"].items()}
    m1["position"] = [f"{1e3 * v!r} mm" for v in m1["position"]]
    out["engine"]["frame"]["mass"] = f"{1e3 * out['engine']['frame']['mass']!r} g"
    return out


@pytest.fixture(scope="module")
def runs():
    base = copy.deepcopy(BUNDLED)
    base["analysis"] = {"kind": "robustness", "speeds_hz": [8.5], "samples": 8,
                        "seed": 2, "outputs": ["modes"], "sobol_samples": 0}
    si = enginemount.run(parse_problem(base), workers=1, progress=False)
    typed = enginemount.run(parse_problem(_typed(base)), workers=1, progress=False)
    return si, typed


def _expected_unit(name: str) -> str | None:
    if name.startswith("mounts[0].stiffness."):
        return "N/mm"
    if name.startswith("mounts[1].position."):
        return "mm"
    if name == "engine.frame.mass":
        return "g"
    return None


def test_the_tolerances_are_in_the_units_typed(runs):
    si, typed = runs
    a, b = si.summary()["tolerances"], typed.summary()["tolerances"]
    assert [r["parameter"] for r in a] == [r["parameter"] for r in b]
    seen = set()
    for x, y in zip(a, b, strict=True):
        unit = _expected_unit(x["parameter"])
        if unit is None:
            assert y["unit"] == x["unit"] and y["input"] == x["input"]
            for k in ("nominal", "tolerance", "low", "high"):
                assert y[k] == pytest.approx(x[k], rel=1e-12)
            continue
        seen.add(unit)
        assert y["unit"] == unit and x["unit"] != unit
        for k in ("nominal", "tolerance", "low", "high"):
            assert TO_SI[unit] * y[k] == pytest.approx(x[k], rel=1e-12), (x["parameter"], k)
    assert seen == set(TO_SI)          # each typed unit is drawn by some tolerance


def test_the_si_problem_reports_si(runs):
    si, _ = runs
    for row, t in zip(si.summary()["tolerances"], si.tolerances, strict=True):
        assert row["nominal"] == t.nominal and row["tolerance"] == t.half_width
        assert (row["low"], row["high"]) == t.bounds()
        assert row["unit"] in ("N/m", "m", "kg")


def test_samples_csv_names_and_writes_the_typed_units(runs, tmp_path):
    si, typed = runs
    for r, name in ((si, "si"), (typed, "typed")):
        enginemount.write(r, tmp_path / name)
    with open(tmp_path / "si" / "samples.csv") as fh:
        a = list(csv.DictReader(fh))
    with open(tmp_path / "typed" / "samples.csv") as fh:
        b = list(csv.DictReader(fh))
    assert "mounts[0].stiffness.z_N/mm" in b[0] and "mounts[0].stiffness.z_N/m" in a[0]
    assert "mounts[1].position.z_mm" in b[0] and "engine.frame.mass_g" in b[0]
    assert "mounts[2].stiffness.z_N/m" in b[0]             # typed in SI: SI
    for ra, rb in zip(a, b, strict=True):
        assert 1e3 * float(rb["mounts[0].stiffness.z_N/mm"]) == pytest.approx(
            float(ra["mounts[0].stiffness.z_N/m"]), rel=1e-12)
        assert 1e-3 * float(rb["mounts[1].position.z_mm"]) == pytest.approx(
            float(ra["mounts[1].position.z_m"]), rel=1e-12)
        assert 1e-3 * float(rb["engine.frame.mass_g"]) == pytest.approx(
            float(ra["engine.frame.mass_kg"]), rel=1e-12)
        # the outputs are SI whatever was typed, and the same physics
        assert float(rb["mode_frequency[u2]_Hz"]) == pytest.approx(
            float(ra["mode_frequency[u2]_Hz"]), rel=1e-10)
    page = (tmp_path / "typed" / "report.html").read_text()
    assert "<td>mounts[0].stiffness.z</td><td>N/mm</td><td>77</td>" in page


def test_the_drawn_values_in_memory_stay_si(runs):
    si, typed = runs
    np.testing.assert_allclose(typed.drawn, si.drawn, rtol=1e-12)


def test_speeds_typed_in_rpm_show_in_rpm_and_stay_hz_in_the_data():
    data = copy.deepcopy(BUNDLED)
    data["analysis"] = {"kind": "robustness", "speeds_hz": ["495 rpm", "510 rpm"],
                        "response_speeds_hz": ["1800 rpm"], "samples": 4, "seed": 1,
                        "outputs": ["instability_factor"], "sobol_samples": 0}
    r = enginemount.run(parse_problem(data), workers=1, progress=False)
    assert r.layout.speeds_hz == pytest.approx((8.25, 8.5), rel=1e-12)
    assert [row["speed_hz"] for row in r.speed_rows()] == pytest.approx([8.25, 8.5])
    assert r._label(Scalar("force_rms", "N", {"speed_hz": 30.0})) == "force_rms[1800 rpm]"
    assert r.head["speed_unit"] == "rpm"
    assert "instability_factor[8.25 Hz]_1" in r.tables()["samples"].columns


def test_the_one_rule_for_a_parameter_s_unit():
    src = {"mounts": [{"stiffness": {"z": "150 N/mm"}, "position": ["260 mm", 0.2, 0.1]}],
           "engine": {"frame": {"mass": "125 kg"}}}
    assert parameter_unit(src, "mounts[0].stiffness.z") == ("N/mm", pytest.approx(1e-3))
    assert parameter_unit(src, "mounts[0].position.x") == ("mm", pytest.approx(1e3))
    assert parameter_unit(src, "mounts[0].position.y") == ("m", 1.0)
    assert parameter_unit(src, "engine.frame.mass") == ("kg", 1.0)
    assert parameter_unit(src, "mounts[0].stiffness.x") == ("N/m", 1.0)   # not typed
