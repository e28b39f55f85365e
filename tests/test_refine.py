"""A coarse sweep refined between grid speeds finds the instability intervals of a fine
grid, with edges to the tolerance, on undamped and damped engines; each refined interval
is unstable by a second integrator."""

from pathlib import Path

import numpy as np
import pytest

from enginemount.execution.context import RunContext
from enginemount.models import PaperFormulation, build_model
from enginemount.monodromy.driver import floquet
from enginemount.plant.engine import table1_plant
from enginemount.preparation.model import model_for
from enginemount.problem.loader import load_problem
from enginemount.stability.refine import RefineOptions
from enginemount.stability.sweeps import SweepOptions, sweep

ALLOW = frozenset({"engine.crankshaft"})
FINE = 0.004
#: In this process, no progress bar; the grid alone, and refined (the sweep's defaults).
SERIAL = RunContext(workers=1, progress=False)
GRID = SweepOptions(1e-8, refine_peaks=False)
REFINED = SweepOptions(1e-8, refine_peaks=False, refine=RefineOptions())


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
    coarse = sweep(m, np.arange(3.0, 8.0001, 0.5), series,
                   SweepOptions(1e-8, refine_peaks=False, allow_nonphysical=ALLOW,
                                refine=RefineOptions(edge_tolerance_hz=1e-3)), SERIAL)
    fine = sweep(m, np.arange(3.0, 8.0001, FINE), series,
                 SweepOptions(1e-8, refine_peaks=False, allow_nonphysical=ALLOW), SERIAL)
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


PROBLEMS = Path(__file__).resolve().parent.parent / "problems"
STEP = 0.002          # the fine reference grid, Hz


def _intervals_with_peaks(res, s=0):
    f, j = res.speeds_hz, res.instability_factor[s]
    return [(lo, hi, float(j[(f >= lo - 1e-9) & (f <= hi + 1e-9)].max()))
            for lo, hi in res.grid_intervals(s)]


def test_close_combination_tongues_keep_their_stable_gaps():
    """The inline-4 of problems/inline4-close-tongues.yaml on its 0.25 Hz grid, refined,
    against a 0.002 Hz sweep (the independent reference): every tongue with peak j - 1
    above 1e-3 is found with both edges within 0.005 Hz, and no speed stable by more than
    the edge tolerance lies inside a reported interval. The case has grid intervals that
    hold two and three tongues with stable gaps between them (the old refinement merged
    them: everything between the first edge found and the unstable grid speed)."""
    problem = load_problem(PROBLEMS / "inline4-close-tongues.yaml")
    m = model_for(problem)
    grid = problem.analysis.speeds()
    coarse = sweep(m, grid, options=REFINED, context=SERIAL)
    fine = sweep(m, np.arange(grid[0], grid[-1] + 1e-9, STEP), options=GRID, context=SERIAL)
    ref = coarse.refined[0]
    truth = [iv for iv in _intervals_with_peaks(fine) if iv[2] - 1 > 1e-3]
    assert ref.skipped == 0
    # the case is what it claims: some grid interval holds several tongues
    per_cell = np.bincount(np.searchsorted(grid, [lo for lo, _, _ in truth]))
    assert per_cell.max() >= 3
    for lo, hi, peak in truth:
        match = [r for r in ref.intervals if r[0] <= hi + STEP and r[1] >= lo - STEP]
        assert match, (lo, hi, peak, ref.intervals)
        assert lo - STEP - 5e-3 <= match[0][0] <= lo + 5e-3, (lo, match)
        assert hi - 5e-3 <= match[-1][1] <= hi + STEP + 5e-3, (hi, match)
    unstable = fine.speeds_hz[fine.unstable[0]]
    for lo, hi, _ in ref.intervals:
        inside = fine.speeds_hz[(fine.speeds_hz > lo) & (fine.speeds_hz < hi)
                                & ~fine.unstable[0]]
        far = [x for x in inside if np.abs(unstable - x).min() > 1e-3 + STEP]
        assert not far, (lo, hi, far)
    # the widest stable gaps inside grid intervals are stable by a second integrator
    pairs = zip(truth, truth[1:], strict=False)
    gaps = sorted(((b[0] - a[1], 0.5 * (a[1] + b[0])) for a, b in pairs
                   if np.searchsorted(grid, a[1]) == np.searchsorted(grid, b[0])),
                  reverse=True)[:3]
    idx = m.parameters.index("speed_hz")
    for _, x in gaps:
        v = m.values({})
        v[idx] = x
        r = floquet(m.system(v), accuracy=1e-9, method="rk4")
        assert r.instability_factor <= 1 + max(r.error_estimate, 1e-9), x
        assert not any(a < x < b for a, b, _ in ref.intervals), x


def _chain(n: int, eps: float = 0.1):
    """n unit masses in a spring chain (squared natural frequencies the eigenvalues of
    the chain matrix, in Hz^2 times (2 pi)^2), its first spring modulated by ``eps`` at
    the frequency ``p`` (Hz): one Function ``(t, p) -> (M, D, K, F)`` for every ``p``."""
    import casadi as ca

    t, p = ca.SX.sym("t"), ca.SX.sym("p")
    k0 = (np.diag(np.full(n, 2.0)) - np.diag(np.ones(n - 1), 1)
          - np.diag(np.ones(n - 1), -1)) * (2 * np.pi) ** 2
    k1 = np.zeros((n, n))
    k1[0, 0] = (2 * np.pi) ** 2
    K = ca.DM(k0) + eps * ca.cos(2 * np.pi * p * t) * ca.DM(k1)
    fun = ca.Function("chain", [t, p], [ca.DM.eye(n), ca.DM.zeros(n, n), K,
                                         ca.DM.zeros(n)])
    modes = np.sqrt(np.linalg.eigvalsh(k0)) / (2 * np.pi)
    return fun, modes


