"""First-order systems ``x' = A(t) x + f(t)`` (issue 27, item 2).

References:

- the Markus-Yamabe system, whose monodromy over ``pi`` is ``diag(-e^(pi/2), -e^(-pi))``
  in closed form (its solutions are ``e^(t/2) (-cos t, sin t)`` and ``e^(-t) (sin t, cos t)``);
- the damped Mathieu equation written both ways, and DOP853 on ``x' = A(t) x``; its
  multipliers are ``e^(-c pi / 2)`` times those of the undamped equation at
  ``a - c^2 / 4`` (``x = e^(-c t / 2) y``);
- the Meissner equation in first-order form against the product of ``expm`` factors;
- ``x' = -x + cos t``, whose periodic solution is ``(cos t + sin t) / 2``, and DOP853's
  periodic solution of a forced two-state system.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from enginemount import PeriodicSystem, floquet, mathieu_system, periodic_response
from enginemount.monodromy.driver import floquet_many
from enginemount.monodromy.integrators.gauss import GaussLegendre
from enginemount.response.harmonic import harmonic_balance
from test_error_bounds import T_MEISSNER, meissner_exact

MY_EXACT = np.diag([-np.exp(np.pi / 2), -np.exp(-np.pi)])


def markus_yamabe(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[-1 + 1.5 * c * c, 1 - 1.5 * s * c], [-1 - 1.5 * s * c, -1 + 1.5 * s * s]])


def mathieu_matrix(a, q, c):
    def A(t):
        return np.array([[0.0, 1.0], [-(a - 2 * q * np.cos(2 * t)), -c]])
    return A


def dop853(A, period, m):
    sol = solve_ivp(lambda t, x: (A(t) @ x.reshape(m, m)).ravel(), (0, period),
                    np.eye(m).ravel(), method="DOP853", rtol=1e-12, atol=1e-14)
    return sol.y[:, -1].reshape(m, m)


@pytest.mark.parametrize("method", ["gauss16", GaussLegendre(16, native=False),
                                    GaussLegendre(16, split_dofs=False), "gauss8", "rk4",
                                    "hill"])
def test_a_closed_form_monodromy(method):
    system = PeriodicSystem.first_order(markus_yamabe, period=np.pi)
    assert system.order == 1 and system.states == 2 and system.backend == "casadi"
    r = floquet(system, accuracy=1e-10, method=method)
    assert r.converged
    want = np.array([-np.exp(np.pi / 2), -np.exp(-np.pi)])
    assert np.abs(r.multipliers - want).max() <= r.error_estimate + 1e-12
    assert np.abs(r.multipliers - want).max() <= 1e-9 * np.exp(np.pi / 2)
    if r.monodromy is not None:
        assert np.abs(r.monodromy - MY_EXACT).max() <= 1e-9
    # Liouville: det X = exp(integral of tr A) = exp(-pi / 2)
    assert r.liouville_residual <= 1e-10


def test_the_damped_mathieu_equation_both_ways():
    a, q, c = 2.3, 0.7, 0.2
    t = ca.SX.sym("t")
    A = ca.vertcat(ca.horzcat(0, 1), ca.horzcat(-(a - 2 * q * ca.cos(2 * t)), -c))
    symbolic = PeriodicSystem.first_order(A, period=np.pi, time=t)
    traced = PeriodicSystem.first_order(mathieu_matrix(a, q, c), period=np.pi)
    second = mathieu_system(a, q, c)
    ref = dop853(mathieu_matrix(a, q, c), np.pi, 2)
    results = [floquet(s, accuracy=1e-11) for s in (symbolic, traced, second)]
    for r in results:
        assert np.abs(r.monodromy - ref).max() <= 1e-10
    assert np.abs(results[0].monodromy - results[2].monodromy).max() <= 1e-12
    # the exact shift of the multipliers by the damping
    undamped = np.linalg.eigvals(dop853(mathieu_matrix(a - c * c / 4, q, 0.0), np.pi, 2))
    want = np.sort_complex(np.exp(-c * np.pi / 2) * undamped)
    assert np.abs(np.sort_complex(results[0].multipliers) - want).max() <= 1e-10


def test_breakpoints_and_a_python_coefficient_that_does_not_trace():
    """Meissner's equation as x' = A x; ``A`` branches on t (it cannot be traced), the
    jump is declared."""
    a, b, d = 9.0, 3.0, 0.41

    def A(t):
        k = a + b if math.fmod(t, T_MEISSNER) < d * T_MEISSNER else a - b
        return np.array([[0.0, 1.0], [-k, 0.0]])

    system = PeriodicSystem.first_order(A, period=T_MEISSNER, breakpoints=[d * T_MEISSNER])
    assert system.backend == "numpy"
    r = floquet(system, accuracy=1e-10)
    assert r.converged and r.message == ""
    assert np.abs(r.monodromy - meissner_exact(a, b, d)).max() <= 1e-9


def test_uncoupled_states_are_stepped_apart_to_the_same_result():
    def A(t):
        return np.array([[-0.1, 1.0, 0.0], [-(2 + np.cos(t)), -0.1, 0.0],
                         [0.0, 0.0, -0.5 + 0.3 * np.sin(t)]])

    system = PeriodicSystem.first_order(A, period=2 * np.pi)
    split = floquet(system, accuracy=1e-10)
    coupled = floquet(system, accuracy=1e-10, method=GaussLegendre(16, split_dofs=False))
    ref = dop853(A, 2 * np.pi, 3)
    assert np.abs(split.monodromy - ref).max() <= 1e-9
    assert np.abs(split.monodromy - coupled.monodromy).max() <= 1e-12
    # the decoupled state: exp(integral of (-0.5 + 0.3 sin t)) = exp(-pi)
    assert split.monodromy[2, 2] == pytest.approx(np.exp(-np.pi), rel=1e-11)


def test_floquet_many_mixes_first_and_second_order():
    systems = [PeriodicSystem.first_order(markus_yamabe, period=np.pi),
               mathieu_system(2.3, 0.7, 0.2),
               PeriodicSystem.first_order(mathieu_matrix(2.3, 0.7, 0.2), period=np.pi)]
    many = floquet_many(systems, accuracy=1e-10)
    for s, r in zip(systems, many, strict=True):
        assert np.abs(r.monodromy - floquet(s, accuracy=1e-10).monodromy).max() <= 1e-13
    assert np.abs(many[1].monodromy - many[2].monodromy).max() <= 1e-12


@pytest.mark.parametrize("method", ["collocation", "shooting", "harmonic balance"])
def test_a_forced_scalar_system(method):
    system = PeriodicSystem.first_order(-1.0, f=lambda t: np.cos(t), period=2 * np.pi)
    if method == "harmonic balance":
        r = harmonic_balance(system)
    else:
        r = periodic_response(system, method)
    t = r.t
    assert r.q.shape == (1, t.size)
    assert np.abs(r.q[0] - (np.cos(t) + np.sin(t)) / 2).max() <= 1e-10
    assert np.abs(r.qdot[0] - (np.cos(t) - np.sin(t)) / 2).max() <= 1e-10
    assert r.stable and r.multipliers[0] == pytest.approx(np.exp(-2 * np.pi), rel=1e-10)


def test_a_forced_time_varying_system_against_dop853():
    def A(t):
        return np.array([[-0.3, 1.0], [-(2.0 + 0.5 * np.cos(t)), -0.2]])

    def f(t):
        return np.array([0.0, np.sin(t) + 0.3 * np.cos(2 * t)])

    system = PeriodicSystem.first_order(A, f=f, period=2 * np.pi)
    T = 2 * np.pi

    def rhs(t, y):
        Y = y.reshape(2, 3)
        out = A(t) @ Y
        out[:, 2] += f(t)
        return out.ravel()

    Y = solve_ivp(rhs, (0, T), np.hstack([np.eye(2), np.zeros((2, 1))]).ravel(),
                  method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1].reshape(2, 3)
    x0 = np.linalg.solve(np.eye(2) - Y[:, :2], Y[:, 2])
    for r in (periodic_response(system), periodic_response(system, "shooting"),
              harmonic_balance(system)):
        ref = solve_ivp(lambda t, x: A(t) @ x + f(t), (0, T), x0, method="DOP853",
                        rtol=1e-12, atol=1e-14, t_eval=r.t).y
        assert np.abs(r.q - ref).max() <= 1e-8, r.method
        xdot = np.stack([A(t) @ x + f(t) for t, x in zip(r.t, ref.T, strict=True)], axis=1)
        assert np.abs(r.qdot - xdot).max() <= 1e-8, r.method
