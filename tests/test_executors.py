"""Sweeps and charts give identical results serially, on local processes and on Dask."""

import numpy as np
import pytest

from enginemount.analyses import chart, sweep
from enginemount.engine import table1_plant
from enginemount.models import PaperFormulation, build_model
from enginemount.models.sdof import SdofModel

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
