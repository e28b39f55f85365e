"""Issue 24 item 6: numbers back in the unit the user typed (messages, optimized.yaml),
and warnings the user can act on (a speed typed in rpm, the mean piston speed, isolation
of the excited orders only, the harmonic-balance truncation, the all-stable chart)."""

import copy
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from enginemount.errors import ProblemError
from enginemount.preparation.excited import excited_orders
from enginemount.preparation.model import model_for
from enginemount.preparation.plausibility import warnings_for
from enginemount.problem import load_problem, parse_problem
from fixtures import inline4, paper_design, study_view

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"


def source(name: str) -> dict:
    return copy.deepcopy(load_problem(PROBLEMS / f"{name}.yaml").source)


def inline(n: int, speed, kind: str = "response") -> dict:
    """inline4-study's engine (no loads, no load cases) with ``n`` cylinders: n = 4 (throws
    0, 180, 180, 0) or n = 6 (throws 0, 240, 120, 120, 240, 0, the inline-6's
    mirror-symmetric crank)."""
    d = inline4()
    cyl = d["engine"]["cylinders"][0]
    phases = {4: [0, 180, 180, 0], 6: [0, 240, 120, 120, 240, 0]}[n]
    offsets = np.linspace(0.045 * (n - 1), -0.045 * (n - 1), n)
    d["engine"]["cylinders"] = [dict(cyl, offset=float(o), phase_deg=p)
                                for o, p in zip(offsets, phases, strict=True)]
    d["analysis"] = {"kind": kind, "speed_hz": speed}
    return d


def warnings_of(data: dict) -> list[str]:
    problem = parse_problem(data)
    return warnings_for(problem, model_for(problem))


# --- speeds ----------------------------------------------------------------------------

def test_a_speed_typed_in_rpm_is_not_taken_for_rpm_typed_as_hz():
    """100000 rpm was rpm: no 'was it meant in rpm?'; the mean piston speed 4 r n of the
    86 mm stroke at 1666.67 rev/s (286.7 m/s) is warned, in the unit typed."""
    w = warnings_of(inline(4, "100000 rpm"))
    assert not [x for x in w if "meant in rpm" in x]
    piston = [x for x in w if x.startswith("mean piston speed")]
    v = 4 * 0.043 * 100000 / 60
    assert piston == [f"mean piston speed {v:.3g} m/s at 100000 rpm (stroke 86 mm) is above "
                      f"25 m/s, more than any engine reaches: is the speed or the crank "
                      f"radius right?"]


def test_a_plain_number_above_400_hz_still_asks_about_rpm_and_a_sane_speed_is_quiet():
    w = warnings_of(inline(4, 3000))
    assert any("was it meant in rpm? (3000 rpm = 50 Hz; write '3000 rpm'" in x for x in w)
    assert any(x.startswith("mean piston speed 516 m/s at 3000 Hz") for x in w)
    w = warnings_of(inline(4, "6000 rpm"))           # 17.2 m/s: an ordinary engine
    assert not [x for x in w if "piston speed" in x or "rpm?" in x]


# --- isolation of the excited orders ---------------------------------------------------

def test_excited_orders_of_an_inline_4_and_an_inline_6():
    """Closed forms of the slider-crank shaking forces: an inline-4 (throws 0, 180, 180,
    0) cancels every odd order and keeps 2, 4, ...; the mirror-symmetric inline-6 cancels
    every order that is not a multiple of 6 (the sum of cos(k (g + phi_i)) over its
    throws 0, 120, 240 vanishes unless 3 divides k, the piston has even orders only)."""
    for n, want in ((4, [2, 4, 6, 8]), (6, [6, 12])):
        problem = parse_problem(inline(n, 10.0))
        model = model_for(problem)
        got = excited_orders(model, model.values(), 1, 0.3)
        assert got[:len(want)].tolist() == want


