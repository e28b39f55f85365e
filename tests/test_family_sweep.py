"""Sweeps and charts of a user's family (issue 27, item 3): the Ince-Strutt diagram
against scipy's Mathieu characteristic values, the refined intervals against fine
sweeps, a family at n = 1, 2, 7 (and 60) against a loop of ``floquet``, the inputs
refused in one line, the figures."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.figure import Figure
from scipy.special import mathieu_a, mathieu_b

import enginemount
from enginemount import PeriodicSystem, floquet, floquet_many
from enginemount.stability.family import chart, sweep

MATHIEU = PeriodicSystem(M=1.0, D=0.0, K=lambda t, p: p[0] - 2 * p[1] * np.cos(2 * t),
                         period=np.pi, parameter_values=[1.0, 0.0])


def mathieu(a, q):
    """Mathieu's equation as a callable family of named parameters."""
    return PeriodicSystem(1.0, 0.0, lambda t: a - 2 * q * np.cos(2 * t), period=np.pi)


def curves(q: float) -> np.ndarray:
    """a_0, b_1, a_1, b_2, a_2, b_3, a_3 at q, ascending (scipy)."""
    return np.array([mathieu_a(0, q)] + [f(m, q) for m in (1, 2, 3)
                                         for f in (mathieu_b, mathieu_a)])


def test_ince_strutt_edges_agree_with_scipy_to_1e_9():
    """Every transition curve m = 0..3 crossing each row of the chart, refined from a
    grid 0.5 apart (a_0 and b_1 share one grid interval at q = 1 and 4)."""
    qs = [0.5, 1.0, 2.0, 4.0]
    c = chart(MATHIEU, x=("p[0]", np.arange(-5.0, 10.51, 0.5)), y=("p[1]", qs),
              accuracy=1e-12, tolerance=1e-11, workers=1)
    worst = 0.0
    for q, row in zip(qs, c.intervals, strict=True):
        edges = np.array([e for lo, hi, _ in row for e in (lo, hi) if -5.0 < e < 10.5])
        ref = curves(q)
        ref = ref[(ref > -5.0) & (ref < 10.5)]     # a_3(4) = 10.67 lies beyond the grid
        assert edges.size == ref.size >= 6, (q, edges, ref)
        worst = max(worst, float(np.abs(edges - ref).max()))
    assert worst <= 1e-9
    # the chart's rows are the sweeps of the same rows
    one = sweep(MATHIEU, "p[0]", np.arange(-5.0, 10.51, 0.5), {"p[1]": 1.0}, accuracy=1e-12,
                tolerance=1e-11, workers=1)
    assert one.intervals == c.intervals[1]


def test_callable_family_keeps_the_stable_gap_between_tongues_of_one_grid_interval():
    """At q = 1 the stable band (a_0, b_1) = (-0.455, -0.110) lies between the grid
    values -0.5 and 0, both unstable (tongues k = 0 and 1): two intervals, not one."""
    s = sweep(mathieu, "a", np.arange(-2.0, 5.01, 0.5), {"q": 1.0}, accuracy=1e-12,
              tolerance=1e-10, workers=1)
    ref = curves(1.0)
    lo, hi = [iv[1] for iv in s.intervals[:2]], [iv[0] for iv in s.intervals[1:3]]
    assert abs(lo[0] - ref[0]) <= 1e-9 and abs(hi[0] - ref[1]) <= 1e-9
    gap = floquet(mathieu(-0.3, 1.0), accuracy=1e-12)
    assert gap.instability_factor <= 1 + 1e-10
    assert not any(a <= -0.3 <= b for a, b, _ in s.intervals)
    assert s.refinement.resonances[0] == ((1, 1, 0),) and s.refinement.resonances[1] == \
        ((1, 1, 1),)


def test_a_narrow_tongue_between_grid_values_is_found_and_refined():
    """Mathieu's tongue m = 3 at q = 0.1 is 3.1e-5 wide (peak j - 1 = 8e-6), 0.025 from
    the nearest grid value: found by the search between grid values, its edges within
    1e-9 of scipy's, and drawn (its peak marked: narrower than a pixel)."""
    s = sweep(mathieu, "a", np.linspace(8.9, 9.2, 13), {"q": 0.1}, accuracy=1e-12,
              tolerance=1e-10, workers=1)
    assert not s.unstable.any()
    (lo, hi, peak), = s.intervals
    assert abs(lo - mathieu_b(3, 0.1)) <= 1e-9 and abs(hi - mathieu_a(3, 0.1)) <= 1e-9
    assert s.refinement.resonances == (((1, 1, 3),),)
    ax = s.plot().axes[0]
    assert ax.get_ylabel().startswith("j - 1") and "j - 1 up to 8.18e-06" in repr(s)


