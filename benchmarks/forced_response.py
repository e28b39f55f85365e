"""Benchmark: periodic forced response by collocation, shooting, and brute-force time
integration to steady state (scipy solve_ivp on the damped system from rest until the
transients have decayed), at equal accuracy, in one run. Prints times and ratios.

    python benchmarks/forced_response.py [--quick]

``--quick``: one repetition each and no brute-force integration (it checks that the
benchmark runs, as the test suite does; it measures nothing).

Problem: the analysis ``response`` of problems/paper-engine-forced-study.yaml (Table 1
engine with illustrative damping and unbalance, consistent formulation, 10 Hz). Accuracy
is measured against a fine collocation solution (128 x 2 intervals, degree 7) as
max |x - x_ref| / max |x_ref|.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from enginemount.preparation.model import model_for
from enginemount.problem import load_problem
from enginemount.response.periodic import periodic_response

TARGET = 1e-8


def timed(fn, repeat=3):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def err(r, ref):
    x = np.vstack([r.q, r.qdot]) if hasattr(r, "q") else r
    xr = np.vstack([ref.q, ref.qdot])
    return float(np.abs(x - xr).max() / np.abs(xr).max())


def main(quick: bool = False):
    repeat = 1 if quick else 3
    problem = load_problem(Path(__file__).resolve().parents[1] / "problems"
                           / "paper-engine-forced-study.yaml", "response")
    model = model_for(problem)
    s = model.system(model.values({"speed_hz": problem.analysis.speed_hz}))
    ref = periodic_response(s, "collocation", intervals=128, degree=7)
    mult = ref.multipliers

    rows = []
    for intervals in (8, 16, 32, 64):
        t, r = timed(lambda i=intervals: periodic_response(s, "collocation", intervals=i,
                                                           degree=4, multipliers=mult),
                     repeat)
        e = err(r, ref)
        if e <= TARGET:
            rows.append((f"collocation (degree 4, {intervals} -> {2 * intervals} intervals)",
                         t, e))
            break
    for steps in (100, 200, 400, 800, 1600):
        t, r = timed(lambda n=steps: periodic_response(s, "shooting", steps=n,
                                                       multipliers=mult), repeat)
        e = err(r, ref)
        if e <= TARGET:
            rows.append((f"shooting (RK4, {steps} -> {2 * steps} steps)", t, e))
            break

    T = s.period
    n = s.n

    def rhs(tt, x):
        c = s.evaluate([tt])
        a = np.linalg.solve(c.M[0], c.F[0] - c.D[0] @ x[n:] - c.K[0] @ x[:n])
        return np.r_[x[n:], a]

    decay = -np.log(np.abs(mult).max()) / T
    periods = int(np.ceil(-np.log(TARGET / 10) / (decay * T)))

    def brute():
        return solve_ivp(rhs, (0, periods * T), np.zeros(2 * n), method="DOP853", rtol=1e-10,
                         atol=1e-14, t_eval=(periods - 1) * T + ref.t)

    if not quick:
        t, sol = timed(brute, repeat=1)
        rows.append((f"solve_ivp DOP853 from rest, {periods} periods", t, err(sol.y, ref)))

    base = rows[-1][1]
    print(f"periodic response at {problem.analysis.speed_hz:g} Hz, target accuracy {TARGET:g}")
    print(f"{'method':58s} {'time (s)':>10s} {'error':>10s} {'speed-up vs solve_ivp':>22s}")
    for name, t, e in rows:
        print(f"{name:58s} {t:10.4f} {e:10.2e} {base / t:22.1f}")


if __name__ == "__main__":
    import sys

    main("--quick" in sys.argv[1:])
