"""Floquet performance benchmarks, each printing ratios measured in one run.

    python benchmarks/floquet_performance.py [--quick]

1. Figure 7 set: 400 speeds x 3 asymmetries (paper formulation), multipliers to 1e-8,
   against the baseline a user would write: scipy solve_ivp (DOP853, rtol 1e-10,
   atol 1e-12) on the 144-dimensional matrix ODE X' = P(t) X, one speed at a time. Ours
   runs on the whole set (all cores); both run on every 25th point (48 points, one core
   each) for the like-for-like ratio, and the multipliers are compared there.
2. Chart: a grid of speed x JB0_33 of the 6-DOF model, points per second on 1 and 2
   cores (the full 200 x 200 grid takes too long for a benchmark here; the size is
   printed).
3. Kernel efficiency: floating-point operations of the RK4 steps per second against the
   dense matrix-multiply rate numpy reaches on this machine in the same run.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from enginemount import floquet
from enginemount.analyses import chart, evaluate_points
from enginemount.engine import table1_plant
from enginemount.floquet import match_multipliers
from enginemount.models import PaperFormulation, build_model
from enginemount.rk4 import monodromy_rk4

ALLOW = frozenset({"engine.crankshaft"})


def baseline(system):
    n2 = 2 * system.n

    def rhs(t, x):
        return (system.state_matrix([t])[0] @ x.reshape(n2, n2)).ravel()

    sol = solve_ivp(rhs, (0, system.period), np.eye(n2).ravel(), method="DOP853",
                    rtol=1e-10, atol=1e-12)
    return np.linalg.eigvals(sol.y[:, -1].reshape(n2, n2))


def figure7(quick: bool):
    model = build_model(table1_plant(8500.0), PaperFormulation())
    speeds = np.arange(1, 401) * 0.025
    if quick:
        speeds = speeds[::10]
    zz = [8500.0, 6800.0, 5666.667]
    points = []
    for z in zz:
        for f in speeds:
            points.append(model.values({"speed_hz": f, "engine.crankshaft.inertia.zz": z}))
    t0 = time.perf_counter()
    ours = evaluate_points(model, points, 1e-8, progress=False)
    t_ours = time.perf_counter() - t0
    sample = list(range(0, len(points), 25))
    t0 = time.perf_counter()
    base = [baseline(model.system(points[k])) for k in sample]
    t_base_sample = time.perf_counter() - t0
    t0 = time.perf_counter()
    _ = [floquet(model.system(points[k]), accuracy=1e-8) for k in sample]
    t_ours_sample_serial = time.perf_counter() - t0
    diff = max(float(np.abs(match_multipliers(b, ours[k].multipliers) - b).max())
               for b, k in zip(base, sample, strict=True))
    t0 = time.perf_counter()
    g6 = evaluate_points(model, points, 1e-8, progress=False, method="gauss6")
    t_g6 = time.perf_counter() - t0
    t0 = time.perf_counter()
    _ = [floquet(model.system(points[k]), accuracy=1e-8, method="gauss6") for k in sample]
    t_g6_sample = time.perf_counter() - t0
    diff_g6 = max(float(np.abs(match_multipliers(b, g6[k].multipliers) - b).max())
                  for b, k in zip(base, sample, strict=True))
    est = ours[0].error_estimate
    t_base_all = t_base_sample * len(points) / len(sample)
    print(f"1. Figure 7 set: {len(points)} points ({speeds.size} speeds x 3), accuracy 1e-8")
    print(f"   ours, all cores:          {t_ours:9.1f} s for all points")
    print(f"   ours, 1 core, sample:     {t_ours_sample_serial:9.2f} s for {len(sample)} points")
    print(f"   solve_ivp DOP853, sample: {t_base_sample:9.2f} s for {len(sample)} points")
    print(f"   speed-up on the same sample, 1 core each: "
          f"{t_base_sample / t_ours_sample_serial:6.2f}x (target 100x)")
    print(f"   (the sample holds the three 0.025 Hz points, the costliest for both; a naive"
          f" extrapolation, {t_base_all:.0f} s for the baseline, is biased and not claimed)")
    print(f"   largest |b_ours - b_DOP853| on the sample: {diff:.2e}; our error estimates"
          f" <= {max(r.error_estimate for r in ours):.1e} (first point {est:.1e})")
    worst = max(r.steps for r in ours)
    print(f"   RK4 steps per point: {min(r.steps for r in ours)} to {worst}")
    print(f"   Gauss-Legendre 6 (method='gauss6'): {t_g6:.1f} s for all points, all cores;"
          f" sample {t_g6_sample:.2f} s on 1 core: {t_base_sample / t_g6_sample:.2f}x vs DOP853,"
          f" {t_ours_sample_serial / t_g6_sample:.2f}x vs RK4; agreement with DOP853 {diff_g6:.1e};"
          f" steps {min(r.steps for r in g6)} to {max(r.steps for r in g6)}")


def chart_bench(quick: bool):
    model = build_model(table1_plant(8500.0), PaperFormulation())
    nx = ny = 12 if quick else 24
    x = np.linspace(3.0, 8.0, nx)
    y = np.linspace(5500.0, 8500.0, ny)
    times = {}
    for w in (1, 2):
        t0 = time.perf_counter()
        chart(model, "speed_hz", x, "engine.crankshaft.inertia.zz", y, accuracy=1e-8,
              progress=False, allow_nonphysical=ALLOW, workers=w)
        times[w] = time.perf_counter() - t0
    n = nx * ny
    print(f"2. Chart {ny} x {nx} (speed 3-8 Hz x JB0_33), accuracy 1e-8")
    print(f"   1 core: {n / times[1]:7.1f} points/s; 2 cores: {n / times[2]:7.1f} points/s;"
          f" speed-up {times[1] / times[2]:.2f} (target 1.8)")
    print(f"   a 200 x 200 chart would take about {40000 / (n / times[2]) / 60:.0f} min on 2 cores")


def kernel(quick: bool):
    model = build_model(table1_plant(5666.667), PaperFormulation())
    s = model.system(model.values({"speed_hz": 1.0}))
    steps = 4096 if quick else 16384
    monodromy_rk4(s, 64)
    t0 = time.perf_counter()
    monodromy_rk4(s, steps)
    t = time.perf_counter() - t0
    m, n = 12, 6
    # per step: 3 products in the step matrix, 1 in the ordered product, 2 solves with M
    flops = steps * (4 * 2 * m**3 + 2 * (2 * n**3 / 3 + 2 * n * n * 2 * n) + 6 * m * m)
    A = np.random.default_rng(0).normal(size=(1500, 1500))
    A @ A
    t0 = time.perf_counter()
    for _ in range(3):
        A @ A
    tm = (time.perf_counter() - t0) / 3
    rate_mm = 2 * 1500**3 / tm
    rate = flops / t
    print("3. Kernel efficiency (RK4 monodromy, 6-DOF paper model)")
    print(f"   {t / steps * 1e6:.1f} us per step, {flops / steps:.0f} flop per step:"
          f" {rate / 1e9:.2f} GFLOP/s")
    print(f"   numpy dense 1500 x 1500 matmul: {rate_mm / 1e9:.1f} GFLOP/s;"
          f" kernel at {100 * rate / rate_mm:.1f} % of it")


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    import os

    print(f"machine: {os.cpu_count()} cores; numpy {np.__version__}")
    kernel(quick)
    chart_bench(quick)
    figure7(quick)
