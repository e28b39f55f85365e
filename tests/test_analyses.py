"""Analyses against independent computations."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from enginemount import floquet
from enginemount.analyses.multipliers import multipliers_at
from enginemount.analyses.time_history import time_history
from enginemount.execution.context import RunContext
from enginemount.models import PaperFormulation, build_model
from enginemount.models.sdof import SdofModel
from enginemount.plant.engine import table1_plant
from enginemount.stability.charts import ChartOptions, chart
from enginemount.stability.sweeps import SweepOptions, sweep


@pytest.fixture(scope="module")
def model():
    return build_model(table1_plant(5667.0), PaperFormulation())


def test_time_history_matches_adaptive_integration_and_monodromy(model):
    res = time_history(model, 5.4836, qdot0=[0, 0, 0, 0, 0, 1.0], periods=4, accuracy=1e-9)
    s = model.system(model.values({"speed_hz": 5.4836}))
    x0 = np.r_[np.zeros(6), [0, 0, 0, 0, 0, 1.0]]
    sol = solve_ivp(lambda t, x: s.state_matrix([t])[0] @ x, (0, res.t[-1]), x0,
                    method="DOP853", rtol=1e-11, atol=1e-13, t_eval=res.t[::50])
    np.testing.assert_allclose(res.q[:, ::50], sol.y[:6], atol=1e-8 * np.abs(sol.y).max())
    # q(4T) = X(T)^4 x0
    X4 = np.linalg.matrix_power(res.floquet.monodromy, 4) @ x0
    k = 4 * res.floquet.steps
    np.testing.assert_allclose(np.r_[res.q[:, k], res.qdot[:, k]], X4, atol=1e-12)


def test_time_history_growth_follows_instability_factor(model):
    """Over many periods the unbounded solution grows like j^k."""
    res = time_history(model, 5.36, qdot0=[0, 0, 0, 0, 0, 1.0], periods=60, accuracy=1e-8)
    N = res.floquet.steps
    x = np.vstack([res.q, res.qdot])[:, ::N]
    norms = np.linalg.norm(x, axis=0)
    rate = (norms[-1] / norms[-21]) ** (1 / 20)
    assert rate == pytest.approx(res.floquet.instability_factor, rel=1e-3)


def test_sweep_matches_pointwise_floquet(model):
    speeds = np.array([4.0, 5.3, 5.4, 8.0])
    res = sweep(model, speeds, [("a", {}), ("b", {"engine.crankshaft.inertia.zz": 8500.0})],
                SweepOptions(1e-7, allow_nonphysical=frozenset({"engine.crankshaft"})),
                RunContext(progress=False))
    for i, f in enumerate(speeds):
        j = floquet(model.system(model.values({"speed_hz": f})), accuracy=1e-7).instability_factor
        assert res.instability_factor[0, i] == pytest.approx(j, abs=1e-12)
    assert res.unstable[0, 1] and res.unstable[0, 2] and not res.unstable[1].any()
    assert res.intervals(0) == [(5.3, 5.4)]
    f_pk, j_pk = res.peaks[0]
    assert 5.3 <= f_pk <= 5.4 and j_pk >= res.instability_factor[0].max()
    assert res.peaks[1] is None


def test_multipliers_at_reports_speed(model):
    r = multipliers_at(model, 5.5, accuracy=1e-8)
    assert r.speed_hz == 5.5 and r.floquet.period == pytest.approx(1 / 5.5)


def test_sdof_chart_against_direct_floquet():
    m = SdofModel.build(1.0, 0.0)
    res = chart(m, ("delta", [0.5, 0.9, 1.1, 2.0]), ("eps", [-0.4, 0.0, 0.4]),
                context=RunContext(progress=False))
    assert res.instability_factor.shape == (3, 4)
    from enginemount.models.sdof import sdof_system
    for iy, e in enumerate(res.y):
        for ix, d in enumerate(res.x):
            j = floquet(sdof_system(d, e), accuracy=1e-6).instability_factor
            assert res.instability_factor[iy, ix] == pytest.approx(j, abs=1e-12)
    assert not res.unstable[1].any()          # eps = 0: constant coefficients


def test_engine_chart_over_speed_and_inertia(model):
    res = chart(model, ("speed_hz", [5.0, 5.35]),
                ("engine.crankshaft.inertia.zz", [5667.0, 8500.0]),
                ChartOptions(allow_nonphysical=frozenset({"engine.crankshaft"})),
                RunContext(progress=False))
    assert res.x_unit == "Hz" and res.y_unit == "kg*m^2"
    assert res.unstable[0, 1] and not res.unstable[1].any()