def test_no_isolation_is_warned_against_the_lowest_excited_order():
    """At 600 rpm (10 Hz) the inline-4's first excited order is 2 (20 Hz, above its
    highest mode, about 14 Hz: isolated); at 5 Hz order 2 is at 10 Hz, below it: warned,
    naming the order. The inline-6 at 10 Hz excites order 6 first (60 Hz): no warning,
    though the first order (10 Hz) is below its modes."""
    assert not [x for x in warnings_of(inline(4, "600 rpm")) if "no isolation" in x]
    w = [x for x in warnings_of(inline(4, 5.0)) if "no isolation" in x]
    assert len(w) == 1 and "lowest excited order (2 at the lowest speed 5 Hz: 10 Hz)" in w[0]
    w = [x for x in warnings_of(inline(6, "300 rpm")) if "no isolation" in x]
    assert w == []


# --- messages in the unit typed --------------------------------------------------------

def test_a_negative_step_in_rpm_is_reported_in_rpm():
    d = study_view("inline4-study", "response")
    d["analysis"]["speeds_hz"] = {"start": "1000 rpm", "stop": "3000 rpm", "step": "-40 rpm"}
    with pytest.raises(ProblemError, match=r"^analysis\.speeds_hz\.step: must be > 0\.0, "
                                           r"got -40 rpm$"):
        parse_problem(d)
    d["analysis"]["speeds_hz"]["step"] = -0.5        # a plain number is in Hz: as it was
    with pytest.raises(ProblemError, match=r"step: must be > 0\.0, got -0\.5$"):
        parse_problem(d)


def test_design_bounds_are_reported_in_the_units_typed():
    d = source("inline4-optimize")
    d["analysis"]["design"][0].update(lower="50 N/mm", upper="500 N/mm", start="40 N/mm")
    with pytest.raises(ProblemError, match=r"design\[0\]\.start: must lie in \[50 N/mm, "
                                           r"500 N/mm\], got 40 N/mm$"):
        parse_problem(d)
    d["analysis"]["design"][0].update(lower=5e4, upper="0.04 N/mm", start=1e5)
    with pytest.raises(ProblemError, match=r"design\[0\]\.upper: must be > lower \(50000 "
                                           r"N/m\), got 0\.04 N/mm$"):
        parse_problem(d)


def test_optimized_yaml_keeps_the_units_typed():
    """An optimum written back where the user typed N/mm (and N s/mm, and a start in
    N/mm) stays in those units, and reads back as the same SI values; plain numbers stay
    plain."""
    from enginemount.analyses.optimize import optimized_data
    from enginemount.design.spec import design_problem

    d = source("inline4-optimize")
    d["mounts"][0]["stiffness"]["x"] = "120 N/mm"
    d["mounts"][0]["damping"]["x"] = "0.001 N*s/mm"
    d["analysis"]["design"][0].update(lower="50 N/mm", upper="500 N/mm", start="120 N/mm")
    problem = parse_problem(d)
    design = design_problem(problem.analysis).design
    optimum = np.array([v.start for v in design]) * 1.5
    out = optimized_data(problem, optimum, design)
    assert out["mounts"][0]["stiffness"]["x"] == "180 N/mm"
    assert out["mounts"][0]["damping"]["x"] == "0.0015 N*s/mm"
    assert out["analysis"]["design"][0]["start"] == "180 N/mm"
    assert out["mounts"][0]["stiffness"]["y"] == pytest.approx(1.5 * 0.9e5, rel=1e-12)
    again = parse_problem(out)
    got = again.plant.mount_list()[0]
    assert float(got.stiffness.x) == pytest.approx(1.8e5, rel=1e-12)
    assert float(got.damping.x) == pytest.approx(1.5, rel=1e-12)


