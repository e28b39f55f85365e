"""Floquet performance benchmarks, each printing ratios measured in one run.

    python benchmarks/floquet_performance.py [--quick]

1. Kernel efficiency: floating-point operations of the Gauss-Legendre (order 16, the
   default; compiled kernel with the DOF groups split and coupled, numpy step) and RK4
   steps per second, against the dense matrix-multiply rate numpy reaches on this
   machine in the same run.
2. Chart: 200 x 200 points (speed x JB0_33) of the 6-DOF model, points per second on 1
   and 2 cores and the speed-up; each configuration run three times, alternating, the
   fastest kept.

``--quick`` runs every part on a few points (a chart of 8 x 8, 2 speeds of Figure 7, 1024
kernel steps), to check that the benchmark runs (the test suite does), not to measure.
3. Figure 7 set: 400 speeds x 3 asymmetries (paper formulation), multipliers to 1e-8,
   against the baseline a user would write: scipy solve_ivp (DOP853, rtol 1e-10,
   atol 1e-12) on the 144-dimensional matrix ODE X' = P(t) X, one speed at a time, on
   one core. Ours as the tool runs it (run_points, what evaluate_points calls: batched
   chunks) on one core and on all cores (a LocalExecutor), on one core with the
   uncoupled DOF groups stepped together (``GaussLegendre(16, split_dofs=False)``: what a
   fully coupled 6-DOF model costs), and one floquet() call per point; all compared with a reference
   (Gauss-Legendre order 24 at 1e-12) for their true errors. RK4, the reference path,
   on every 25th point.
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

from enginemount import floquet
from enginemount.execution.chunks import Task
from enginemount.execution.context import RunContext
from enginemount.execution.points import LocalExecutor, run_points
from enginemount.models import PaperFormulation, build_model
from enginemount.monodromy.driver import match_multipliers
from enginemount.monodromy.integrators.gauss import (
    GaussLegendre,
    monodromy_gauss,
    monodromy_gauss_many,
)
from enginemount.monodromy.integrators.rk4 import monodromy_rk4
from enginemount.plant.engine import table1_plant
from enginemount.stability.charts import ChartOptions, chart
from reference_adaptive import monodromy_adaptive

ALLOW = frozenset({"engine.crankshaft"})


def baseline(system):
    """The user's baseline: DOP853 at rtol 1e-10, atol 1e-12, multipliers."""
    return np.linalg.eigvals(monodromy_adaptive(system, rtol=1e-10, atol=1e-12))


def _err(ref, b):
    return float(np.abs(match_multipliers(ref, b) - ref).max())


def _points(model, points, workers, method="gauss16"):
    """What evaluate_points runs (without its progress bar): in this process, or on
    ``workers`` local lanes (an executor made and shut down inside the timing, as a
    command-line run does)."""
    if workers == 1:
        return run_points(model, points, Task(1e-8, method=method))
    with LocalExecutor(workers) as ex:
        return run_points(model, points, Task(1e-8, method=method), executor=ex)


def figure7(quick: bool):
    model = build_model(table1_plant(8500.0), PaperFormulation())
    speeds = np.arange(1, 401) * 0.025
    if quick:
        speeds = speeds[200::100]        # 5.0 and 7.5 Hz: DOP853 is quick there
    zz = [8500.0, 6800.0, 5666.667]
    points = [model.values({"speed_hz": f, "engine.crankshaft.inertia.zz": z})
              for z in zz for f in speeds]
    systems = [model.system(v) for v in points]
    floquet(systems[1], 1e-8)                                  # warm caches
    times, mult = {}, {}
    coupled = GaussLegendre(16, split_dofs=False)
    for label, w, method in (("ours, 1 core", 1, "gauss16"),
                             ("ours, all cores", None, "gauss16"),
                             ("ours, 1 core, coupled", 1, coupled)):
        t0 = time.perf_counter()
        res = _points(model, points, w, method)
        times[label] = time.perf_counter() - t0
        mult[label] = [r.multipliers for r in res]
        if label == "ours, 1 core":
            ours = res
    per_point = {}
    for label, fn in (("ours, per point", lambda s: floquet(s, 1e-8).multipliers),
                      ("DOP853, 1 core", baseline)):
        mult[label], per_point[label] = [], []
        for s in systems:
            t0 = time.perf_counter()
            mult[label].append(fn(s))
            per_point[label].append(time.perf_counter() - t0)
        times[label] = float(np.sum(per_point[label]))
    # the reference path, RK4, on every 25th point (it is as slow as DOP853)
    sample = list(range(0, len(points), 25))
    t0 = time.perf_counter()
    rk4 = [floquet(systems[k], 1e-8, method="rk4").multipliers for k in sample]
    t_rk4 = time.perf_counter() - t0
    t_dop_sample = float(sum(per_point["DOP853, 1 core"][k] for k in sample))
    t0 = time.perf_counter()
    ref = [floquet(s, 1e-12, method="gauss24").multipliers for s in systems]
    t_ref = time.perf_counter() - t0
    tb = times["DOP853, 1 core"]
    print(f"3. Figure 7 set: {len(points)} points ({speeds.size} speeds x 3), accuracy 1e-8;"
          f" true errors against Gauss-Legendre order 24 at 1e-12 ({t_ref:.0f} s)")
    for label in ("DOP853, 1 core", "ours, 1 core", "ours, all cores",
                  "ours, 1 core, coupled", "ours, per point"):
        e = max(_err(r, b) for r, b in zip(ref, mult[label], strict=True))
        print(f"   {label:22s} {times[label]:8.2f} s   speed-up vs DOP853 {tb / times[label]:7.1f}x"
              f" (target 100x)   largest true error {e:.1e}")
    e4 = max(_err(ref[k], b) for k, b in zip(sample, rk4, strict=True))
    print(f"   RK4 (the reference path) on every 25th point, 1 core: {t_rk4:.2f} s against"
          f" DOP853's {t_dop_sample:.2f} s on the same points ({t_dop_sample / t_rk4:.1f}x),"
          f" largest true error {e4:.1e}")
    print(f"   our error estimates <= {max(r.error_estimate for r in ours):.1e};"
          f" steps per point {min(r.steps for r in ours)} to {max(r.steps for r in ours)}")


