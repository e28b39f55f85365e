"""A coarse sweep refined between grid speeds finds the instability intervals of a fine
grid, with edges to the tolerance, on undamped and damped engines; each refined interval
is unstable by a second integrator."""

import numpy as np
import pytest

from enginemount.analyses.sweep import sweep
from enginemount.models import PaperFormulation, build_model
from enginemount.monodromy.driver import floquet
from enginemount.plant.engine import table1_plant

ALLOW = frozenset({"engine.crankshaft"})
FINE = 0.004


def model(damping: float = 0.0):
    plant = table1_plant(5666.667)
    if damping:
        from dataclasses import replace

        from enginemount.plant.engine import Damping3

        m = plant.mounts
        plant = replace(plant, mounts=replace(m, damping=Damping3(damping, damping, damping)))
    return build_model(plant, PaperFormulation())


@pytest.mark.parametrize("damping, zz", [(0.0, 5666.667), (0.0, 6800.0), (500.0, 5666.667),
                                      (1000.0, 5666.667)])
def test_coarse_refined_sweep_finds_the_fine_grid_intervals(damping, zz):
    m = model(damping)
    series = [("s", {"engine.crankshaft.inertia.zz": zz})]
    coarse = sweep(m, np.arange(3.0, 8.0001, 0.5), series, accuracy=1e-8, progress=False,
                   refine_peaks=False, allow_nonphysical=ALLOW, workers=1, refine=True,
                   edge_tolerance_hz=1e-3)
    fine = sweep(m, np.arange(3.0, 8.0001, FINE), series, accuracy=1e-8, progress=False,
                 refine_peaks=False, allow_nonphysical=ALLOW, workers=1)
    refined = coarse.refined[0].intervals
    assert coarse.refined[0].skipped == 0
    assert fine.grid_intervals(0), "the case must have instability intervals to find"
    # the 0.5 Hz grid alone misses some of them
    assert len(coarse.grid_intervals(0)) < len(fine.grid_intervals(0))
    for lo, hi in fine.grid_intervals(0):
        sel = (fine.speeds_hz >= lo - 1e-9) & (fine.speeds_hz <= hi + 1e-9)
        if fine.instability_factor[0][sel].max() - 1 <= 2e-3:
            continue
        match = [r for r in refined if r[0] <= hi + FINE and r[1] >= lo - FINE]
        assert match, (lo, hi, refined)
        r_lo, r_hi = match[0][0], match[-1][1]
        # the true edge lies within one fine step outside the fine grid's first/last point
        assert lo - FINE - 2e-3 <= r_lo <= lo + 2e-3, (lo, r_lo)
        assert hi - 2e-3 <= r_hi <= hi + FINE + 2e-3, (hi, r_hi)
    idx = m.parameters.index("speed_hz")
    for lo, hi, peak in refined:
        assert hi > lo and peak > 1
        v = m.values({"engine.crankshaft.inertia.zz": zz})
        v[idx] = 0.5 * (lo + hi)
        r = floquet(m.system(v), accuracy=1e-9, method="rk4")
        assert r.instability_factor > 1 + r.error_estimate, (lo, hi)
    assert coarse.refined[0].points > 0
