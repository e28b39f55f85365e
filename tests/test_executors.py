"""Sweeps and charts give identical results serially, on local processes and on Dask."""

import numpy as np
import pytest

from enginemount.analyses.chart import chart
from enginemount.analyses.sweep import sweep
from enginemount.models import PaperFormulation, build_model
from enginemount.models.sdof import SdofModel
from enginemount.plant.engine import table1_plant

SPEEDS = np.array([4.0, 4.8, 5.3, 5.36, 5.45, 6.1, 7.25, 8.0])


@pytest.fixture(scope="module")
def model():
    return build_model(table1_plant(5666.667), PaperFormulation())


def fields(res):
    return np.concatenate([res.instability_factor.ravel(), res.error_estimate.ravel(),
                           res.steps.ravel().astype(float)])


def test_local_processes_match_serial(model):
    a = sweep(model, SPEEDS, progress=False, workers=1, refine_peaks=False,
              allow_nonphysical=frozenset({"engine.crankshaft"}))
    b = sweep(model, SPEEDS, progress=False, workers=2, refine_peaks=False,
              allow_nonphysical=frozenset({"engine.crankshaft"}))
    np.testing.assert_array_equal(fields(a), fields(b))


@pytest.mark.parametrize("start", ["fork", "spawn"])
def test_workers_alone_match_serial(model, monkeypatch, start):
    """With this process kept out of the work, the workers compute every chunk: forked
    (the Linux default, model inherited) or spawned (model read from its pickle)."""
    from enginemount.analyses import execution as executors

    if start not in __import__("multiprocessing").get_all_start_methods():
        pytest.skip(f"no {start} here")
    monkeypatch.setattr(executors, "PARENT_LANE", False)
    monkeypatch.setattr(executors, "START_METHOD", start)
    speeds = np.linspace(4.0, 8.0, 130)       # two chunks
    kw = dict(progress=False, refine_peaks=False,
              allow_nonphysical=frozenset({"engine.crankshaft"}))
    a = sweep(model, speeds, workers=1, **kw)
    b = sweep(model, speeds, workers=3, **kw)
    np.testing.assert_array_equal(fields(a), fields(b))


def test_start_method_named_wrongly(monkeypatch):
    from enginemount.analyses import execution as executors

    monkeypatch.setenv("ENGINEMOUNT_START_METHOD", "teleport")
    with pytest.raises(executors.EngineMountError,
                       match="ENGINEMOUNT_START_METHOD: start method 'teleport' is not"):
        executors.start_method()


def test_dask_local_cluster_matches_local_run(model):
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    try:
        a = sweep(model, SPEEDS, progress=False, workers=2, refine_peaks=False,
                  allow_nonphysical=frozenset({"engine.crankshaft"}))
        b = sweep(model, SPEEDS, progress=False, scheduler=cluster.scheduler_address,
                  refine_peaks=False, allow_nonphysical=frozenset({"engine.crankshaft"}))
        np.testing.assert_array_equal(fields(a), fields(b))
        m = SdofModel.build(1.0, 0.0)
        c1 = chart(m, "delta", np.linspace(0.5, 1.5, 6), "eps", [0.0, 0.4, 0.8],
                   progress=False, workers=1)
        c2 = chart(m, "delta", np.linspace(0.5, 1.5, 6), "eps", [0.0, 0.4, 0.8],
                   progress=False, scheduler=cluster.scheduler_address)
        np.testing.assert_array_equal(fields(c1), fields(c2))
    finally:
        cluster.close()


def test_interrupted_run_resumes_from_checkpoint(model, tmp_path):
    """Blocks saved by a first run are loaded, missing ones computed: same results."""
    from enginemount.analyses.points import evaluate_points

    speeds = np.linspace(3.0, 8.0, 130)
    pts = [model.values({"speed_hz": f}) for f in speeds]
    ref = evaluate_points(model, pts, 1e-6, progress=False, workers=1)
    ck = tmp_path / "ck"
    first = evaluate_points(model, pts, 1e-6, progress=False, workers=1, checkpoint=ck)
    files = sorted(ck.glob("*.npz"))
    assert len(files) == 2
    files[1].unlink()                      # as if interrupted during the second block
    again = evaluate_points(model, pts, 1e-6, progress=False, workers=1, checkpoint=ck)
    for a, b, c in zip(ref, first, again, strict=True):
        np.testing.assert_array_equal(a.multipliers, b.multipliers)
        np.testing.assert_array_equal(a.multipliers, c.multipliers)
        assert a.steps == c.steps and a.error_estimate == c.error_estimate
    assert len(list(ck.glob("*.npz"))) == 2


def test_results_travel_packed_bit_for_bit(model):
    """Workers send a chunk's results as one array per field (executors._pack)."""
    from enginemount.analyses import execution as executors
    from enginemount.monodromy.driver import floquet

    systems = [model.system(model.values({"speed_hz": f})) for f in (4.0, 5.36)]
    res = [floquet(systems[0], 1e-8), floquet(systems[1], steps=12)]   # accuracy None
    back = executors._unpack(executors._pack(res))
    assert [r.accuracy for r in back] == [1e-8, None]
    for a, b in zip(res, back, strict=True):
        for f in executors._FIELDS:
            x, y = getattr(a, f), getattr(b, f)
            assert type(np.asarray(x).item(0)) is type(np.asarray(y).item(0)), f
            assert np.array_equal(x, y), f


def test_chunk_sizes():
    """At least 64 points per chunk (batching), at most about 256 once there are enough
    chunks for the lanes to balance; every point in exactly one."""
    from enginemount.analyses import execution as executors

    for n in (5, 130, 1200, 40_000):
        count = executors._chunk_count(n, executors.default_workers())
        sizes = [c.stop - c.start for c in executors._split(n, count)]
        assert sum(sizes) == n and (n < 64 or min(sizes) >= 64)
        assert n < 256 * 64 or max(sizes) <= 257


def test_sweeps_keep_no_monodromy_and_lose_nothing_else(model, monkeypatch):
    """keep_monodromy=False (sweeps, charts): monodromy None, every other field the same,
    serially and through the workers' packed results (this process kept out)."""
    from enginemount.analyses import execution as executors
    from enginemount.analyses.points import evaluate_points

    monkeypatch.setattr(executors, "PARENT_LANE", False)
    vals = [model.values({"speed_hz": f}) for f in np.linspace(4.0, 8.0, 130)]  # 2 chunks
    full = evaluate_points(model, vals, 1e-8, progress=False, workers=1)
    for workers in (1, 2):
        lean = evaluate_points(model, vals, 1e-8, progress=False, workers=workers,
                               keep_monodromy=False)
        assert all(r.monodromy is None for r in lean)
        for a, b in zip(full, lean, strict=True):
            for f in executors._FIELDS:
                if f != "monodromy":
                    assert np.array_equal(getattr(a, f), getattr(b, f)), f
    back = executors._unpack(executors._pack(lean))
    assert all(r.monodromy is None for r in back)
    assert np.array_equal(np.stack([r.multipliers for r in back]),
                          np.stack([r.multipliers for r in lean]))
