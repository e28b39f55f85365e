"""The default (fast) Floquet path, Gauss-Legendre order 16, against the reference RK4
path and against high-accuracy adaptive integration of the matrix ODE."""

import numpy as np
import pytest

from enginemount import floquet
from enginemount.examples import paper_engine_example
from enginemount.models import ConsistentFormulation, PaperFormulation, build_model
from enginemount.monodromy.integrators import DEFAULT_METHOD
from enginemount.monodromy.spectra import match_multipliers
from enginemount.plant.engine import table1_plant
from reference_adaptive import monodromy_adaptive


def _dop853(system, rtol=1e-12):
    return np.linalg.eigvals(monodromy_adaptive(system, rtol=rtol, atol=1e-14))


def _err(ref, b):
    return float(np.abs(match_multipliers(ref, b) - ref).max())


@pytest.mark.parametrize("formulation, jzz, speed", [
    (PaperFormulation(), 5666.667, 5.5),     # unstable (the paper's Table 2 case)
    (PaperFormulation(), 8500.0, 0.4),       # low speed: one period spans ~100 modes
    (ConsistentFormulation(), 6800.0, 3.0),
])
def test_fast_path_matches_rk4_and_dop853(formulation, jzz, speed):
    model = build_model(table1_plant(jzz), formulation)
    system = model.system(model.values({"speed_hz": speed}))
    fast = floquet(system, accuracy=1e-9)
    assert fast.method == DEFAULT_METHOD == "gauss16"
    rk4 = floquet(system, accuracy=1e-9, method="rk4")
    ref = _dop853(system)
    assert fast.converged and rk4.converged
    assert fast.steps * 20 < rk4.steps
    # Both within their error estimates (Richardson estimates: allowed 50 % over) of the
    # adaptive reference (DOP853 at rtol 1e-12, good to a few 1e-11 here), and of each
    # other; the fast path is also within the requested accuracy.
    assert _err(ref, fast.multipliers) <= min(1e-9, 1.5 * fast.error_estimate) + 5e-11
    assert _err(ref, rk4.multipliers) <= 1.5 * rk4.error_estimate + 5e-11
    assert _err(rk4.multipliers, fast.multipliers) <= 1.5 * (rk4.error_estimate
                                                             + fast.error_estimate)
    assert fast.stability == rk4.stability
    assert fast.liouville_residual < 1e-9


def test_weak_instability_is_not_hidden_by_the_integrator():
    """Near the edge of a parametric resonance j - 1 is small: RK4 damps an undamped
    system by its truncation error, the symplectic Gauss path does not, and both call
    the point unstable only beyond their error estimates."""
    model = paper_engine_example(5666.667)
    system = model.system(model.values({"speed_hz": 5.5}))
    for method in ("gauss16", "rk4"):
        r = floquet(system, accuracy=1e-10, method=method)
        assert r.instability_factor - 1 > r.error_estimate
        assert r.stability == "unstable"
