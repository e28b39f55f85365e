"""The steps of large systems (issue 27, item 5): LAPACK for large DOF groups, Woodbury's
identity where few rows of the coefficients vary. Each against the dense numpy step
(one stage solve per step, another code path) and against DOP853."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from enginemount import PeriodicSystem, floquet
from enginemount.examples import spring_chain_example
from enginemount.monodromy.integrators.gauss_large import (
    _woodbury_pays,
    large_product,
)
from enginemount.monodromy.integrators.gauss_steps import _numpy_product


def chain(n: int, every: bool, eps: float = 0.3):
    c = spring_chain_example(n, eps, every=every)
    return c.system, c.K0, c.K1


def dop853(n, K0, K1, eps, steps_back=None):
    def rhs(t, x):
        X = x.reshape(2 * n, 2 * n)
        q, v = X[:n], X[n:]
        return np.vstack([v, -0.002 * v - (K0 + eps * np.cos(2.6 * t) * K1) @ q]).ravel()

    sol = solve_ivp(rhs, (0, 2 * np.pi / 2.6), np.eye(2 * n).ravel(), method="DOP853",
                    rtol=1e-13, atol=1e-15)
    return sol.y[:, -1].reshape(2 * n, 2 * n)


@pytest.mark.parametrize("every, eps", [(False, 0.3), (False, 0.95), (True, 0.3)])
def test_large_steps_against_the_dense_step_and_dop853(every, eps):
    n = 25
    system, K0, K1 = chain(n, every, eps)
    big = large_product(system, 7, 8)
    dense = _numpy_product(system, 7, 8, False, True)
    scale = np.abs(dense.X).max()
    assert np.abs(big.X - dense.X).max() <= 1e-13 * scale
    assert big.peak == pytest.approx(dense.peak, rel=1e-12)
    assert np.abs(big.X - dop853(n, K0, K1, eps)).max() <= 1e-11 * scale
    # the floquet driver takes this path for such a system
    r = floquet(system, accuracy=1e-10)
    assert np.abs(r.monodromy - dop853(n, K0, K1, eps)).max() <= 1e-10 * scale


def test_the_cost_model_picks_woodbury_for_localised_variation_only():
    assert _woodbury_pays(8, 50, 1, 100, 5)
    assert not _woodbury_pays(8, 50, 50, 100, 5)


def test_a_large_first_order_system_with_uncoupled_groups():
    """Two uncoupled blocks of 15 states each: one with a varying row, one constant;
    against the dense step and DOP853."""
    rng = np.random.default_rng(3)
    A1 = rng.standard_normal((15, 15)) / 4 - 0.3 * np.eye(15)
    A2 = rng.standard_normal((15, 15)) / 4 - 0.2 * np.eye(15)

    def A(t):
        out = np.zeros((30, 30))
        out[:15, :15] = A1
        out[:15, :15][0] += 0.5 * np.cos(t) * np.ones(15)
        out[15:, 15:] = A2
        return out

    system = PeriodicSystem.first_order(A, period=2 * np.pi)
    big = large_product(system, 9, 8)
    dense = _numpy_product(system, 9, 8, False, True)
    assert np.abs(big.X - dense.X).max() <= 1e-12 * np.abs(dense.X).max()
    assert np.abs(big.X[:15, 15:]).max() == 0.0 and np.abs(big.X[15:, :15]).max() == 0.0
    sol = solve_ivp(lambda t, x: (A(t) @ x.reshape(30, 30)).ravel(), (0, 2 * np.pi),
                    np.eye(30).ravel(), method="DOP853", rtol=1e-13, atol=1e-15)
    ref = sol.y[:, -1].reshape(30, 30)
    r = floquet(system, accuracy=1e-10)
    assert np.abs(r.monodromy - ref).max() <= 1e-10 * np.abs(ref).max()


def test_the_first_guess_radius_shortcuts_agree_with_the_general_solver():
    """ladder._radius reads a diagonal, or uses the symmetric solver on symmetric
    matrices: the same largest |eigenvalue| as numpy's general solver (to round-off)."""
    from enginemount.monodromy.ladder import _radius

    rng = np.random.default_rng(5)
    A = rng.standard_normal((3, 30, 30))
    diag = np.stack([np.diag(rng.standard_normal(30)) for _ in range(3)])
    for B in (A, A + A.transpose(0, 2, 1), diag):
        ref = np.abs(np.linalg.eigvals(B)).max(axis=1)
        np.testing.assert_allclose(_radius(B), ref, rtol=1e-13, atol=0)
