"""A swept ``response`` (``speeds_hz``) and ``compare`` over speed: the transmitted force
of each mount by engine order against speed, as ``orders_by_speed.csv`` and a figure of
per-mount panels. The CSV is checked against independent ``response_at`` calls, one per
speed."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from enginemount.analyses.forced import response_options
from enginemount.analyses.runner import run_problem
from enginemount.cli import main
from enginemount.preparation.model import model_for
from enginemount.problem import load_problem
from enginemount.report.plotting import dominant_orders
from enginemount.response.forced import response_at
from fixtures import study_view

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
SPEEDS = [6.0, 9.0, 20.0]


def _problem(tmp_path: Path, **analysis) -> Path:
    """The single-cylinder engine of ``problems/single-cylinder-study.yaml`` with a response
    analysis (the study's view of its analysis ``compare``, ``analysis:`` replaced)."""
    data = study_view("single-cylinder-study", "compare")
    data["analysis"] = {"kind": "response", "intervals": 12, "degree": 3} | analysis
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    path = _problem(tmp_path_factory.mktemp("sweep"), speeds_hz=SPEEDS)
    problem = load_problem(path)
    return problem, run_problem(problem)


def _visible_axes(fig):
    return [a for a in fig.axes if a.get_visible()]


def test_swept_response_table_equals_per_speed_response_at(swept):
    problem, result = swept
    spec = problem.analysis
    model = model_for(problem)
    table = result.tables()["orders_by_speed"]
    nm = 4
    cols = list(table.columns)
    assert cols[:2] == ["speed_hz", "order"] and "model" not in cols
    assert cols[2:8] == ["mount1_x_N", "mount1_y_N", "mount1_z_N", "mount1_phase_x_deg",
                         "mount1_phase_y_deg", "mount1_phase_z_deg"]
    assert len(cols) == 2 + 6 * nm
    rows = np.array(table.rows, dtype=float)
    for f in SPEEDS:
        ref = response_at(model, f, spec.method, spec.orders, spec.accuracy,
                          problem.revolutions, **response_options(spec)).forces
        mine = rows[rows[:, 0] == f]
        n_orders = ref.mount_orders.shape[-1]
        assert mine.shape[0] == n_orders
        np.testing.assert_array_equal(mine[:, 1], ref.order_values[:n_orders])
        for m in range(nm):
            block = mine[:, 2 + 6 * m: 8 + 6 * m]
            np.testing.assert_array_equal(block[:, :3], ref.mount_orders[m].T)
            np.testing.assert_array_equal(block[:, 3:], ref.mount_order_phases[m].T)


def test_swept_response_summary_and_detail_speed(swept):
    problem, result = swept
    s = result.summary()
    assert s["speeds_hz"] == SPEEDS and len(s["per_speed"]) == len(SPEEDS)
    rms = [np.linalg.norm(p["total_force_rms_N"]) for p in s["per_speed"]]
    assert s["detail_speed_hz"] == SPEEDS[int(np.argmax(rms))]
    assert s["error_estimate"] == max(p["error_estimate"] for p in s["per_speed"])
    by_speed = result.tables()["response_by_speed"]
    assert [r[0] for r in by_speed.rows] == SPEEDS
    assert result.lines()[0].startswith("periodic response at 3 speeds, 6 Hz to 20 Hz")


def test_swept_response_figure_has_one_panel_per_mount_and_a_line_per_dominant_order(swept):
    _, result = swept
    orders = dominant_orders(result.sweep)
    # independently: the orders whose largest mount-force norm reaches 1 % of the largest
    amp = np.array([[np.linalg.norm(r.forces.mount_orders[:, :, k], axis=1).max()
                     for k in range(r.forces.mount_orders.shape[-1])] for r in result.sweep])
    peak = amp.max(axis=0)
    values = result.sweep[0].forces.order_values[:peak.size]
    strong = [v for v, a in zip(values, peak, strict=True) if v > 0 and a >= 1e-2 * peak.max()]
    expected = sorted(sorted(strong, key=lambda v: -peak[list(values).index(v)])[:4])
    assert orders == expected and 1.0 in orders
    fig = result.figures()["orders_by_speed"]
    panels = _visible_axes(fig)
    assert len(panels) == 4
    for a in panels:
        assert len(a.get_lines()) == len(orders)
        assert a.get_ylabel().endswith("(N)")
        np.testing.assert_array_equal(a.get_lines()[0].get_xdata(), SPEEDS)
    assert panels[-1].get_xlabel() == "speed (Hz)"
    assert "single-cylinder-study" in fig.get_suptitle()
    assert "(consistent)" in fig.get_suptitle()


def test_compare_figure_uses_the_dominant_orders_of_both_models(tmp_path):
    data = study_view("single-cylinder-study", "compare")
    data["analysis"].update({"speeds_hz": [6.0, 20.0], "intervals": 12, "degree": 3})
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    result = run_problem(load_problem(path))
    orders = dominant_orders(result.compare.varying)
    panels = _visible_axes(result.figures()["orders_by_speed"])
    assert len(panels) == 4
    assert all(len(a.get_lines()) == 2 * len(orders) for a in panels)
    assert "model" in result.tables()["orders_by_speed"].columns


def test_swept_response_through_the_cli(tmp_path):
    path = _problem(tmp_path, speeds_hz={"start": 8.0, "stop": 10.0, "step": 1.0})
    out = tmp_path / "o"
    assert main(["run", str(path), "--out", str(out)]) == 0
    with open(out / "orders_by_speed.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert sorted({float(r["speed_hz"]) for r in rows}) == [8.0, 9.0, 10.0]
    s = json.loads((out / "summary.json").read_text())
    assert s["speeds_hz"] == [8.0, 9.0, 10.0]
    page = (out / "report.html").read_text()
    assert "orders_by_speed.png" in page and "orders_by_speed.csv" in page
    assert (out / "orders_by_speed.png").stat().st_size > 1000


def test_single_speed_response_is_unchanged(tmp_path):
    result = run_problem(load_problem(_problem(tmp_path, speed_hz=9.0)))
    assert not result.sweep
    assert "per_speed" not in result.summary() and result.summary()["speed_hz"] == 9.0
    assert set(result.tables()) == {"response", "forces", "orders"}
    assert set(result.figures()) == {"forces", "orders"}


@pytest.mark.parametrize(("analysis", "where", "words"), [
    ({}, "analysis.speed_hz", "missing required key"),
    ({"speed_hz": 9.0, "speeds_hz": [8.0, 9.0]}, "analysis.speeds_hz", "not both"),
    ({"speeds_hz": []}, "analysis.speeds_hz", "must not be empty"),
    ({"speeds_hz": {"start": 9.0, "stop": 8.0, "step": 1.0}}, "analysis.speeds_hz", "stop"),
    ({"speeds_hz": [8.0, -1.0]}, "analysis.speeds_hz[1]", "> 0"),
])
def test_bad_swept_response_is_exit_2_naming_the_key(tmp_path, capsys, analysis, where, words):
    path = _problem(tmp_path, **analysis)
    out = tmp_path / "o"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and where in err and words in err, err
    assert not out.exists()


def test_the_printed_speeds_are_in_the_unit_typed(tmp_path):
    """Speeds typed in rpm are printed in rpm (as the balance kind's are)."""
    path = _problem(tmp_path, speeds_hz=["360 rpm", "540 rpm"])
    result = run_problem(load_problem(path))
    assert result.lines()[0].startswith("periodic response at 2 speeds, 360 rpm to 540 rpm")
    assert " Hz" not in result.lines()[1]