def _pair(W, c=0.002):
    K0, K1 = np.diag([1.0, 1.7 ** 2]), np.array([[0.0, 1.0], [1.0, 0.0]])
    return PeriodicSystem(M=np.eye(2), D=c * np.eye(2),
                          K=lambda t: K0 + 0.4 * np.cos(W * t) * K1, period=2 * np.pi / W)


def test_two_dof_sweep_of_the_forcing_frequency_against_a_fine_sweep():
    """A period that depends on the parameter (W, rad/s): the combination tongue at
    W = w1 + w2 and the second-order tongue at W = w2 (between grid values) found on an
    11-value grid; no value of a 1001-value sweep stable by more than its error lies
    inside an interval, and every unstable one lies inside."""
    s = sweep(_pair, "W", np.linspace(1.5, 4.0, 11), accuracy=1e-10, tolerance=1e-6,
              workers=1)
    fine = np.linspace(1.5, 4.0, 1001)
    res = floquet_many([_pair(W) for W in fine[::5]], accuracy=1e-10)
    j = np.array([r.instability_factor for r in res])
    err = np.array([r.error_estimate for r in res])
    unstable = j > 1 + np.maximum(err, 1e-10)
    inside = np.array([any(lo - 1e-6 <= W <= hi + 1e-6 for lo, hi, _ in s.intervals)
                       for W in fine[::5]])
    assert unstable.any() and np.array_equal(unstable, inside)
    kinds = {r for group in s.refinement.resonances for r in group}
    assert (1, 2, 1) in kinds and (2, 2, 2) in kinds


def _trio(W):
    """Three oscillators (1, 1.12, 1.7 rad/s) coupled by one modulated spring matrix:
    combination tongues 0.03 to 0.07 apart."""
    K0, K1 = np.diag([1.0, 1.12 ** 2, 1.7 ** 2]), np.ones((3, 3)) - np.eye(3)
    return PeriodicSystem(M=np.eye(3), D=0.001 * np.eye(3),
                          K=lambda t: K0 + 0.15 * np.cos(W * t) * K1, period=2 * np.pi / W)


def test_close_tongues_of_a_family_against_a_fine_sweep():
    """From an 8-value grid 0.2 rad/s apart: five tongues (modes 1 + 1, 1 + 2, 2 + 2, 1 + 3,
    2 + 3), two of them 0.001 to 0.002 wide between grid values, the stable gaps of 0.025
    and 0.067 inside grid intervals kept; against 701 values 0.002 apart: no stable
    value inside an interval, no unstable one outside, every edge within 0.002."""
    s = sweep(_trio, "W", np.arange(1.8, 3.21, 0.2), accuracy=1e-10, tolerance=1e-5,
              workers=1)
    fine = np.linspace(1.8, 3.2, 701)
    K0, K1 = np.diag([1.0, 1.12 ** 2, 1.7 ** 2]), np.ones((3, 3)) - np.eye(3)
    shared = PeriodicSystem(M=np.eye(3), D=0.001 * np.eye(3), period=np.pi,
                            K=lambda t, p: K0 + 0.15 * np.cos(p[0] * t) * K1,
                            parameter_values=[2.0])        # one Function for the 701
    res = floquet_many([shared.with_parameters([W], period=2 * np.pi / W) for W in fine],
                       accuracy=1e-10)
    j = np.array([r.instability_factor for r in res])
    err = np.array([r.error_estimate for r in res])
    unstable = j > 1 + np.maximum(err, 1e-10)
    inside = np.array([any(lo <= W <= hi for lo, hi, _ in s.intervals) for W in fine])
    assert np.array_equal(unstable, inside)
    change = np.flatnonzero(np.diff(unstable.astype(int)))
    fine_edges = 0.5 * (fine[change] + fine[change + 1])
    edges = np.array([e for lo, hi, _ in s.intervals for e in (lo, hi)])
    assert edges.size == fine_edges.size == 10
    assert np.abs(edges - fine_edges).max() <= 0.002
    assert [r for group in s.refinement.resonances for r in group] == [
        (1, 1, 1), (1, 2, 1), (2, 2, 1), (1, 3, 1), (2, 3, 1)]


