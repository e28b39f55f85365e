"""Check every point of the committed SDOF charts against a high-accuracy reference.

    python benchmarks/verify_charts.py

For results/figure6 and results/figure6-consistent, recomputes each (delta, eps) point
with Gauss-Legendre order 24 at 1e-12 and counts the points where the committed
instability factor is further from the reference than its own error estimate. Prints
the worst ratio |j - j_ref| / error_estimate; a value <= 1 means every estimate held.
"""

from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

import numpy as np

from enginemount.analyses import evaluate_points
from enginemount.models.sdof import SdofModel

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    bad_total = 0
    for name, formulation in (("figure6", "paper"), ("figure6-consistent", "consistent")):
        rows = list(csv.DictReader(open(ROOT / "results" / name / "chart.csv")))
        pts = [np.array([float(r["delta_dimless"]), float(r["eps_dimless"])]) for r in rows]
        j = np.array([float(r["instability_factor_dimless"]) for r in rows])
        est = np.array([float(r["error_estimate_dimless"]) for r in rows])
        model = SdofModel.build(1.0, 0.0, formulation)
        t0 = time.perf_counter()
        ref = evaluate_points(model, pts, 1e-12, progress=False, method="gauss24")
        jr = np.array([r.instability_factor for r in ref])
        er = np.array([r.error_estimate for r in ref])
        excess = np.abs(j - jr) / (est + er)
        bad = int((excess > 1).sum())
        bad_total += bad
        print(f"{name}: {len(rows)} points, reference in {time.perf_counter() - t0:.0f} s;"
              f" max |j - j_ref| = {np.abs(j - jr).max():.2e}; points beyond their estimate"
              f" (+ the reference's): {bad}; worst ratio {excess.max():.2f}")
    return 1 if bad_total else 0


if __name__ == "__main__":
    sys.exit(main())
