"""Benchmark: the best objective against the number of starts and the wall time, at 4,
12 and 24 design variables, and the global search (``starts: auto``) against the local
solve (``starts: 1``, the named baseline) in the same run.

    python benchmarks/global_search.py [--quick] [--workers N] [--inline4]

Cases: ``optimize_vs_slsqp.problem_data`` (paper-engine-design-study's ``optimize`` on 4
speeds, 5.55-5.7 Hz, an 8 x degree-3 mesh, one round): 4 variables (the bundled
symmetric k_z, k_y, c_z, c_y), 12 (stiffness per mount and axis, damping at its start)
and 24 (stiffness and damping per mount and axis). For each: ``starts`` 1, 4, 12 and
``auto``, each verified (the 4x denser grid, shooting, the sag limit), the multi-starts
on ``--workers`` local lanes (default 2). Printed per run: the final objective, whether
it is verified, the local solves, the distinct local optima, the wall time and its ratio
to the local solve's. Then the nested check: the 4-variable space lies inside the
24-variable one, and the 12-variable space's symmetric design (k_z, k_y of the group,
the damping at its start) inside the 12: each must end no higher than the best of the
space inside it, to 1e-3 relative.

``--inline4``: also the bundled problems/inline4-optimize.yaml (24 variables, 8 speeds,
16 x 4 mesh, a mode window, the outer loop on) through ``enginemount.run``, ``starts``
1 against ``auto`` on ``--workers`` lanes, with the load average before and after (the
issue's target: at most 5 minutes on 2 cores).

``--quick``: the three cases on one speed, a 4 x degree-2 mesh and 8 Ipopt iterations,
``starts`` 1 and ``auto`` only, unverified, in this process: the table's shape in
seconds (a test runs it on 4 and 24 variables), not its numbers.
"""

from __future__ import annotations

import copy
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from enginemount.design.optimizer import optimize_mounts  # noqa: E402
from enginemount.design.spec import design_problem  # noqa: E402
from enginemount.design.starts import parallel_starts  # noqa: E402
from enginemount.execution.local import LocalExecutor  # noqa: E402
from enginemount.preparation.model import model_for  # noqa: E402
from enginemount.problem import load_problem, parse_problem  # noqa: E402
from optimize_vs_slsqp import problem_data  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CASES = (4, 12, 24)


def case_data(n_vars: int, quick: bool) -> dict:
    """The ``n_vars``-variable case; ``-12``: the symmetric design inside the 12-variable
    space (k_z, k_y of the group, the damping at its start)."""
    data = problem_data(4 if n_vars == -12 else n_vars)
    if n_vars == -12:
        data["analysis"]["design"] = data["analysis"]["design"][:2]
    if quick:
        data["analysis"].update({"speeds_hz": [5.6], "intervals": 4, "degree": 2,
                                 "max_iter": 8})
    return data


def solve(data: dict, starts, workers: int, verify: bool) -> dict:
    """One run: ``objective`` (N^2), ``verified``, ``local_solves``, ``optima``,
    ``wall_s`` (NLP build, search, outer loop and verification)."""
    problem = parse_problem(data)
    model = model_for(problem)
    dp = replace(design_problem(problem.analysis), starts=starts)
    t0 = time.perf_counter()
    if starts == 1 or workers < 2:
        res = optimize_mounts(model, dp, verify=verify)
    else:
        with LocalExecutor(workers) as ex:
            res = optimize_mounts(model, dp, verify=verify,
                                  solve_starts=parallel_starts(ex, model))
    wall = time.perf_counter() - t0
    return {"objective": res.objective_final, "verified": res.success,
            "verdict": res.verdict, "wall_s": wall,
            "local_solves": 1 if res.search is None else res.search.local_solves,
            "optima": len(res.local_optima) or 1}


def table(quick: bool = False, workers: int = 2, cases=CASES) -> dict:
    """The runs of every case; printed as they end. Returns ``{(n, starts): row}``."""
    counts = (1, "auto") if quick else (1, 4, 12, "auto")
    print(f"{'variables':>9s} {'starts':>6s} {'objective (N^2)':>16s} {'verdict':>15s} "
          f"{'local solves':>12s} {'optima':>6s} {'wall (s)':>9s} {'/ starts 1':>10s}")
    solve(case_data(4, True), 1, 1, False)        # warm-up: imports and compiled kernels
    rows = {}
    for n in cases:
        for starts in counts:
            row = solve(case_data(n, quick), starts, 1 if quick else workers, not quick)
            rows[n, starts] = row
            ratio = row["wall_s"] / rows[n, 1]["wall_s"]
            print(f"{n:9d} {starts!s:>6s} {row['objective']:16.6g} {row['verdict']:>15s} "
                  f"{row['local_solves']:12d} {row['optima']:6d} {row['wall_s']:9.1f} "
                  f"{ratio:10.2f}", flush=True)
    return rows


def nested(rows: dict, workers: int) -> None:
    """Each space against the best of the space inside it (module docstring)."""
    inner12 = solve(case_data(-12, False), "auto", workers, True)["objective"]
    print("\nNested spaces (starts: auto; no worse than the inner space's best, to 1e-3):")
    for outer, inner, label in ((24, min(r["objective"] for (n, _), r in rows.items()
                                          if n == 4), "the 4-variable space's best"),
                                (12, inner12, "its symmetric k_z, k_y design")):
        f = rows[outer, "auto"]["objective"]
        print(f"  {outer} variables: {f:.6g} N^2 against {label}, {inner:.6g} N^2: "
              f"{f / inner - 1:+.3%} ({'holds' if f <= inner * (1 + 1e-3) else 'BROKEN'})")


def inline4(workers: int) -> None:
    """The bundled 24-variable, 8-speed problem through the run API (module docstring)."""
    from enginemount import run

    print(f"\nproblems/inline4-optimize.yaml (24 variables, 8 speeds), {workers} lanes:")
    base = None
    for starts in (1, "auto"):
        load = os.getloadavg()[0]
        data = copy.deepcopy(load_problem(ROOT / "problems" / "inline4-optimize.yaml").source)
        data["analysis"]["starts"] = starts
        problem = parse_problem(data)
        t0 = time.perf_counter()
        res = run(problem, workers=workers)
        wall = time.perf_counter() - t0
        base = wall if base is None else base
        s = res.summary()
        print(f"  starts {starts!s:>4s}: {s['objective_final']:.6g} N^2, {s['verdict']}, "
              f"{wall:.1f} s wall ({wall / base:.2f} x starts 1; target 300 s), load average "
              f"{load:.2f} before, {os.getloadavg()[0]:.2f} after", flush=True)


def main(argv) -> None:
    quick = "--quick" in argv
    workers = int(argv[argv.index("--workers") + 1]) if "--workers" in argv else 2
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    rows = table(quick, workers)
    if not quick:
        nested(rows, workers)
    if "--inline4" in argv:
        inline4(workers)


if __name__ == "__main__":
    main(sys.argv[1:])