def test_tables_of_speeds_typed_in_rpm_carry_them_in_rpm_beside_hz(tmp_path, capsys):
    """A sweep typed in rpm writes a last column speed_rpm = 60 speed_hz (rad/s:
    speed_rad_per_s = 2 pi speed_hz), every other column in its place; typed in Hz, no
    such column."""
    import csv

    from enginemount.cli import main

    cases = ((["300 rpm", "318 rpm", "330 rpm"], "speed_rpm", 60.0),
             (["31.41592653589793 rad/s", "33.3008821280518 rad/s", "34.55751918948773 rad/s"],
              "speed_rad_per_s", 2 * np.pi),
             ([5.0, 5.3, 5.5], None, None))
    plain, headers = None, []
    for typed, column, factor in cases:
        d = study_view("paper-engine-study", "table2-example2")
        d["analysis"] = {"kind": "sweep", "speeds_hz": typed, "accuracy": 1e-6}
        d["name"] = f"typed-{column}"
        path = tmp_path / f"{d['name']}.yaml"
        path.write_text(__import__("yaml").safe_dump(d))
        folder = tmp_path / d["name"]
        assert main(["run", str(path), "--out", str(folder), "--no-progress"]) == 0
        out = capsys.readouterr().out
        with open(folder / "sweep.csv") as fh:
            header, *rows = list(csv.reader(fh))
        hz = [float(r[header.index("speed_hz")]) for r in rows]
        assert hz == pytest.approx([5.0, 5.3, 5.5], rel=1e-12)
        if column is None:
            plain = header
            assert not [c for c in header if c.startswith("speed_") and c != "speed_hz"]
            continue
        assert header[-1] == column
        headers.append(header[:-1])
        got = [float(r[-1]) for r in rows]                 # to 12 significant digits
        assert got == pytest.approx([factor * f for f in hz], rel=1e-11)
        assert column in (folder / "report.html").read_text()
        if column == "speed_rpm":                     # the console in rpm too
            assert "300 rpm to 330 rpm" in out and "rpm]; peak j" in out
            assert "] Hz" not in out
    assert headers == [plain, plain]                  # every other column in its place


# --- figures and docs ------------------------------------------------------------------

def _chart(j):
    j = np.asarray(j, dtype=float)
    return SimpleNamespace(x=np.arange(j.shape[1], dtype=float),
                           y=np.arange(j.shape[0], dtype=float), instability_factor=j,
                           unstable=j > 1 + 1e-7, x_name="speed_hz", x_unit="Hz",
                           y_name="delta", y_unit="1")


def test_an_all_stable_chart_says_so_instead_of_a_colour_bar_over_one_value():
    from enginemount.report.plotting import plot_chart

    fig = plot_chart(_chart(np.ones((4, 5)) + 1e-9 * np.arange(20).reshape(4, 5)))
    assert len(fig.axes) == 1                                   # no colour bar
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert texts == ["stable at every point: j = 1 within round-off (undamped)"]
    # damped and stable everywhere: the margin 1 - j on its own colour scale, no offset
    fig = plot_chart(_chart(0.99 - 0.001 * np.arange(20).reshape(4, 5)))
    assert len(fig.axes) == 2 and not fig.axes[0].texts
    assert fig.axes[1].get_ylabel() == "stability margin 1 - j (dimensionless)"
    fig.canvas.draw()
    assert fig.axes[1].yaxis.get_offset_text().get_text() == ""
    lo, hi = fig.axes[0].collections[0].get_clim()
    assert abs(lo - 0.01) <= 1e-12 and abs(hi - 0.029) <= 1e-12
    fig = plot_chart(_chart(np.r_[np.ones(10), 1.02 + 0.01 * np.arange(10)].reshape(4, 5)))
    assert len(fig.axes) == 2
    fig.canvas.draw()
    assert fig.axes[1].yaxis.get_offset_text().get_text() == ""


def test_the_docs_no_longer_say_optimize_refuses_four_stroke_engines():
    text = " ".join((ROOT / "docs" / "forced-response.md").read_text().split())
    assert "refuses a four-stroke" not in text
    assert "`optimize` takes a four-stroke cycle too" in text
    d = paper_design()                      # and it does: the nominal design is accepted
    d["engine"]["cycle"] = "four_stroke"
    assert parse_problem(d).revolutions == 2