def _chain(eps, n=1, W=2.0):
    """n unit masses between fixed ends, the first spring modulated."""
    K0 = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K1 = np.zeros((n, n))
    K1[0, 0] = 1.0
    return PeriodicSystem(M=np.eye(n), D=0.01 * np.eye(n),
                          K=lambda t: K0 + eps * np.cos(W * t) * K1, period=2 * np.pi / W)


@pytest.mark.parametrize("n", [1, 2, 7, pytest.param(60, marks=pytest.mark.slow)])
def test_sweep_at_any_n_is_a_loop_of_floquet(n):
    eps = np.linspace(0.0, 1.2, 7 if n < 60 else 3)
    s = sweep(_chain, "eps", eps, {"n": n}, accuracy=1e-9, tolerance=1e-3, workers=1)
    loop = [floquet(_chain(e, n), accuracy=1e-9) for e in eps]
    j = np.array([r.instability_factor for r in loop])
    b = np.stack([r.multipliers for r in loop])
    assert s.multipliers.shape == (eps.size, 2 * n)
    assert np.abs(s.instability_factor - j).max() <= 1e-12 * max(1.0, j.max())
    assert np.abs(s.multipliers - b).max() <= 1e-12 * max(1.0, np.abs(b).max())
    # every unstable grid value lies in an interval, every stable one outside
    for e, u in zip(s.values, s.unstable, strict=True):
        assert u == any(lo <= e <= hi for lo, hi, _ in s.intervals)


def test_a_system_with_free_casadi_symbols_is_a_family_of_their_names():
    import casadi as ca

    t, a, q = ca.SX.sym("t"), ca.SX.sym("a"), ca.SX.sym("q")
    system = PeriodicSystem(1.0, 0.0, a - 2 * q * ca.cos(2 * t), period=np.pi, time=t,
                            parameters=ca.vertcat(a, q))
    assert system.parameter_names == ("a", "q")
    s = sweep(system, "a", np.linspace(0.5, 1.5, 6), {"q": 0.3}, accuracy=1e-12,
              tolerance=1e-11, workers=1)
    (lo, hi, _), = s.intervals
    assert abs(lo - mathieu_b(1, 0.3)) <= 1e-9 and abs(hi - mathieu_a(1, 0.3)) <= 1e-9
    with pytest.raises(ValueError, match=r"^`parameter`: 'p\[0\]' is not a parameter"):
        sweep(system, "p[0]", [1.0], {"q": 0.3})


def test_a_first_order_family_gives_the_second_order_edges():
    """Mathieu's equation written x' = A(t) x (no Krein quantities: each multiplier
    takes its nearest branch) has the same transition curves."""
    def first(a, q):
        return PeriodicSystem.first_order(
            lambda t: np.array([[0.0, 1.0], [-(a - 2 * q * np.cos(2 * t)), 0.0]]),
            period=np.pi)

    s = sweep(first, "a", np.linspace(0.0, 5.0, 11), {"q": 1.0}, accuracy=1e-12,
              tolerance=1e-11, workers=1)
    edges = np.array([e for lo, hi, _ in s.intervals for e in (lo, hi) if 0.0 < e < 5.0])
    ref = curves(1.0)
    ref = ref[(ref > 0.0) & (ref < 5.0)]
    assert edges.size == ref.size == 3
    assert np.abs(edges - ref).max() <= 1e-9


def test_an_error_of_the_family_names_the_values_it_was_called_at():
    def bad(m):
        return PeriodicSystem(m, 0.0, 1.0, period=1.0)       # m <= 0: not a mass

    with pytest.raises(ValueError, match=r"^`family` at m = -1: `M`"):
        sweep(bad, "m", [-1.0, 1.0], workers=1)


def test_local_workers_give_the_serial_results():
    values = np.linspace(0.5, 5.0, 10)
    one = sweep(mathieu, "a", values, {"q": 0.8}, accuracy=1e-10, workers=1)
    two = sweep(mathieu, "a", values, {"q": 0.8}, accuracy=1e-10, workers=2)
    assert one.intervals == two.intervals
    assert np.array_equal(one.multipliers, two.multipliers)


