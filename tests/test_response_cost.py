"""The cheaper periodic-response machinery computes what the plain one did: cached
collocation data, the solution without its error estimate, shooting's blocked states
against the sequential recurrence, the numpy displacement map against CasADi's."""

import casadi as ca
import numpy as np
import pytest

from enginemount import PeriodicSystem
from enginemount.plant.engine import Vector3
from enginemount.plant.mounts import _np_displacement_map, displacement_map
from enginemount.response.collocation import (
    collocation_weights,
    lagrange_basis,
    lagrange_coefficients,
)
from enginemount.response.periodic import _periodic_states, periodic_response


def _mathieu_forced():
    t = ca.SX.sym("t")
    return PeriodicSystem(M=1.0, D=0.15, K=3.0 + 0.8 * ca.cos(t), F=ca.cos(t) + 0.3 * ca.sin(2 * t),
                          period=2 * np.pi, time=t)


def test_collocation_data_are_cached_read_only_and_equal_the_bases():
    tau, C, B = collocation_weights(4, "radau")
    assert collocation_weights(4, "radau")[1] is C                  # computed once
    with pytest.raises(ValueError):
        C[0, 0] = 1.0                                               # read-only
    coeffs = lagrange_coefficients(4, "radau")
    for r in range(tau.size):
        np.testing.assert_array_equal(coeffs[r], lagrange_basis(tau, r))
        # the Lagrange property, independently of how the rows were made
        np.testing.assert_allclose(np.polyval(coeffs[r], tau), np.eye(tau.size)[r],
                                   atol=1e-12)
    assert B.sum() == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("method, opts", [("collocation", {"intervals": 12, "degree": 3}),
                                          ("shooting", {"steps": 40})])
def test_without_estimate_the_same_solution(method, opts):
    s = _mathieu_forced()
    a = periodic_response(s, method, **opts)
    b = periodic_response(s, method, estimate=False, **opts)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.qdot, b.qdot)
    assert a.resolution == b.resolution
    assert np.isfinite(a.error_estimate) and np.isnan(b.error_estimate)


@pytest.mark.parametrize("steps", [1, 2, 7, 16, 37, 100])
def test_blocked_periodic_states_equal_the_sequential_recurrence(steps):
    rng = np.random.default_rng(steps)
    n = 4
    Phi = 0.25 * rng.normal(size=(steps, n, n)) + 0.9 * np.eye(n) / steps ** 0.05
    psi = rng.normal(size=(steps, n))
    xs = _periodic_states(Phi, psi)
    # sequential: x_(k+1) = Phi_k x_k + psi_k, x_N = x_0
    X, xp = np.eye(n), np.zeros(n)
    for k in range(steps):
        X, xp = Phi[k] @ X, Phi[k] @ xp + psi[k]
    ref = np.empty((steps + 1, n))
    ref[0] = np.linalg.solve(np.eye(n) - X, xp)
    for k in range(steps):
        ref[k + 1] = Phi[k] @ ref[k] + psi[k]
    np.testing.assert_allclose(xs, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(xs[-1], xs[0], atol=1e-12 * np.abs(ref).max())   # periodic


def test_numpy_displacement_map_equals_casadi_bit_for_bit():
    rng = np.random.default_rng(0)
    for r in [rng.normal(size=3) for _ in range(20)] + [np.zeros(3), np.array([-0.0, 0.0, -0.0])]:
        v = Vector3(*map(float, r))
        ref = np.array(ca.DM(displacement_map(v)), dtype=float)
        got = _np_displacement_map(v)
        np.testing.assert_array_equal(got, ref)
        np.testing.assert_array_equal(np.signbit(got), np.signbit(ref))
        # and it is the map of a rigid displacement: u = t + theta x r
        q = rng.normal(size=6)
        np.testing.assert_allclose(got @ q, q[:3] + np.cross(q[3:], r), atol=1e-14)