# --- harmonic balance ------------------------------------------------------------------

def test_the_truncation_warning_only_where_a_key_changes_it():
    """At an accuracy no truncation reaches (1e-300), the adaptive loop stops at its cap
    and says nothing (the estimate is still reported); a given harmonics below the
    maximum is warned, with the remedy. (The harmonic balance alone, with the
    multipliers given: the verdicts are not what is tested.)"""
    from enginemount.response.forced import over_revolutions
    from enginemount.response.harmonic import harmonic_balance
    from test_harmonic import lossy_mounts, small_engine

    problem = small_engine(lossy_mounts())
    model = model_for(problem)
    values = model.values({"speed_hz": 25.0})
    system = over_revolutions(model.system(values), 2)
    mounts = model.parameters.describe(values).mount_list()
    b = np.full(12, 0.5 + 0j)
    quiet = harmonic_balance(system, mounts, 2, multipliers=b, accuracy=1e-300)
    assert quiet.error_estimate > 1e-300 and quiet.resolution == {"harmonics": 96}
    assert not [w for w in quiet.warnings if w.startswith("harmonic balance: truncation")]
    given = harmonic_balance(system, mounts, 2, harmonics=4, multipliers=b, accuracy=1e-300)
    hb = [w for w in given.warnings if w.startswith("harmonic balance: truncation")]
    assert len(hb) == 1 and "analysis.harmonics = 4 set the truncation; give more, at " \
                            "most 128" in hb[0]


def test_a_chart_axis_over_speed_is_named_speed_hz_once_and_gains_its_typed_column():
    """A chart's axis column carries its unit suffix once (speed_hz, not speed_hz_hz), so
    that a chart over speeds typed in rpm gains speed_rpm like every other table."""
    from enginemount.analyses.chart import axis_column
    from enginemount.report.tables import Table, with_typed_speeds

    assert axis_column("speed_hz", "Hz") == "speed_hz"
    assert axis_column("mounts.symmetric.stiffness.z", "N/m") == \
        "mounts.symmetric.stiffness.z_N_per_m"
    t = with_typed_speeds(Table(("speed_hz", "delta_dimless"), [[5.0, 0.1]]), "rpm")
    assert t.columns == ("speed_hz", "delta_dimless", "speed_rpm") and t.rows[0][2] == 300.0
    # a grid's Hz carry 12 decimals: 800 rpm is 13.333333333333 Hz, shown as 800 rpm; a row
    # without a speed (a sensitivity of a mode, typed in rpm: it crashed) is left empty
    t = with_typed_speeds(Table(("speed_hz", "x"), [[13.333333333333, 1], ["", 2],
                                                    [None, 3]]), "rpm")
    assert [r[-1] for r in t.rows] == [800.0, None, None]


def test_a_sensitivity_with_speeds_typed_in_rpm_runs_and_writes_them_in_rpm(tmp_path):
    """The trial's crash: kind: sensitivity with speeds_hz in rpm (exit 1, a TypeError in
    the typed-speed column) now writes sensitivity.csv with speed_rpm = 60 speed_hz."""
    import csv

    import yaml as _yaml

    from enginemount.cli import main

    d = study_view("inline4-near-tongue-study", "sensitivity", drop=("tolerances",))
    d["analysis"].update(speeds_hz=["495 rpm"], parameters=["engine.frame.mass"])
    d["analysis"].pop("response_speeds_hz", None)
    d["analysis"]["outputs"] = ["instability_factor", "modes"]
    path = tmp_path / "sens.yaml"
    path.write_text(_yaml.safe_dump(d))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 0
    with open(tmp_path / "out" / "sensitivity.csv") as fh:
        rows = list(csv.DictReader(fh))
    j = [r for r in rows if r["output"] == "instability_factor"]
    assert j and all(float(r["speed_rpm"]) == 495.0 for r in j)
    assert all(float(r["speed_hz"]) == pytest.approx(8.25, rel=1e-12) for r in j)
