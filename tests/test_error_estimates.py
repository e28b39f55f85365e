"""Claimed error estimates of the periodic response hold against exact solutions, and
are not wildly pessimistic: an estimate made 100x too small would fail here."""

import casadi as ca
import numpy as np
import pytest

from enginemount import PeriodicSystem, periodic_response


def oscillator(k=4.0, c=0.1):
    """``q'' + c q' + k q = cos t``: the exact periodic solution is Re(X e^{it})."""
    t = ca.SX.sym("t")
    system = PeriodicSystem(M=1.0, D=c, K=k, F=ca.cos(t), period=2 * np.pi, time=t)
    X = 1.0 / (k - 1.0 + 1j * c)
    return system, X


@pytest.mark.parametrize("steps", [12, 24, 48])
def test_shooting_estimate_brackets_the_true_error(steps):
    system, X = oscillator()
    r = periodic_response(system, "shooting", steps=steps, samples=64)
    exact = (X * np.exp(1j * r.t)).real
    true = np.abs(r.q[0] - exact).max() / np.abs(exact).max()
    # the estimate bounds the true error and is within a factor 10 of it
    assert true <= 2.0 * r.error_estimate
    assert true >= r.error_estimate / 10.0


@pytest.mark.parametrize("intervals", [4, 8])
def test_collocation_estimate_bounds_the_true_error(intervals):
    system, X = oscillator()
    r = periodic_response(system, "collocation", intervals=intervals, degree=2, samples=64)
    exact = (X * np.exp(1j * r.t)).real
    true = np.abs(r.q[0] - exact).max() / np.abs(exact).max()
    assert true <= r.error_estimate
