"""Floquet points give identical results serially, on local processes (this process as a
lane or not, forked or spawned workers), on a foreign ProcessPoolExecutor and on Dask."""

import multiprocessing as mp
import sys
import threading
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from enginemount.errors import EngineMountError, ProblemError
from enginemount.execution import chunks
from enginemount.execution.checkpoint import RESULT_FIELDS, pack_results, unpack_results
from enginemount.execution.points import LocalExecutor, Task, executor_for, run_points
from enginemount.execution.workers import REGISTRY
from enginemount.models import PaperFormulation, build_model
from enginemount.models.sdof import SdofModel
from enginemount.plant.engine import table1_plant

SPEEDS = np.array([4.0, 4.8, 5.3, 5.36, 5.45, 6.1, 7.25, 8.0])
STARTS = [s for s in ("fork", "spawn") if s in mp.get_all_start_methods()]


@pytest.fixture(scope="module")
def model():
    return build_model(table1_plant(5666.667), PaperFormulation())


def points(model, speeds):
    return [model.values({"speed_hz": f}) for f in speeds]


def sdof_points(m):
    return [m.values({"delta": d, "eps": e}) for d in np.linspace(0.5, 1.5, 6)
            for e in (0.0, 0.4, 0.8)]


def assert_same(a, b, monodromy=True):
    """Every field of every result the same, bit for bit (and of the same type)."""
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        for f in RESULT_FIELDS + ("accuracy",):
            if f == "monodromy" and not monodromy:
                continue
            u, v = getattr(x, f), getattr(y, f)
            assert np.array_equal(u, v), f
            if u is not None:
                assert type(np.asarray(u).item(0)) is type(np.asarray(v).item(0)), f


@pytest.fixture(scope="module")
def serial(model):
    """Reference results, in this process, of the 8 speeds and of 130 (two chunks)."""
    return {8: run_points(model, points(model, SPEEDS), 1e-6),
            130: run_points(model, points(model, np.linspace(4.0, 8.0, 130)), 1e-6)}


def test_local_lanes_match_serial(model, serial):
    with LocalExecutor(2) as ex:
        assert_same(serial[8], run_points(model, points(model, SPEEDS), 1e-6, executor=ex))
        assert_same(serial[130], run_points(model, points(model, np.linspace(4.0, 8.0, 130)),
                                            1e-6, executor=ex))


@pytest.mark.parametrize("start", STARTS)
def test_workers_alone_match_serial(model, serial, start):
    """With this process kept out of the work, the workers compute every chunk: forked
    (the Linux default, model inherited) or spawned (model sent with the chunks)."""
    with LocalExecutor(2, start_method=start, parent_lane=False) as ex:
        res = run_points(model, points(model, np.linspace(4.0, 8.0, 130)), 1e-6, executor=ex)
    assert_same(serial[130], res)


def test_one_executor_serves_runs_of_several_models(model, serial):
    """Forked workers inherit the first model; a second model (not inherited) travels
    with its chunks; the first again needs nothing more. Results as in this process."""
    m = SdofModel.build(1.0, 0.0)
    ref = run_points(m, sdof_points(m), 1e-8)
    vals = points(model, np.linspace(4.0, 8.0, 130))
    with LocalExecutor(3, parent_lane=False) as ex:
        assert_same(serial[130], run_points(model, vals, 1e-6, executor=ex))
        assert_same(ref, run_points(m, sdof_points(m), 1e-8, executor=ex))
        assert_same(serial[130], run_points(model, vals, 1e-6, executor=ex))


def test_failed_run_ends_workers_and_executor_recovers(model, serial):
    vals = points(model, np.linspace(4.0, 8.0, 130))
    with LocalExecutor(2, parent_lane=False) as ex:
        with pytest.raises(ProblemError, match="speed_hz: must be > 0"):
            run_points(model, with_bad_speed(model, vals), 1e-6, executor=ex)
        assert not ex.running                        # workers ended, not waited for
        assert_same(serial[130], run_points(model, vals, 1e-6, executor=ex))


def with_bad_speed(model, vals):
    bad = [v.copy() for v in vals]
    bad[-1][model.parameters.index("speed_hz")] = -1.0
    return bad


def _fail_to_start():
    raise RuntimeError("no worker today")


@pytest.mark.parametrize("start", STARTS)
def test_workers_that_cannot_start_fail_the_run(model, monkeypatch, start):
    """Workers that die at start (here their initialiser raises; spawned ones after
    this process has queued everything): the run fails with the pool's error instead
    of waiting for them forever."""
    from concurrent.futures.process import BrokenProcessPool

    from enginemount.execution import local as local_executor

    monkeypatch.setattr(local_executor, "worker_init", _fail_to_start)
    outcome = []

    def run():
        try:
            with LocalExecutor(2, parent_lane=False, start_method=start) as ex:
                run_points(model, points(model, SPEEDS), 1e-6, executor=ex)
        except BaseException as exc:     # noqa: BLE001 - inspected below
            outcome.append(exc)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout=30)
    assert not thread.is_alive(), "the run waits for workers that will never start"
    assert isinstance(outcome[0], BrokenProcessPool)


