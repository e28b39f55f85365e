"""The whole command-line run of the Figure 7 sweep against DOP853 one speed at a time,
measured in the same run, and the cost of its refinement.

    python benchmarks/sweep_refinement.py [--quick]

1. ``enginemount run figure7.yaml --out DIR``, where ``figure7.yaml`` is the analysis
   ``figure7`` of ``problems/paper-engine-study.yaml`` as a file of its own (its view, what
   its results folder's ``problem.yaml`` holds: 400 speeds x 3 series, refined between
   grid speeds, figures and report written), wall-clock time of the process, start-up
   included; the fastest of three runs after a warm-up (``--quick``: one, cold).
2. The baseline a user would write (as in ``floquet_performance.py``): scipy solve_ivp
   (DOP853, rtol 1e-10, atol 1e-12) on the matrix ODE X' = P(t) X, one speed at a time,
   one core, at the same 1200 points (``--quick``: every 40th speed, and the whole set's
   time from a cost of ``c / f`` a point fitted to them). Printed: the ratio (target >=
   30).
3. The same problem with ``refine: false`` and the refinement's own counts: extra
   points, rounds (batches on the run's executor), candidates checked and skipped.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, os.path.dirname(__file__))

from enginemount.analyses.study import view_texts
from enginemount.examples import paper_engine_example
from enginemount.problem import load_problem
from floquet_performance import baseline  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
STUDY = ROOT / "problems" / "paper-engine-study.yaml"


def cli_run(problem: Path, out: Path) -> float:
    """Wall-clock seconds of ``enginemount run PROBLEM --out OUT`` in a new process."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "enginemount.cli", "run", str(problem), "--out",
                    str(out), "--no-progress"], check=True, capture_output=True)
    return time.perf_counter() - t0


def dop853(quick: bool) -> tuple[float, int]:
    """Seconds DOP853 takes for the Figure 7 set one speed at a time (scaled up from every
    40th speed with ``quick``), and the points actually run."""
    model = paper_engine_example(8500.0)
    speeds = np.arange(1, 401) * 0.025
    step = 40 if quick else 1
    run = speeds[step // 2::step] if quick else speeds
    points = [model.values({"speed_hz": f, "engine.crankshaft.inertia.zz": z})
              for z in (8500.0, 6800.0, 5666.666667) for f in run]
    t0 = time.perf_counter()
    per = []
    for v in points:
        t1 = time.perf_counter()
        baseline(model.system(v))
        per.append(time.perf_counter() - t1)
    if not quick:
        return time.perf_counter() - t0, len(points)
    # a point costs about c / f (the period's length): c fitted on the points run, summed
    # over the whole set
    c = float(np.median(np.array(per) * np.tile(run, 3)))
    return 3 * c * float(np.sum(1.0 / speeds)), len(points)


def main() -> None:
    quick = "--quick" in sys.argv
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        figure7 = tmp / "figure7.yaml"
        figure7.write_text(view_texts(load_problem(STUDY))["figure7"])
        data = load_problem(STUDY, "figure7").source
        data["analysis"]["refine"] = False
        plain = tmp / "plain.yaml"
        plain.write_text(yaml.safe_dump(data, sort_keys=False))
        if not quick:
            cli_run(figure7, tmp / "warm")           # compile cache, page cache
        runs = 1 if quick else 3
        t_cli = min(cli_run(figure7, tmp / f"r{k}") for k in range(runs))
        t_plain = min(cli_run(plain, tmp / f"p{k}") for k in range(runs))
        summary = json.loads((tmp / "r0" / "summary.json").read_text())
    t_dop, n_dop = dop853(quick)
    print(f"Figure 7 sweep, command line (fastest of {runs}), start-up included:")
    print(f"   enginemount run figure7.yaml (paper-engine-study's figure7) {t_cli:7.2f} s")
    print(f"   the same with refine: false                                {t_plain:7.2f} s "
          f"(refinement {t_cli - t_plain:+.2f} s)")
    scaled = " (every 40th speed, c/f fit)" if quick else ""
    print(f"   DOP853 one speed at a time, 1 core{scaled}: {t_dop:7.2f} s ({n_dop} points run)")
    print(f"   ratio DOP853 / enginemount run: {t_dop / t_cli:.1f}x (target >= 30x)")
    for s in summary["series"]:
        ref = s["refinement"]
        print(f"   {s['label']:10s} {ref['extra_points']:4d} extra points in "
              f"{ref.get('rounds', '?')} rounds, {ref['collision_candidates_checked']} "
              f"candidates checked, {ref['collision_candidates_skipped']} skipped; "
              f"unstable {s['unstable_intervals_hz']}")
    print(f"   warnings: {summary.get('warnings', [])}")


if __name__ == "__main__":
    main()
