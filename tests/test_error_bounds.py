"""Floquet error estimates that hold where textbook systems are hard (issue 23, item 3).

- A coefficient that jumps inside a step (the Meissner equation) breaks the method's
  order: declared breakpoints align the steps and give the order back; undeclared ones
  are found by the step control. Reference: the product of ``expm`` factors (exact for a
  piecewise-constant coefficient), checked by mpmath to 1e-14.
- A double multiplier (the Mathieu equation exactly on a transition curve) has a
  round-off floor of about 1e-6 at q = 10: the step control stops there and says so,
  instead of running to the step limit. Reference: mpmath's Taylor integrator at 20
  digits.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import mathieu_a, mathieu_b

from enginemount import PeriodicSystem, floquet, mathieu_system
from enginemount.monodromy.driver import floquet_many
from enginemount.monodromy.spectra import match_multipliers
from fixtures import T_MEISSNER, meissner, meissner_exact


def test_the_expm_reference_agrees_with_mpmath():
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 30
    a, b, d = 9, 3, 0.41
    A1 = mp.matrix([[0, 1], [-(a + b), 0]])
    A2 = mp.matrix([[0, 1], [-(a - b), 0]])
    X = mp.expm(A2 * (1 - mp.mpf(d)) * mp.pi) * mp.expm(A1 * mp.mpf(d) * mp.pi)
    ref = np.array(X.tolist(), dtype=float)
    assert np.abs(meissner_exact(a, b, d) - ref).max() <= 1e-13


def _true_error(r, X) -> float:
    w = np.linalg.eigvals(X)
    return float(np.abs(match_multipliers(w, r.multipliers) - w).max())


@pytest.mark.parametrize("d", [0.41, 0.3, 0.123])
@pytest.mark.parametrize("accuracy", [1e-6, 1e-8, 1e-10])
def test_an_undeclared_jump_is_found_and_the_estimate_holds(d, accuracy):
    r = floquet(meissner(9.0, 3.0, d), accuracy=accuracy)
    X = meissner_exact(9.0, 3.0, d)
    assert r.converged
    assert _true_error(r, X) <= r.error_estimate + 1e-14
    assert r.error_estimate <= max(accuracy, 1e-12)
    assert len(r.breakpoints) == 1
    assert r.breakpoints[0] == pytest.approx(d * T_MEISSNER, abs=1e-12)
    assert "breakpoints" in r.message


def test_a_python_coefficient_with_a_jump_is_found_too():
    r = floquet(meissner(9.0, 3.0, 0.41, callable_k=True), accuracy=1e-8)
    assert r.converged and r.breakpoints
    assert _true_error(r, meissner_exact(9.0, 3.0, 0.41)) <= r.error_estimate + 1e-14


def test_declared_breakpoints_give_the_order_back():
    """Fixed steps: with the jump declared the error falls like h^16 (order 16, at least
    order 12 measured here); without, like h (first order through the jump)."""
    a, b, d = 9.0, 3.0, 0.41
    X = meissner_exact(a, b, d)
    with_bp = [_true_error(floquet(meissner(a, b, d, [d * T_MEISSNER]), steps=N), X)
               for N in (2, 4)]
    without = [_true_error(floquet(meissner(a, b, d), steps=N), X) for N in (40, 80)]
    assert with_bp[1] <= with_bp[0] * 2.0 ** -12
    assert without[1] >= without[0] * 2.0 ** -3          # first order, not more
    r = floquet(meissner(a, b, d, [d * T_MEISSNER]), accuracy=1e-10)
    assert r.converged and r.message == ""
    assert r.breakpoints == pytest.approx((d * T_MEISSNER,))
    assert _true_error(r, X) <= r.error_estimate + 1e-14


def test_a_kink_is_found_and_the_estimate_holds():
    """``K = 4 + |sin(t - 1)|`` kinks at t = 1; reference: DOP853 split at the kink."""
    t = ca.SX.sym("t")
    system = PeriodicSystem(M=1.0, D=0.0, K=4 + ca.fabs(ca.sin(t - 1.0)), period=np.pi,
                            time=t)
    r = floquet(system, accuracy=1e-9)

    def rhs(tt, x):
        X = x.reshape(2, 2)
        return np.vstack([X[1], -(4 + abs(np.sin(tt - 1.0))) * X[0]]).ravel()

    x = np.eye(2).ravel()
    for a, b in ((0.0, 1.0), (1.0, np.pi)):
        x = solve_ivp(rhs, (a, b), x, method="DOP853", rtol=1e-13, atol=1e-14).y[:, -1]
    assert r.converged and r.breakpoints == pytest.approx((1.0,), abs=1e-9)
    assert _true_error(r, x.reshape(2, 2)) <= r.error_estimate + 1e-11


def test_smooth_systems_find_no_breakpoints():
    for system in (mathieu_system(2.0, 1.0), mathieu_system(2.0, 1.0, damping=0.1)):
        r = floquet(system, accuracy=1e-10)
        assert r.breakpoints == () and r.message == "" and r.converged


def test_floquet_many_mixes_rough_and_smooth_systems():
    systems = [mathieu_system(2.0, 1.0), meissner(9.0, 3.0, 0.41), mathieu_system(3.0, 0.5)]
    many = floquet_many(systems, accuracy=1e-9)
    assert many[0].breakpoints == () and many[2].breakpoints == ()
    assert many[1].breakpoints == pytest.approx((0.41 * T_MEISSNER,), abs=1e-12)
    for sy, r in zip(systems, many, strict=True):
        alone = floquet(sy, accuracy=1e-9)
        assert np.abs(alone.multipliers - r.multipliers).max() <= 1e-12


def _mathieu_mpmath(a: float, q: float):
    """Multipliers of the undamped Mathieu equation from its monodromy's trace, at 20
    digits (mpmath's Taylor integrator): the pair ``tau +- sqrt(tau^2 - 1)``."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 20
    a_, q_ = mp.mpf(a), mp.mpf(q)

    def f(t, y):
        return [y[1], -(a_ - 2 * q_ * mp.cos(2 * t)) * y[0]]

    x1 = mp.odefun(f, 0, [mp.mpf(1), mp.mpf(0)])(mp.pi)
    x2 = mp.odefun(f, 0, [mp.mpf(0), mp.mpf(1)])(mp.pi)
    tau = (x1[0] + x2[1]) / 2
    root = mp.sqrt(tau * tau - 1)
    return np.array([complex(tau + root), complex(tau - root)])


@pytest.mark.parametrize("q, characteristic", [(10.0, mathieu_a(0, 10.0)),
                                               (10.0, mathieu_b(1, 10.0)),
                                               (1.0, mathieu_a(1, 1.0))])
def test_on_a_transition_curve_the_floor_is_found_and_holds(q, characteristic):
    """A double multiplier: the multipliers are resolved to about sqrt(u ||X||) only.
    The step control stops at that floor, says so, and its estimate covers the truth."""
    r = floquet(mathieu_system(characteristic, q), accuracy=1e-8)
    truth = _mathieu_mpmath(characteristic, q)
    true = float(np.abs(match_multipliers(truth, r.multipliers) - truth).max())
    assert r.converged
    assert true <= r.error_estimate
    assert r.error_estimate <= 1e-4
    if r.error_estimate > 1e-8:
        assert "round-off floor" in r.message


def test_the_step_limit_is_said():
    r = floquet(mathieu_system(2.0, 1.0), accuracy=1e-12, max_steps=5)
    assert not r.converged and "limit" in r.message and r.steps <= 5