def chart_bench(quick: bool):
    model = build_model(table1_plant(8500.0), PaperFormulation())
    nx = ny = 8 if quick else 200
    x = np.linspace(3.0, 8.0, nx)
    y = np.linspace(5500.0, 8500.0, ny)
    times, results = {1: math.inf, 2: math.inf}, {}
    # each configuration three times, alternating, the fastest kept (this VM's timings
    # vary by 10-40 % between runs; both configurations are treated alike)
    for _ in range(3):
        for w in (1, 2):
            t0 = time.perf_counter()
            # (a context with workers makes a LocalExecutor(w) per call, as the CLI)
            results[w] = chart(model, ("speed_hz", x), ("engine.crankshaft.inertia.zz", y),
                               ChartOptions(task=Task(1e-8), allow_nonphysical=ALLOW),
                               RunContext(workers=w, progress=False))
            times[w] = min(times[w], time.perf_counter() - t0)
    n = nx * ny
    same = np.array_equal(results[1].instability_factor, results[2].instability_factor)
    print(f"2. Chart {ny} x {nx} (speed 3-8 Hz x JB0_33), accuracy 1e-8, Gauss-Legendre 16")
    print(f"   1 core: {n / times[1]:7.1f} points/s ({times[1]:.1f} s); 2 cores:"
          f" {n / times[2]:7.1f} points/s ({times[2]:.1f} s); speed-up"
          f" {times[1] / times[2]:.2f} (target 1.8); identical results: {same}")


def _gauss_flops(s: int, n: int, groups=None) -> int:
    """Flops of one Gauss step beyond the coefficient samples: assembly, LU and solve of
    the s nb x s nb stage system with 2 nb columns for each group of nb DOFs (one group
    of n when coupled), step matrix, and the group's rows of the product."""
    total = 0
    for nb in (groups or [n]):
        sn, mb = s * nb, 2 * nb
        total += (4 * s * s * nb * nb + 2 * sn**3 // 3 + 2 * sn * sn * mb + 4 * s * nb * mb
                  + 2 * mb * mb * 2 * n)
    return total


def kernel(quick: bool):
    model = build_model(table1_plant(5666.667), PaperFormulation())
    s = model.system(model.values({"speed_hz": 1.0}))
    steps = 1024 if quick else 16384
    A = np.random.default_rng(0).normal(size=(1500, 1500))
    A @ A
    t0 = time.perf_counter()
    for _ in range(3):
        A @ A
    rate_mm = 2 * 1500**3 / ((time.perf_counter() - t0) / 3)
    m, n = 12, 6
    rk4_flops = 4 * 2 * m**3 + 2 * (2 * n**3 / 3 + 2 * n * n * 2 * n) + 6 * m * m
    print("1. Kernel efficiency (6-DOF paper model; coefficient evaluation not counted)")
    print(f"   numpy dense 1500 x 1500 matmul: {rate_mm / 1e9:.1f} GFLOP/s")
    def coupled(N):
        return monodromy_gauss_many([s], [N], 8, split_dofs=False)[0]

    for label, fn, fl in (
            ("Gauss 16, DOF groups", lambda N: monodromy_gauss(s, N, 8, trace=False),
             _gauss_flops(8, 6, [3, 2, 1])),
            ("Gauss 16, coupled", coupled, _gauss_flops(8, 6)),
            ("Gauss 16, numpy step", lambda N: monodromy_gauss(s, N, 8, trace=False,
                                                               native=False),
             _gauss_flops(8, 6)),
            ("RK4", lambda N: monodromy_rk4(s, N), rk4_flops)):
        N = steps // 8 if label.startswith("Gauss") else steps
        fn(64)
        t = math.inf
        for _ in range(3):                 # best of three: the machine's timing is noisy
            t0 = time.perf_counter()
            fn(N)
            t = min(t, time.perf_counter() - t0)
        rate = fl * N / t
        print(f"   {label:20s} {t / N * 1e6:6.1f} us per step, {fl:7.0f} flop per step:"
              f" {rate / 1e9:5.2f} GFLOP/s = {100 * rate / rate_mm:4.1f} % of the matmul rate")


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    print(f"machine: {os.cpu_count()} cores; numpy {np.__version__}")
    kernel(quick)
    chart_bench(quick)
    figure7(quick)
