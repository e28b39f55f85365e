"""Quantities as "VALUE UNIT" strings: SI inside, rpm counted in revolutions."""

import math
import re

import pytest

from enginemount.cli import main
from enginemount.errors import ProblemError
from enginemount.problem.units import parse_quantity, to_si, unit_of_parameter


@pytest.mark.parametrize("text, unit, want", [
    ("1800 rpm", "Hz", 30.0),                 # not 188.5: a revolution is not 2 pi Hz
    ("30 Hz", "Hz", 30.0),
    ("2 rps", "Hz", 2.0),
    ("1800 1/min", "Hz", 30.0),
    ("62.83185307179586 rad/s", "Hz", 10.0),
    ("150 N/mm", "N / m", 1.5e5),
    ("12 mm", "m", 0.012),
    ("1.2 t", "kg", 1200.0),
    ("3 kg cm^2", "kg * m ** 2", 3e-4),
    ("0.5 rad", "deg", math.degrees(0.5)),
    ("90 deg", "deg", 90.0),
    ("200 N m", "N * m", 200.0),
    ("0.3 kN s/m", "N * s / m", 300.0),
])
def test_quantities_in_si(text, unit, want):
    assert parse_quantity(text, unit, "x", "k") == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("text, unit, what, match", [
    ("12 mm", "Hz", "speed", r"k: expected a speed \(Hz\), got '12 mm', which is \[length\]"),
    ("150 N", "N / m", "stiffness", r"expected a stiffness \(N/m\)"),
    ("5 furlongz", "m", "length",
     r"must be a number, or 'VALUE UNIT' such as '12 mm'; cannot read '5 furlongz'"),
    ("", "m", "length", r"cannot read"),
])
def test_wrong_units_name_the_key(text, unit, what, match):
    with pytest.raises(ProblemError, match=match):
        parse_quantity(text, unit, what, "k")


def test_a_problem_with_units_equals_the_si_one():
    si = {"analysis": {"kind": "sweep", "speeds_hz": {"start": 10.0, "stop": 20.0, "step": 5.0},
                       "series": [{"label": "a", "set": {"mounts[0].stiffness.z": 1.5e5}}]},
          "mounts": [{"position": [0.1, 0.0, -0.05], "stiffness": {"x": 1e5, "y": 1e5,
                                                                    "z": 2e5}}]}
    units = {"analysis": {"kind": "sweep",
                          "speeds_hz": {"start": "600 rpm", "stop": "1200 rpm",
                                        "step": "300 rpm"},
                          "series": [{"label": "a", "set": {"mounts[0].stiffness.z":
                                                            "150 N/mm"}}]},
             "mounts": [{"position": ["100 mm", 0.0, "-5 cm"],
                         "stiffness": {"x": "100 N/mm", "y": 1e5, "z": "0.2 kN/mm"}}]}
    out = to_si(units)
    assert _close(out, si)


def test_units_on_tied_bounds_frequency_bounds_and_tolerances():
    """Tied design variables take the unit of their parameters; the natural-frequency
    bounds and the sweep's edge tolerance are frequencies (all three were refused as
    'must be a number' before 2026-12-17)."""
    tied = {"parameter": ["mounts[0].stiffness.z", "mounts[1].stiffness.z"],
            "lower": "100 N/mm", "upper": "1 kN/mm", "start": 2.5e5}
    out = to_si({"analysis": {"kind": "optimize", "design": [tied],
                              "natural_frequencies_hz": {"min": "3 Hz", "max": "850 rpm"}},
                 "x": {"edge_tolerance_hz": "0.06 rpm"}})
    d = out["analysis"]["design"][0]
    assert (d["lower"], d["upper"], d["start"]) == pytest.approx((1e5, 1e6, 2.5e5), rel=1e-12)
    assert out["analysis"]["natural_frequencies_hz"] == pytest.approx({"min": 3.0,
                                                                       "max": 850 / 60})
    assert out["x"]["edge_tolerance_hz"] == pytest.approx(0.001, rel=1e-12)
    mixed = dict(tied, parameter=["mounts[0].stiffness.z", "engine.frame.mass"])
    with pytest.raises(ProblemError, match=r"analysis.design\[0\].parameter: tied parameters "
                                           r"must share one unit: 'mounts\[0\].stiffness.z' "
                                           r"is N/m, 'engine.frame.mass' is kg"):
        to_si({"analysis": {"design": [mixed]}})


def _close(a, b):
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        return all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return all(_close(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float):
        assert a == pytest.approx(b, rel=1e-12)
        return True
    assert a == b
    return True


def test_parameter_units_come_from_their_keys():
    assert unit_of_parameter("mounts[2].stiffness.z")[0] == "N / m"
    assert unit_of_parameter("engine.crankshaft.inertia.zz")[0] == "kg * m ** 2"
    assert unit_of_parameter("speed_hz")[0] == "Hz"
    assert unit_of_parameter("delta") is None


def test_wrong_dimension_through_the_cli(tmp_path, capsys):
    from fixtures import study_file

    f = study_file(tmp_path, "table2-example1-study", "table2-example1",
                   lambda d: d["analysis"].update(speed_hz="5.5 kg"))
    assert main(["run", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "analysis.speed_hz: expected a speed (Hz)" in err[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("parameter, where", [
    ("mounts[0].stifness.z", "analysis.design[0].parameter"),
    (["mounts[0].stiffness.z", "mounts[1].stifness.z"], "analysis.design[0].parameter"),
])
def test_a_misspelt_parameter_with_unit_bounds_is_named_as_misspelt(parameter, where):
    """Its bounds' unit cannot be known, but the misspelling is the mistake to name (it
    was 'expected a dimensionless number, got 60 N/mm' on the bound)."""
    d = {"parameter": parameter, "lower": "60 N/mm", "upper": "400 N/mm", "start": 1.8e5}
    if isinstance(parameter, list):
        d = dict(d, parameter=list(reversed(parameter)))
    with pytest.raises(ProblemError, match=re.escape(where) + r": unknown parameter "
                       r"'mounts\[\d\]\.stifness\.z': 'stifness' is not a key of a "
                       r"quantity; did you mean 'stiffness'\?"):
        to_si({"analysis": {"kind": "optimize", "design": [d]}})
    # a dimensionless parameter given a unit keeps the unit message
    with pytest.raises(ProblemError, match=r"analysis\.design\[0\]\.lower: expected a "
                                           r"dimensionless number"):
        to_si({"analysis": {"design": [dict(d, parameter="mounts[0].loss_factor.z")]}})


def test_acceleration_in_g_says_so_for_a_unit_string():
    with pytest.raises(ProblemError, match=r"load_cases\[0\]\.acceleration_g: is in g, "
                                           r"multiples of the standard gravity"):
        to_si({"load_cases": [{"name": "brake", "acceleration_g": ["-8 m/s^2", 0, 0]}]})
