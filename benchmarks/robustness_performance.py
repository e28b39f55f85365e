"""Monte Carlo performance of ``kind: robustness`` (issue 25 item 2), ratios measured in
one run.

    python benchmarks/robustness_performance.py [--quick] [--samples N] [--dask-samples M]

The engine is the ``robustness`` analysis of ``problems/inline4-near-tongue-study.yaml``
(six DOF, consistent formulation, 7 independent inputs), the instability factor at 50
speeds per sample (accuracy 1e-6), no Sobol' indices (the Monte Carlo alone):

1. the baseline: this process alone (``--workers 1``) on ``M`` samples: points per
   second of one core;
2. the goal: ``N`` samples (default 10,000) on the local executor with 2 lanes (this
   process and one worker: the 2 cores of the machine), its time and its speed-up over
   the baseline;
3. scaling: ``M`` samples (default 2,000) on a Dask ``LocalCluster`` of 1, 2 and 4
   worker processes (one thread each), their times and speed-ups over 1 worker and over
   the baseline. On a machine of 2 cores, 4 workers cannot run faster than 2: the line
   measures the overhead of oversubscription, not scaling.

With ``--samples`` other than 10,000 (or ``--speeds`` other than 50) part 2 also prints
its time extrapolated to 10,000 x 50 at the measured rate (the Monte Carlo is linear in
samples x speeds: blocks of the same size, no shared state).

Every run's samples and j are compared with the baseline's on the rows they share (the
same, bit for bit, whatever the executor). The machine's load average is printed
before and after: the machine is shared, and a loaded machine runs slower.

``--quick`` runs each part on 8 samples and 5 speeds (Dask: 1 worker), to check that the
benchmark runs (the test suite does), not to measure.
"""

from __future__ import annotations

import argparse
import copy
import os
import sys
import time
from pathlib import Path

import numpy as np

import enginemount
from enginemount.analyses.runner import run_problem
from enginemount.execution.context import RunContext
from enginemount.problem import load_problem, parse_problem

ROOT = Path(__file__).resolve().parents[1]


def problem(samples: int, speeds: int):
    data = copy.deepcopy(load_problem(ROOT / "problems" / "inline4-near-tongue-study.yaml",
                                      "robustness").source)
    step = round(0.735 / max(speeds - 1, 1), 6)
    data["analysis"] = {"kind": "robustness", "samples": samples, "seed": 1,
                        "speeds_hz": [round(8.25 + step * i, 6) for i in range(speeds)],
                        "outputs": ["instability_factor"], "sobol_samples": 0,
                        "accuracy": 1e-6}
    return parse_problem(data)


def timed(p, context):
    t = time.perf_counter()
    r = run_problem(p, context)
    return time.perf_counter() - t, r


def same(a, b) -> bool:
    n = min(a.samples, b.samples)
    return bool(np.array_equal(a.drawn[:n], b.drawn[:n])
                and np.array_equal(a.outputs["j"][:n], b.outputs["j"][:n]))


def load() -> str:
    return "load average (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--dask-samples", type=int, default=2_000)
    ap.add_argument("--speeds", type=int, default=50)
    args = ap.parse_args(argv)
    n, m, s = args.samples, args.dask_samples, args.speeds
    dask_workers = (1, 2, 4)
    if args.quick:
        n, m, s, dask_workers = 8, 8, 5, (1,)
    print(f"enginemount {enginemount.__version__}; {os.cpu_count()} cores; {load()}")
    print(f"engine: inline4-near-tongue-study/robustness (6 DOF, consistent), {s} speeds "
          f"per sample")

    base_t, base = timed(problem(m, s), RunContext(workers=1, progress=False))
    rate = m * s / base_t
    print(f"1. baseline, this process alone: {m} samples x {s} speeds in {base_t:.1f} s, "
          f"{rate:.0f} points/s")

    goal_t, goal = timed(problem(n, s), RunContext(workers=2, progress=False))
    print(f"2. goal, local executor with 2 lanes: {n} samples x {s} speeds in "
          f"{goal_t:.1f} s ({goal_t / 60:.2f} min; goal 5 min), {n * s / goal_t:.0f} "
          f"points/s, {n * s / goal_t / rate:.2f} x the baseline; same samples and j as "
          f"the baseline: {same(goal, base)}")
    if n != 10_000 or s != 50:
        print(f"   extrapolated at this rate (linear in samples x speeds, blocks of the same "
              f"size): 10000 samples x 50 speeds in {10_000 * 50 / (n * s / goal_t):.0f} s")

    try:
        from dask.distributed import LocalCluster
    except ImportError:
        print("3. Dask is not installed (pip install 'enginemount[dask]'): skipped")
        return 0
    times = {}
    for w in dask_workers:
        cluster = LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        try:
            t, r = timed(problem(m, s), RunContext(scheduler=cluster.scheduler_address,
                                                   progress=False))
        finally:
            cluster.close()
        times[w] = t
        print(f"3. Dask LocalCluster, {w} worker(s): {m} samples in {t:.1f} s, "
              f"{m * s / t:.0f} points/s, {times[dask_workers[0]] / t:.2f} x 1 worker, "
              f"{base_t / t:.2f} x the baseline; same as the baseline: {same(r, base)}")
    print(f"after: {load()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
