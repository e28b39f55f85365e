"""Every analysis kind through the command line on small versions of bundled problems,
checked against an independent computation of the same quantity."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from enginemount.cli import main
from enginemount.monodromy.driver import floquet
from enginemount.preparation.model import model_for
from enginemount.problem import load_problem
from fixtures import study_view

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def small(name: str, tmp_path: Path, **analysis) -> Path:
    """Bundled problem ``name`` (``study/analysis`` for an analysis of a study) with the
    analysis keys ``analysis`` replaced."""
    if "/" in name:
        data = study_view(*name.split("/"))
    else:
        data = load_problem(PROBLEMS / f"{name}.yaml").source
    data["analysis"].update(analysis)
    path = tmp_path / f"{name.replace('/', '-')}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_chart_through_the_cli(tmp_path):
    f = small("figure6", tmp_path, x={"parameter": "delta", "start": 0.5, "stop": 1.5, "num": 3},
              y={"parameter": "eps", "start": -0.5, "stop": 0.5, "num": 2})
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out), "--no-progress", "--workers", "1"]) == 0
    s = json.loads((out / "summary.json").read_text())
    j = np.array(s["instability_factor"])
    assert j.shape == (2, 3)
    # independently: each point's own floquet() call on the SDOF model
    problem = load_problem(f)
    model = model_for(problem)
    for iy, eps in enumerate((-0.5, 0.5)):
        for ix, delta in enumerate((0.5, 1.0, 1.5)):
            r = floquet(model.system(model.values({"delta": delta, "eps": eps})),
                        accuracy=problem.analysis.accuracy)
            assert j[iy, ix] == pytest.approx(r.instability_factor, abs=1e-6)
    with open(out / "chart.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 6 and {"delta_dimless", "eps_dimless"} <= set(rows[0])
    assert (out / "chart.png").stat().st_size > 1000


def test_time_history_through_the_cli(tmp_path):
    f = small("figure8", tmp_path, duration_s=0.5)
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    with open(out / "time_history.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert s["samples"] == len(rows) and float(rows[-1]["t_s"]) >= 0.5
    # after whole periods the state is X(T)^k x0, from an independent monodromy
    problem = load_problem(f)
    model = model_for(problem)
    system = model.system(model.values({"speed_hz": problem.analysis.speed_hz}))
    fl = floquet(system, steps=s["steps_per_period"], method="rk4")
    x0 = np.r_[problem.analysis.initial.q, problem.analysis.initial.qdot]
    k = s["steps_per_period"]
    row = rows[k]
    x = np.array([float(v) for c, v in row.items() if c != "t_s"])
    np.testing.assert_allclose(x, fl.monodromy @ x0, rtol=1e-9, atol=1e-12)
    assert (out / "time_history.png").stat().st_size > 1000


def test_two_formulations_keep_their_labels(tmp_path):
    """Each joined series carries the label of the formulation that computed it."""
    speeds = [5.3, 5.5]
    f = small("paper-engine-study/figure7-compare", tmp_path, speeds_hz=speeds,
              series=[{"label": "eps = 1/3",
                       "set": {"engine.crankshaft.inertia.zz": 5666.666667}}])
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out), "--workers", "1"]) == 0
    s = json.loads((out / "summary.json").read_text())
    problem = load_problem(f)
    seen = set()
    for series in s["series"]:
        name = series["formulation"]
        assert series["label"] == f"eps = 1/3 ({name})"
        model = model_for(problem, name)
        for speed, j in zip(speeds, series["instability_factor"], strict=True):
            v = model.values({"engine.crankshaft.inertia.zz": 5666.666667, "speed_hz": speed})
            r = floquet(model.system(v), accuracy=1e-6)
            assert j == pytest.approx(r.instability_factor, abs=1e-5)
        seen.add(name)
    assert seen == {"paper", "consistent"}
    # the two formulations differ here (paper unstable at 5.5 Hz), so a swap is seen
    js = {d["formulation"]: d["instability_factor"] for d in s["series"]}
    assert abs(js["paper"][1] - js["consistent"][1]) > 1e-3


def test_floquet_frequencies_unwrap_to_the_natural_frequencies():
    """Multipliers exp(+-i 2 pi f_n / f) of a constant system: the Campbell diagram's
    frequencies are f_n at every speed, and the growth rates ln|b| f."""
    from enginemount.analyses.sweep import SweepResult

    speeds = np.linspace(0.7, 9.0, 40)
    fn = np.array([1.3, 4.1, 6.6])
    decay = 0.02
    b = np.concatenate([np.exp((-decay + 2j * np.pi * fn[None, :]) / speeds[:, None]),
                        np.exp((-decay - 2j * np.pi * fn[None, :]) / speeds[:, None])], axis=1)
    z = np.zeros((1, speeds.size))
    res = SweepResult(speeds, ("a",), z + 1, z, z, z.astype(int), z.astype(bool),
                      z.astype(bool), (None,), b[None])
    nu, growth = res.floquet_frequencies(0, fn)
    np.testing.assert_allclose(np.sort(nu, axis=1), np.tile(fn, (speeds.size, 1)), rtol=1e-10)
    np.testing.assert_allclose(growth, -decay, rtol=1e-12)


def test_sweep_writes_a_campbell_diagram(tmp_path):
    f = small("paper-engine-study/figure7", tmp_path,
              speeds_hz={"start": 5.2, "stop": 5.5, "step": 0.1})
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out), "--workers", "1"]) == 0
    assert (out / "campbell.png").stat().st_size > 1000