@pytest.mark.parametrize("pool", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_worker_errors_arrive_as_themselves(model, pool):
    """A ProblemError in a worker reaches the caller as that ProblemError (its
    ``__init__`` takes (path, message), which plain unpickling would not call right)."""
    with pool(2) as ex, pytest.raises(ProblemError, match="speed_hz: must be > 0") as info:
        run_points(model, with_bad_speed(model, points(model, SPEEDS)), 1e-6, executor=ex)
    assert info.value.path == "speed_hz"


@pytest.mark.parametrize("kwargs, env, match", [
    ({}, "teleport", "ENGINEMOUNT_START_METHOD: start method 'teleport' is not available"),
    ({"start_method": "teleport"}, None, "`start_method`: start method 'teleport' is not"),
    ({"workers": 0}, None, "`workers`: must be an integer >= 1, got 0"),
    ({"workers": 1.5}, None, "`workers`: must be an integer >= 1, got 1.5"),
    ({"workers": True}, None, "`workers`: must be an integer >= 1, got True"),
    ({"prefetch": 0}, None, "`prefetch`: must be an integer >= 1, got 0"),
])
def test_local_executor_bad_arguments(monkeypatch, kwargs, env, match):
    if env is None:
        monkeypatch.delenv("ENGINEMOUNT_START_METHOD", raising=False)
    else:
        monkeypatch.setenv("ENGINEMOUNT_START_METHOD", env)
    with pytest.raises(EngineMountError, match=match):
        LocalExecutor(**kwargs)


def test_local_executor_is_an_executor():
    with LocalExecutor(1) as ex:                     # no processes: runs here
        assert ex.processes == 0 and ex.submit(pow, 2, 10).result() == 1024
    with LocalExecutor(2) as ex:
        assert ex.processes == 1 and list(ex.map(pow, [2, 3], [3, 2])) == [8, 9]
    with pytest.raises(RuntimeError, match="after shutdown"):
        ex.submit(pow, 2, 3)


@pytest.mark.parametrize("start", STARTS)
def test_foreign_process_pool_matches_serial(model, serial, start):
    """A plain ProcessPoolExecutor: the model travels with the chunks and each worker
    unpickles it once (then holds it under its key)."""
    vals = points(model, np.linspace(4.0, 8.0, 130))
    with ProcessPoolExecutor(2, mp_context=mp.get_context(start)) as ex:
        assert_same(serial[130], run_points(model, vals, 1e-6, executor=ex))
        key = chunks.model_ref(model, payload=False).key
        held = [ex.submit(_held, key).result() for _ in range(4)]
        assert any(held)


def _held(key):
    return key in REGISTRY.models


def test_dask_local_cluster_matches_local_run(model, serial):
    distributed = pytest.importorskip("dask.distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    try:
        m = SdofModel.build(1.0, 0.0)
        ref = run_points(m, sdof_points(m), 1e-8)
        with executor_for(2, cluster.scheduler_address) as ex:    # scheduler wins
            assert not isinstance(ex, LocalExecutor)
            assert_same(serial[8], run_points(model, points(model, SPEEDS), 1e-6,
                                              executor=ex))
            assert_same(ref, run_points(m, sdof_points(m), 1e-8, executor=ex))
        with distributed.Client(cluster.scheduler_address) as client:
            assert_same(serial[130], run_points(model, points(model, np.linspace(4, 8, 130)),
                                                1e-6, executor=client.get_executor()))
    finally:
        cluster.close()


def test_executor_for():
    ex = executor_for()
    assert isinstance(ex, LocalExecutor) and ex.workers == chunks_default()
    ex.shutdown()
    with executor_for(1) as ex:
        assert ex.workers == 1 and ex.processes == 0


def chunks_default():
    from enginemount.execution.local import default_workers

    return default_workers()


def test_executor_for_without_dask(monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(EngineMountError, match="`scheduler`: .*dask.distributed is not "
                                               "installed"):
        executor_for(scheduler="tcp://127.0.0.1:8786")


def test_results_travel_packed_bit_for_bit(model):
    """Workers send a chunk's results as one array per field (checkpoint.pack_results)."""
    from enginemount.monodromy.driver import floquet

    systems = [model.system(model.values({"speed_hz": f})) for f in (4.0, 5.36)]
    res = [floquet(systems[0], 1e-8), floquet(systems[1], steps=12)]   # accuracy None
    back = unpack_results(pack_results(res))
    assert [r.accuracy for r in back] == [1e-8, None]
    assert_same(res, back)


def test_chunk_sizes():
    """At least 64 points per chunk (batching), at most about 256 once there are enough
    chunks for the lanes to balance; every point in exactly one."""
    for cores in (1, 2, 64):
        for n in (5, 130, 1200, 40_000):
            sizes = [c.stop - c.start for c in chunks.split_chunks(n, chunks.chunk_count(n, cores))]
            assert sum(sizes) == n and (n < 64 or min(sizes) >= 64)
            assert n < 256 * 64 * cores or max(sizes) <= 257


def test_sweeps_keep_no_monodromy_and_lose_nothing_else(model, serial):
    """keep_monodromy=False (sweeps, charts): monodromy None, every other field the same,
    serially and through the workers' packed results (this process kept out)."""
    vals = points(model, np.linspace(4.0, 8.0, 130))
    with LocalExecutor(2, parent_lane=False) as ex:
        for executor in (None, ex):
            lean = run_points(model, vals, Task(1e-6, keep_monodromy=False), executor=executor)
            assert all(r.monodromy is None for r in lean)
            assert_same(serial[130], lean, monodromy=False)
    back = unpack_results(pack_results(lean))
    assert all(r.monodromy is None for r in back)
    assert_same(lean, back)