@pytest.mark.parametrize("n", [1, 2, 7])
def test_refinement_on_periodic_chains_of_any_size(n):
    """Parametrically excited chains, n = 1, 2, 7, on a grid of modulation frequencies
    (resonances up to order 4, which the range holds): the refined intervals hold every
    tongue of a fine sweep with peak j - 1 > 1e-3, edges within 0.005 Hz, and no
    frequency stable by more than the tolerance (checked 1e-5 Hz apart where the fine
    grid steps over a tongue)."""
    from enginemount import PeriodicSystem
    from enginemount.monodromy.driver import floquet_many
    from enginemount.stability.branches import krein_signatures
    from enginemount.stability.refine import refine_intervals

    fun, modes = _chain(n)

    def run(speeds):
        return floquet_many([PeriodicSystem.from_function(fun, 1.0 / f, [f]) for f in speeds],
                            1e-9)

    def spectrum(speeds, results):
        w, kappa = krein_signatures(np.stack([r.monodromy for r in results]), np.eye(n))
        return list(zip(w, kappa, strict=True))

    lo = 0.9 * modes.min()
    hi = lo + 2.0
    grid = np.arange(lo, hi, 0.25 * modes.min())
    res = run(grid)
    ref = refine_intervals(run, grid, res, [r.error_estimate for r in res], modes,
                           spectrum=spectrum, max_order=4)
    fine_f = np.arange(grid[0], grid[-1], 0.002)
    fine = run(fine_f)
    j = np.array([r.instability_factor for r in fine])
    unst = j > 1 + np.maximum([r.error_estimate for r in fine], 1e-10)
    assert unst.any()
    starts = np.flatnonzero(np.diff(np.r_[0, unst.astype(int)]) == 1)
    stops = np.flatnonzero(np.diff(np.r_[unst.astype(int), 0]) == -1)
    assert ref.skipped == 0
    for a, b in zip(starts, stops, strict=True):
        if j[a:b + 1].max() - 1 <= 1e-3:
            continue
        f_lo, f_hi = fine_f[a], fine_f[b]
        match = [r for r in ref.intervals if r[0] <= f_hi + 0.002 and r[1] >= f_lo - 0.002]
        assert match, (f_lo, f_hi, ref.intervals)
        assert f_lo - 0.007 <= match[0][0] <= f_lo + 0.005
        assert f_hi - 0.005 <= match[-1][1] <= f_hi + 0.007
    us = fine_f[unst]
    for a, b, _ in ref.intervals:
        inside = fine_f[(fine_f > a) & (fine_f < b) & ~unst]
        for x in inside:
            if np.abs(us - x).min() > 1e-3 + 0.002:
                # a tongue narrower than the fine grid: look closer, 1e-5 Hz apart
                near = run(np.linspace(x - 1e-3, x + 1e-3, 201))
                assert any(r.instability_factor > 1 + max(r.error_estimate, 1e-10)
                           for r in near), (a, b, x)


def test_an_open_tongue_at_the_highest_order_searched_is_a_warning():
    """With max_order: 2 the close-tongue engine's order-2 combination tongues are at the
    limit: the summary warns, naming the key (higher orders may be open too)."""
    from dataclasses import replace

    from enginemount.analyses.runner import run_problem

    problem = load_problem(PROBLEMS / "inline4-close-tongues.yaml")
    spec = problem.analysis.model_copy(update={"max_order": 2,
                                               "speeds_hz": [6.75, 7.0, 7.25]})
    res = run_problem(replace(problem, analysis=spec))
    orders = [r["order"] for d in res.per_series()
              for rs in d["refinement"]["resonances_per_interval"] for r in rs]
    assert orders and max(orders) >= 2
    assert any("raise analysis.max_order" in w for w in res.warnings), res.warnings


def test_the_refinement_runs_on_the_runs_executor():
    """Every round of extra points goes to the executor the sweep was given (here a
    thread pool standing in for Dask's ``client.get_executor()``), and the intervals are
    those of the same sweep in this process."""
    from concurrent.futures import ThreadPoolExecutor

    class Counting(ThreadPoolExecutor):
        submitted = 0

        def submit(self, fn, /, *args, **kwargs):
            Counting.submitted += 1
            return super().submit(fn, *args, **kwargs)

    problem = load_problem(PROBLEMS / "inline4-close-tongues.yaml")
    m = model_for(problem)
    grid = np.arange(6.0, 7.01, 0.25)
    here = sweep(m, grid, options=REFINED, context=SERIAL)
    with Counting(2) as ex:
        there = sweep(m, grid, options=REFINED,
                      context=RunContext(executor=ex, progress=False))
    ref = there.refined[0]
    assert ref.intervals == here.refined[0].intervals and len(ref.intervals) >= 5
    assert ref.points > 0 and Counting.submitted >= 1 + ref.rounds


def test_without_rigid_body_modes_the_grid_runs_are_reported():
    """No positive rigid-body frequency (nothing to put the multipliers on): the
    refinement reports the runs of unstable grid speeds, first to last, as the grid gives
    them, and searches nothing."""
    from enginemount.stability.refine import refine_intervals

    speeds = np.arange(1.0, 2.01, 0.25)
    b = [np.array([m, 1 / m]) for m in (1.0, 1.2, 1.3, 1.0, 1.1)]
    out = refine_intervals(lambda fs: [], speeds, b, np.zeros(speeds.size), [])
    assert out.intervals == ((1.25, 1.5, 1.3), (2.0, 2.0, 1.1))
    assert out.points == 0 and out.resonances == ((), ())