def test_a_process_pool_gives_the_serial_results_and_a_lambda_is_refused_there():
    from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

    values = np.linspace(0.5, 5.0, 10)
    one = sweep(mathieu, "a", values, {"q": 0.8}, accuracy=1e-10, workers=1)
    with ProcessPoolExecutor(2) as ex:
        pool = sweep(mathieu, "a", values, {"q": 0.8}, accuracy=1e-10, executor=ex)
    assert one.intervals == pool.intervals
    assert np.array_equal(one.multipliers, pool.multipliers)
    with ThreadPoolExecutor(1) as ex, pytest.raises(TypeError, match="^`executor`: the "
                                                                      "family must pickle"):
        sweep(lambda a, q: mathieu(a, q), "a", values, {"q": 0.8}, executor=ex)


@pytest.mark.parametrize(("call", "argument"), [
    (lambda: sweep(lambda a: 1.0, "a", [1.0, 2.0], workers=1), "`family`"),
    (lambda: sweep(42, "a", [1.0]), "`family`"),
    (lambda: sweep(mathieu, "b", [1.0], {"q": 1.0}), "`parameter`"),
    (lambda: sweep(mathieu, "a", [], {"q": 1.0}), "`values`"),
    (lambda: sweep(mathieu, "a", [1.0, np.nan], {"q": 1.0}), "`values`"),
    (lambda: sweep(mathieu, "a", [1.0, 2.0]), "`fixed`"),
    (lambda: sweep(mathieu, "a", [1.0], {"a": 1.0, "q": 1.0}), "`fixed`"),
    (lambda: sweep(mathieu, "a", [1.0], {"r": 1.0, "q": 1.0}), "`fixed`"),
    (lambda: sweep(MATHIEU, "a", [1.0]), "`parameter`"),
    (lambda: sweep(mathieu, "a", [1.0], {"q": 1.0}, tolerance=0), "`tolerance`"),
    (lambda: sweep(mathieu, "a", [1.0], {"q": 1.0}, accuracy=-1), "`accuracy`"),
    (lambda: chart(mathieu, x=("a", [1.0]), y=("a", [2.0])), "`y`"),
    (lambda: chart(mathieu, x=("a", [1.0]), y=("q", [])), "`y`"),
    (lambda: chart(mathieu, x="a", y=("q", [1.0])), "`x`"),
])
def test_bad_inputs_are_refused_in_one_line_naming_the_argument(call, argument):
    with pytest.raises((TypeError, ValueError)) as info:
        call()
    message = str(info.value)
    assert message.startswith(argument), message
    assert "\n" not in message


def test_repr_is_one_line_and_plots_are_figures_without_round_off_axes():
    unstable = sweep(mathieu, "a", np.linspace(0.5, 1.5, 6), {"q": 0.3}, workers=1)
    assert "\n" not in repr(unstable) and "unstable on 1 interval" in repr(unstable)
    assert isinstance(unstable.plot(), Figure)
    # undamped and stable everywhere: j = 1 to round-off, drawn as the margin, said so
    flat = sweep(mathieu, "a", np.linspace(1.5, 3.5, 9), {"q": 0.1}, workers=1)
    assert flat.stable and np.abs(flat.instability_factor - 1).max() <= 1e-6
    fig = flat.plot()
    ax = fig.axes[0]
    fig.canvas.draw()
    assert ax.yaxis.get_major_formatter().get_offset() == ""
    assert any("stable at every value" in t.get_text() for t in ax.texts)
    # a damped chart stable everywhere: its margin on a colour scale (no bar over one
    # value); an undamped one: the words, no colour bar
    damped = chart(lambda a, c: PeriodicSystem(1.0, c, lambda t: a - 0.2 * np.cos(2 * t),
                                               period=np.pi),
                   x=("a", np.linspace(1.5, 3.5, 5)), y=("c", [0.3, 0.5]), workers=1)
    assert "\n" not in repr(damped)
    fig = damped.plot()
    assert len(fig.axes) == 2 and "margin" in fig.axes[1].get_ylabel()
    still = chart(mathieu, x=("a", np.linspace(1.5, 3.5, 5)), y=("q", [0.05, 0.1]), workers=1)
    fig = still.plot()
    assert len(fig.axes) == 1 and any("round-off" in t.get_text() for t in fig.axes[0].texts)


def test_exported_from_the_package():
    assert enginemount.sweep is sweep and enginemount.chart is chart
