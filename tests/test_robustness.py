"""``kind: robustness`` (issue 25 item 2): the probability against a direct count on
its own samples recomputed by independent Floquet runs, the nominal row against the
modes, static and response kinds, the same numbers whatever the executor and after a
resume from checkpoints, Sobol' indices against an analytic case, failed samples as
results, and the run through the CLI and the writer."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

import enginemount
from enginemount.analyses.robust_result import unstable_of
from enginemount.analyses.robustness import sample_task
from enginemount.cli import main
from enginemount.execution.blocks import run_blocks
from enginemount.execution.local import LocalExecutor
from enginemount.monodromy.driver import floquet
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.uncertainty.outputs import compute_samples
from enginemount.uncertainty.sampling import saltelli_rows, unit_points
from enginemount.uncertainty.statistics import probability, sobol_indices
from fixtures import study_view

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = study_view("inline4-near-tongue-study", "robustness")
SPEEDS = [8.25, 8.3, 8.35, 8.5, 9.0]


def small(**analysis):
    data = copy.deepcopy(BUNDLED)
    data["analysis"] = {"kind": "robustness", "speeds_hz": SPEEDS, "samples": 16,
                        "seed": 3, **analysis}
    return parse_problem(data)


@pytest.fixture(scope="module")
def run16():
    p = small(response_speeds_hz=[30.0])
    return p, enginemount.run(p, workers=1, progress=False)


def test_the_probability_is_a_direct_count_of_independently_recomputed_samples(run16):
    p, r = run16
    model = model_for(p)
    values = np.repeat(model.values()[None, :], r.samples, axis=0)
    idx = [model.parameters.index(t.parameter) for t in r.tolerances]
    values[:, idx] = r.drawn
    unstable = np.zeros((r.samples, len(SPEEDS)), dtype=bool)
    for i, v in enumerate(values):
        for k, f in enumerate(SPEEDS):
            fl = floquet(model.system(model.parameters.at(v, "speed_hz", f)), accuracy=1e-6)
            assert fl.instability_factor == pytest.approx(r.outputs["j"][i, k], abs=1e-6)
            unstable[i, k] = not fl.stable
    np.testing.assert_array_equal(unstable, unstable_of(r.outputs["j"], r.outputs["error"]))
    s = r.summary()["probability_unstable"]
    count = int(unstable.any(axis=1).sum())
    assert s["count"] == count and s["value"] == count / r.samples
    assert 0 < count < r.samples        # the bundled design is unstable in some draws
    from scipy.stats import binomtest
    ci = binomtest(count, r.samples).proportion_ci(0.95, method="exact")
    assert s["confidence_interval"] == pytest.approx([ci.low, ci.high], rel=1e-12)


def test_the_nominal_row_equals_the_modes_static_and_response_kinds(run16):
    p, r = run16
    base = copy.deepcopy(BUNDLED)
    base.pop("tolerances")
    modes = enginemount.run(parse_problem(base | {"analysis": {"kind": "modes"}}))
    np.testing.assert_allclose(r.nominal["mode_hz"][0],
                               modes.modes.frequency_hz, rtol=1e-10)
    static = enginemount.run(parse_problem(base | {"analysis": {"kind": "static"}}))
    for c, eq in enumerate(static.equilibria):
        np.testing.assert_allclose(r.nominal["static_m"][0, c], eq.deflection, rtol=1e-10,
                                   atol=1e-15)
    resp = enginemount.run(parse_problem(base | {"analysis": {
        "kind": "response", "speed_hz": 30.0, "intervals": 32, "degree": 4}}))
    F, _ = resp.response.forces.rms_total()
    assert r.nominal["force_rms_N"][0, 0] == pytest.approx(np.sqrt((F ** 2).sum()), rel=1e-9)


def test_quantiles_and_tables_are_of_the_samples(run16, tmp_path):
    _, r = run16
    rows = {(q["output"], q.get("mode")): q for q in r.summary()["quantiles"]}
    freq = r.outputs["mode_hz"][:, 0]
    q = rows[("mode_frequency", r.layout.modes[0])]
    assert q["q50"] == pytest.approx(np.median(freq), rel=1e-14)
    assert q["min"] <= q["q05"] <= q["q50"] <= q["q95"] <= q["max"]
    enginemount.write(r, tmp_path / "out")
    out = tmp_path / "out"
    for name in ("summary.json", "samples.csv", "robustness_speeds.csv",
                 "robustness_quantiles.csv", "robustness_speeds.png",
                 "robustness_histograms.png", "report.html"):
        assert (out / name).exists(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["probability_unstable"]["samples"] == 16
    text = (out / "report.html").read_text()
    assert "Stability under the tolerances" in text and "Spread of the outputs" in text


def test_results_do_not_depend_on_the_executor_and_resume_from_checkpoints(tmp_path):
    p = small(outputs=["instability_factor", "modes", "static_deflection"])
    model = model_for(p)
    task = sample_task(p, model)
    from enginemount.uncertainty.sampling import sample_design

    design = sample_design(model, p.tolerances)
    values = design.values(unit_points(12, design.dimension, 5)[:, :design.dimension])
    blocks = [values[i:i + 4] for i in range(0, 12, 4)]
    serial = run_blocks(model, blocks, compute_samples, task)
    with LocalExecutor(2) as ex:
        parallel = run_blocks(model, blocks, compute_samples, task, ex,
                              checkpoint=tmp_path / "ck")
    assert len(list((tmp_path / "ck").glob("*.npz"))) == 3
    resumed = run_blocks(model, blocks, compute_samples, task, checkpoint=tmp_path / "ck")
    for a, b, c in zip(serial, parallel, resumed, strict=True):
        for k in a:
            np.testing.assert_array_equal(a[k], b[k])
            np.testing.assert_array_equal(a[k], c[k])


def test_a_resumed_run_computes_no_finished_block(tmp_path, monkeypatch):
    p = small(outputs=["modes"], samples=8)
    first = enginemount.run(p, workers=1, progress=False, checkpoint=tmp_path / "ck")
    import functools

    import enginemount.uncertainty.montecarlo as mc

    @functools.wraps(compute_samples)       # the same name: the same checkpoint keys
    def never(*_):
        raise AssertionError("a finished block was computed again")

    monkeypatch.setattr(mc, "compute_samples", never)
    again = enginemount.run(p, workers=1, progress=False, checkpoint=tmp_path / "ck")
    np.testing.assert_array_equal(first.outputs["mode_hz"], again.outputs["mode_hz"])


def test_a_sample_that_cannot_be_analysed_is_a_result():
    p = small(outputs=["modes", "static_deflection"])
    model = model_for(p)
    task = sample_task(p, model)
    good = model.values()
    free = good.copy()
    for i in range(4):
        for a in "xyz":
            free[model.parameters.index(f"mounts[{i}].stiffness.{a}")] = 0.0
    out = compute_samples(model, np.stack([good, free]), task)
    assert list(out["failed"]) == [False, True]
    assert "static_deflection" in out["message"][1] and out["message"][0] == ""
    assert np.isnan(out["static_m"][1]).all() and np.isfinite(out["static_m"][0]).all()


def test_sobol_indices_of_an_additive_function_are_its_variance_shares():
    """Y = u1 + 2 u2 + 3 u3 (independent uniforms): S_i = ST_i = a_i^2 / 14."""
    a = np.array([1.0, 2.0, 3.0])
    pts = unit_points(1024, 3, seed=11)
    extra = saltelli_rows(pts, 1024)
    s = sobol_indices("y", ("u1", "u2", "u3"), pts[:, :3] @ a, extra @ a, seed=0)
    np.testing.assert_allclose(s.first, a ** 2 / 14, atol=0.03)
    np.testing.assert_allclose(s.total, a ** 2 / 14, atol=0.03)
    assert [row["input"] for row in s.rows()] == ["u3", "u2", "u1"]


def test_no_event_in_n_draws_has_the_closed_form_clopper_pearson_bound():
    """k = 0: the upper end is 1 - (alpha / 2)^(1/n), about 3.7 / n at 95 %."""
    p = probability(np.zeros(1000, dtype=bool))
    assert p.value == 0 and p.low == 0
    assert p.high == pytest.approx(1 - 0.025 ** (1 / 1000), rel=1e-10)


def test_robustness_through_the_cli(tmp_path, capsys):
    import yaml

    data = copy.deepcopy(BUNDLED)
    data["analysis"] = {"kind": "robustness", "speeds_hz": [8.3, 9.0], "samples": 8,
                        "outputs": ["instability_factor"]}
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress",
                 "--workers", "1"]) == 0
    assert "probability that some speed is unstable" in capsys.readouterr().out


def test_the_monte_carlo_on_a_dask_cluster_equals_the_serial_run():
    """The same samples and outputs, bit for bit, on two Dask workers (``--scheduler``)."""
    distributed = pytest.importorskip("dask.distributed")
    p = small(outputs=["instability_factor", "modes"], samples=12)
    serial = enginemount.run(p, workers=1, progress=False)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    try:
        from enginemount.analyses.runner import run_problem
        from enginemount.execution.context import RunContext

        dask = run_problem(p, RunContext(scheduler=cluster.scheduler_address,
                                         progress=False))
    finally:
        cluster.close()
    np.testing.assert_array_equal(serial.drawn, dask.drawn)
    for k in ("j", "error", "mode_hz", "mode_fraction"):
        np.testing.assert_array_equal(serial.outputs[k], dask.outputs[k])


def test_the_response_speeds_take_units_as_the_speeds_do():
    """``response_speeds_hz: ["1800 rpm"]`` is read as 30 Hz, as ``speeds_hz`` is."""
    typed = small(response_speeds_hz=["1800 rpm", "3000 rpm"],
                  speeds_hz=["495 rpm", "498 rpm"])
    assert typed.analysis.response_speeds_hz == pytest.approx([30.0, 50.0], rel=1e-15)
    assert typed.analysis.speeds_hz == pytest.approx([8.25, 8.3], rel=1e-15)


def test_the_work_limit_counts_the_rows_of_the_sobol_indices():
    """``limits.max_points`` holds for the whole run: the samples and the Saltelli rows
    of the indices (which at most double it by default), each at every speed."""
    data = copy.deepcopy(BUNDLED)
    data["analysis"] = {"kind": "robustness", "speeds_hz": SPEEDS, "samples": 160}
    p = parse_problem({**data, "limits": {"max_points": 160 * len(SPEEDS)}})
    from enginemount.analyses.robustness import RobustnessKind, check_work
    from enginemount.uncertainty.sampling import default_sobol, sample_design

    model = model_for(p)
    D = sample_design(model, p.tolerances).dimension
    n_s = default_sobol(160, D)
    assert n_s > 0
    with pytest.raises(enginemount.ProblemError, match=r"^analysis\.samples: asks for "
                       rf"{(160 + n_s * (D + 1)) * len(SPEEDS)} points"):
        RobustnessKind().check(p, model)
    check_work(parse_problem({**data, "analysis": {**data["analysis"], "sobol_samples": 0},
                              "limits": {"max_points": 160 * len(SPEEDS)}}), model)


def test_the_histograms_show_each_load_case_s_largest_static_deflection(run16):
    """One panel per load case: the largest |deflection| over the mounts and axes, in mm,
    of the same samples as the table."""
    problem, result = run16
    assert "static_m" in result.outputs
    fig = result.figures()["robustness_histograms"]
    titles = [a.get_title() for a in fig.axes if a.get_visible()]
    cases = [t for t in titles if t.startswith("largest_static_deflection[")]
    assert len(cases) == len(result.layout.cases) >= 1
    ax = next(a for a in fig.axes if a.get_title() == cases[0])
    d = np.abs(result.outputs["static_m"][result.analysed][:, 0])
    largest_mm = 1e3 * d.reshape(len(d), -1).max(axis=1)
    if np.ptp(largest_mm) > 1e-9 * largest_mm.max():
        counts = sum(p.get_height() for p in ax.patches)
        assert counts == len(largest_mm) and ax.get_xlabel() == "(mm)"


def test_an_interrupted_run_resumed_from_its_checkpoints_gives_the_same_result(
        tmp_path, monkeypatch):
    """A run stopped with some blocks finished (here: half of a finished run's blocks
    removed) and run again computes the rest and gives the same result, bit for bit, as
    a run without checkpoints."""
    import enginemount.uncertainty.montecarlo as mc

    monkeypatch.setattr(mc, "POINTS_PER_BLOCK", 24)     # 4 samples a block
    p = small(outputs=["instability_factor", "modes"], samples=12, sobol_samples=2)
    plain = enginemount.run(p, workers=1, progress=False)
    ck = tmp_path / "ck"
    enginemount.run(p, workers=1, progress=False, checkpoint=ck)
    blocks = sorted(ck.glob("*.npz"))
    rows = 12 + plain.sobol_samples * (len(plain.inputs) + 1)    # and the Saltelli rows
    assert len(blocks) == -(-rows // 4) >= 4
    for f in blocks[::2]:
        f.unlink()
    import functools

    computed = []

    @functools.wraps(compute_samples)       # the same name: the same checkpoint keys
    def counted(model, values, task):
        computed.append(len(values))
        return compute_samples(model, values, task)

    monkeypatch.setattr(mc, "compute_samples", counted)
    resumed = enginemount.run(p, workers=1, progress=False, checkpoint=ck)
    assert len(computed) == len(blocks[::2])        # only the blocks removed
    assert len(list(ck.glob("*.npz"))) == len(blocks)
    for k in plain.outputs:
        np.testing.assert_array_equal(plain.outputs[k], resumed.outputs[k])
    np.testing.assert_array_equal(plain.drawn, resumed.drawn)
    assert json.dumps(plain.summary(), default=str) == json.dumps(resumed.summary(),
                                                                  default=str)
