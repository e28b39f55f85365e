"""Check every point of the committed SDOF charts against a high-accuracy reference.

    python benchmarks/verify_charts.py [--quick]

``--quick``: the first 40 points of each chart (checks that the script runs).

For results/figure6 and results/figure6-consistent, recomputes each (delta, eps) point
with Gauss-Legendre order 24 at 1e-12 and counts the points where the committed
instability factor is further from the reference than the requested accuracy (exit 1
if any), and than its own error estimate (reported, with the worst ratio
|j - j_ref| / error_estimate: estimates are estimates).
"""

from __future__ import annotations

import csv
import json
import sys
import time
from pathlib import Path

import numpy as np

from enginemount.execution.chunks import Task
from enginemount.execution.context import RunContext
from enginemount.execution.evaluate import evaluate_points
from enginemount.models.sdof import SdofModel

ROOT = Path(__file__).resolve().parents[1]


def main(quick: bool = False) -> int:
    bad_total = 0
    print("chart: points, max |j - j_ref|, beyond the requested accuracy, beyond the"
          " point's own estimate (+ the reference's), worst ratio to the estimate")
    for name, formulation in (("figure6", "paper"), ("figure6-consistent", "consistent")):
        with open(ROOT / "results" / name / "chart.csv") as fh:
            rows = list(csv.DictReader(fh))
        if quick:
            rows = rows[:40]
        pts = [np.array([float(r["delta_dimless"]), float(r["eps_dimless"])]) for r in rows]
        j = np.array([float(r["instability_factor_dimless"]) for r in rows])
        est = np.array([float(r["error_estimate_dimless"]) for r in rows])
        model = SdofModel.build(1.0, 0.0, formulation)
        t0 = time.perf_counter()
        ref = evaluate_points(model, pts, Task(1e-12, method="gauss24"),
                              RunContext(progress=False))
        jr = np.array([r.instability_factor for r in ref])
        er = np.array([r.error_estimate for r in ref])
        acc = json.loads((ROOT / "results" / name / "summary.json").read_text())[
            "accuracy_requested"]
        excess = np.abs(j - jr) / (est + er)
        bad = int((np.abs(j - jr) > acc + er).sum())
        bad_total += bad
        print(f"{name}: {len(rows)} points (reference in {time.perf_counter() - t0:.0f} s),"
              f" max |j - j_ref| = {np.abs(j - jr).max():.2e}, beyond {acc:g}: {bad},"
              f" beyond own estimate: {int((excess > 1).sum())}, worst ratio"
              f" {excess.max():.1f}")
    return 1 if bad_total else 0


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv[1:]))
