"""Multi-start on an executor: the same local optima and the same best as the serial
solves, and Ctrl-C still stops everything (exit 130, nothing written)."""

import os
import signal
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
import yaml

from enginemount.analyses.base import model_for
from enginemount.cli import main
from enginemount.design.optimizer import optimize_mounts
from enginemount.design.search import SERIAL_STARTS
from enginemount.design.spec import design_problem
from enginemount.design.starts import StartLanes, parallel_starts
from enginemount.execution import local as lanes
from enginemount.execution.points import LocalExecutor, executor_for
from enginemount.problem import parse_problem
from test_optimize import _sigint_inside_solve, small_problem


@pytest.fixture(scope="module")
def three_starts():
    problem = parse_problem(small_problem(2, rounds=1, starts=3))
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    return model, dp, optimize_mounts(model, dp, verify=False)


def _same_result(a, b):
    assert len(a.local_optima) == len(b.local_optima)
    for oa, ob in zip(a.local_optima, b.local_optima, strict=True):
        np.testing.assert_allclose(ob.design, oa.design, rtol=1e-9)
        assert ob.objective == pytest.approx(oa.objective, rel=1e-12)
        assert ob.solver_status == oa.solver_status
    np.testing.assert_allclose(b.optimum, a.optimum, rtol=1e-9)
    assert b.objective_final == pytest.approx(a.objective_final, rel=1e-12)
    assert b.iterations == a.iterations
    assert b.solver_status == a.solver_status


def test_serial_runner_is_the_default_and_one_lane_stays_serial(three_starts):
    model, _, _ = three_starts
    assert parallel_starts(None, model) is SERIAL_STARTS
    assert parallel_starts(LocalExecutor(1), model) is SERIAL_STARTS
    with LocalExecutor(2) as ex:
        assert isinstance(parallel_starts(ex, model), StartLanes)


def test_parallel_multi_start_equals_serial_on_local_workers(three_starts):
    model, dp, serial = three_starts
    # no parent lane: every start is solved by a worker process (forked with the NLP)
    with LocalExecutor(2, parent_lane=False) as ex:
        par = optimize_mounts(model, dp, verify=False, solve_starts=parallel_starts(ex, model))
    _same_result(serial, par)
    assert par.evaluations.gradients == serial.evaluations.gradients


def test_parallel_multi_start_equals_serial_on_a_process_pool(three_starts):
    """Another executor: the worker unpickles the model and builds the NLP itself."""
    model, dp, serial = three_starts
    with ProcessPoolExecutor(1) as ex:
        par = optimize_mounts(model, dp, verify=False, solve_starts=parallel_starts(ex, model))
    _same_result(serial, par)


def test_parallel_multi_start_equals_serial_on_dask(three_starts):
    """On Dask, as a run with ``scheduler:`` gets it (``executor_for``): a worker process
    of a local cluster unpickles the model and the problem and solves the starts in its
    task thread."""
    distributed = pytest.importorskip("dask.distributed")
    model, dp, serial = three_starts
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    try:
        with executor_for(2, cluster.scheduler_address) as ex:     # the scheduler wins
            assert not isinstance(ex, LocalExecutor)
            par = optimize_mounts(model, dp, verify=False, solve_starts=parallel_starts(ex, model))
    finally:
        cluster.close()
    _same_result(serial, par)


def test_ctrl_c_while_waiting_for_workers_ends_them(three_starts, monkeypatch):
    model, dp, _ = three_starts
    real_wait = lanes.wait

    def wait_then_interrupt(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGINT)   # Ctrl-C while this process only waits
        return real_wait(*args, **kwargs)

    monkeypatch.setattr(lanes, "wait", wait_then_interrupt)  # the lane runner's wait
    handler = signal.getsignal(signal.SIGINT)
    ex = LocalExecutor(2, parent_lane=False)
    with pytest.raises(KeyboardInterrupt):
        with ex:
            optimize_mounts(model, dp, verify=False, solve_starts=parallel_starts(ex, model))
    assert not ex.running                                   # workers ended
    assert signal.getsignal(signal.SIGINT) is handler


def test_ctrl_c_during_parallel_optimize_exits_130_and_writes_nothing(tmp_path, monkeypatch,
                                                                      capsys):
    data = small_problem(1, starts=2)
    f = tmp_path / "opt.yaml"
    f.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    # SIGINT from inside this process's own solve (it is a lane); the forked worker's
    # copy of the patch signals the worker itself, which ignores it
    _sigint_inside_solve(monkeypatch, len(data["analysis"]["speeds_hz"]))
    assert main(["run", str(f), "--out", str(out), "--no-progress", "--workers", "2"]) == 130
    assert not out.exists()
    assert "interrupted" in capsys.readouterr().err


def test_the_global_search_on_workers_equals_the_serial_one():
    """``starts: auto`` with its tied sub-space: the screening chunks and the local
    solves of both spaces go to the workers (local ones without a parent lane, and a
    process pool), which see their own NLP through the sub-space; the optima, the best
    and the search's counts are the serial ones."""
    from test_global_search import per_mount

    problem = parse_problem(per_mount("z", starts="auto", max_iter=8))   # equal, not converged
    model = model_for(problem)
    dp = design_problem(problem.analysis)
    serial = optimize_mounts(model, dp, verify=False)
    with LocalExecutor(2, parent_lane=False) as ex:
        local = optimize_mounts(model, dp, verify=False, solve_starts=parallel_starts(ex, model))
    with ProcessPoolExecutor(1) as ex:      # unpickles the model, the problem, the sub-space
        pool = optimize_mounts(model, dp, verify=False, solve_starts=parallel_starts(ex, model))
    drop = ("wall_time_s", "subspace")
    for par in (local, pool):
        _same_result(serial, par)
        assert {k: v for k, v in par.search.summary().items() if k not in drop} == \
            {k: v for k, v in serial.search.summary().items() if k not in drop}
        assert [o.objective for o in par.search.subspace.local_optima] == \
            pytest.approx([o.objective for o in serial.search.subspace.local_optima],
                          rel=1e-12)
        assert par.history_solves == serial.history_solves
