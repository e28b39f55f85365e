"""Floquet exponents and modes, simulation, plots and one-line reprs (issue 27, item 4).

References: the Markus-Yamabe system's closed-form solutions (its monodromy is diagonal,
its multipliers negative real); scipy's solve_ivp (DOP853 at rtol 1e-12); products of
``expm`` for the piecewise-constant Meissner equation; numpy's eigendecomposition
identities (``X V = V diag(b)``, ``W^H V = I``).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from enginemount import (
    PeriodicSystem,
    SimulationResult,
    floquet,
    floquet_many,
    mathieu_system,
    periodic_response,
    simulate,
)
from test_error_bounds import T_MEISSNER, meissner
from test_first_order import markus_yamabe
from test_native_memory import chain

A_, Q_, C_ = 2.3, 0.7, 0.2


def forced_mathieu():
    t = ca.SX.sym("t")
    return PeriodicSystem(M=1.0, D=C_, K=A_ - 2 * Q_ * ca.cos(2 * t), F=ca.cos(4 * t),
                          period=np.pi, time=t)


def mathieu_rhs(force):
    def rhs(t, x):
        return [x[1], -C_ * x[1] - (A_ - 2 * Q_ * np.cos(2 * t)) * x[0] + force(t)]
    return rhs


def dop853(rhs, span, x0, t_eval):
    return solve_ivp(rhs, span, x0, method="DOP853", rtol=1e-12, atol=1e-13,
                     t_eval=t_eval).y


def test_exponents_take_the_principal_branch():
    """Markus-Yamabe: multipliers -e^(pi/2) and -e^(-pi) over T = pi, so the exponents
    are 1/2 + i and -1 + i: a negative real multiplier has Im a = +pi/T."""
    r = floquet(PeriodicSystem.first_order(markus_yamabe, period=np.pi), accuracy=1e-12)
    assert np.abs(r.exponents - np.array([0.5 + 1j, -1 + 1j])).max() <= 1e-12
    m = floquet(mathieu_system(2.0, 0.3), accuracy=1e-12)        # inside a stable zone
    a = m.exponents
    assert np.abs(a.real).max() <= 1e-11
    assert np.all(np.abs(a.imag) <= 1 + 1e-15)                   # pi / T with T = pi
    assert np.abs(np.exp(a * np.pi) - m.multipliers).max() <= 1e-12


def test_eigenvectors_of_a_closed_form_monodromy():
    r = floquet(PeriodicSystem.first_order(markus_yamabe, period=np.pi), accuracy=1e-12)
    # X = diag(-e^(pi/2), -e^(-pi)): the modes are the unit vectors
    assert np.abs(np.abs(r.right_eigenvectors) - np.eye(2)).max() <= 1e-12
    assert np.abs(r.left_eigenvectors.conj().T @ r.right_eigenvectors - np.eye(2)).max() \
        <= 1e-12


@pytest.mark.parametrize("system", [mathieu_system(2.3, 0.7, 0.2), chain(7)[0],
                                    PeriodicSystem.first_order(markus_yamabe, period=np.pi)])
def test_left_and_right_eigenvectors(system):
    r = floquet(system, accuracy=1e-10)
    X, b = r.monodromy, r.multipliers
    V, W = r.right_eigenvectors, r.left_eigenvectors
    scale = np.abs(X).max()
    assert np.abs(X @ V - V * b[None, :]).max() <= 1e-12 * scale
    assert np.abs(W.conj().T @ X - b[:, None] * W.conj().T).max() <= 1e-11 * scale * \
        np.abs(W).max()
    assert np.abs(W.conj().T @ V - np.eye(b.size)).max() <= 1e-10
    assert np.allclose(np.linalg.norm(V, axis=0), 1.0, rtol=0, atol=1e-14)
    for i in range(b.size):                     # a conjugate pair: conjugate vectors
        j = int(np.argmin(np.abs(b - b[i].conj())))
        if b[i].imag != 0 and j != i:
            assert np.abs(V[:, j] - V[:, i].conj()).max() <= 1e-10


def test_no_eigenvectors_without_a_monodromy():
    for r in (floquet(mathieu_system(2.0, 0.3), method="hill"),
              floquet_many([mathieu_system(2.0, 0.3)], keep_monodromy=False)[0]):
        with pytest.raises(ValueError, match="keeps no monodromy"):
            r.right_eigenvectors  # noqa: B018


@pytest.mark.parametrize("span, t_eval", [((0.3, 17.2), None),
                                          ((0.0, 10.0), np.linspace(0.1, 9.9, 37)),
                                          ((-2.0, 1.0), [-1.5, 0.0, 0.999])])
def test_simulate_with_the_systems_forcing(span, t_eval):
    r = simulate(forced_mathieu(), [1.0, -0.5], span, t_eval=t_eval)
    ref = dop853(mathieu_rhs(lambda t: np.cos(4 * t)), span, [1.0, -0.5], r.t)
    assert r.t[0] >= span[0] and r.t[-1] <= span[1]
    # DOP853 at rtol 1e-12 is good to about 1e-12 over this span
    assert np.abs(r.x - ref).max() <= r.error_estimate * np.abs(ref).max() + 1e-10
    assert r.error_estimate <= 1e-8


def test_simulate_with_other_forcing_or_none():
    s = forced_mathieu()
    r = simulate(s, [0.0, 1.0], (0.0, 20.0), forcing=lambda t: [np.sin(0.37 * t)])
    ref = dop853(mathieu_rhs(lambda t: np.sin(0.37 * t)), (0.0, 20.0), [0.0, 1.0], r.t)
    assert np.abs(r.x - ref).max() <= 1e-10
    free = simulate(s, [0.0, 1.0], (0.0, 20.0), forcing=False)
    ref = dop853(mathieu_rhs(lambda t: 0.0), (0.0, 20.0), [0.0, 1.0], free.t)
    assert np.abs(free.x - ref).max() <= 1e-10
    # the free response grows or decays with the multipliers: q(T) = X q(0)
    X = floquet(s, accuracy=1e-12).monodromy
    one = simulate(s, [0.0, 1.0], (0.0, np.pi), forcing=False, t_eval=[np.pi])
    assert np.abs(one.x[:, 0] - X @ [0.0, 1.0]).max() <= 1e-11


def test_simulate_a_first_order_system_in_closed_form():
    """x(t) = c1 e^(t/2) (-cos t, sin t) + c2 e^(-t) (sin t, cos t)."""
    s = PeriodicSystem.first_order(markus_yamabe, period=np.pi)
    r = simulate(s, [-1.0, 2.0], (0.0, 7.0))            # c1 = 1, c2 = 2
    t = r.t
    x = (np.exp(t / 2) * np.array([-np.cos(t), np.sin(t)])
         + 2 * np.exp(-t) * np.array([np.sin(t), np.cos(t)]))
    assert r.order == 1 and r.q.shape == (2, t.size)
    assert np.abs(r.q - x).max() <= 1e-10 * np.abs(x).max()
    xdot = np.stack([markus_yamabe(ti) @ xi for ti, xi in zip(t, x.T, strict=True)], axis=1)
    assert np.abs(r.qdot - xdot).max() <= 1e-10 * np.abs(x).max()


def test_simulate_across_declared_jumps():
    """Meissner's equation from t = 0.2 over two periods, against the exact piecewise
    ``expm`` propagation."""
    a, b, d = 9.0, 3.0, 0.41
    s = meissner(a, b, d, breakpoints=[d * T_MEISSNER])
    t1 = 0.2 + 2 * T_MEISSNER
    r = simulate(s, [1.0, 0.0], (0.2, t1), t_eval=[t1])
    edges = [0.2, d * T_MEISSNER, T_MEISSNER, (1 + d) * T_MEISSNER, 2 * T_MEISSNER, t1]
    x = np.array([1.0, 0.0])
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        k = a + b if np.mod(0.5 * (lo + hi), T_MEISSNER) < d * T_MEISSNER else a - b
        x = expm(np.array([[0.0, 1.0], [-k, 0.0]]) * (hi - lo)) @ x
    assert np.abs(r.x[:, -1] - x).max() <= 1e-10


def test_simulate_a_chain():
    system, K0, K1 = chain(7)
    n = 7
    x0 = np.linspace(-1.0, 1.0, 2 * n)
    r = simulate(system, x0, (0.0, 10.0), t_eval=np.linspace(0.0, 10.0, 11))

    def rhs(t, x):
        q, v = x[:n], x[n:]
        return np.concatenate([v, -0.002 * v - (K0 + 0.3 * np.cos(2.6 * t) * K1) @ q])

    ref = dop853(rhs, (0.0, 10.0), x0, r.t)
    assert np.abs(r.x - ref).max() <= 1e-10


@pytest.mark.parametrize("kwargs, error, match", [
    ({"x0": [1.0]}, ValueError, r"^`x0` must have 2 entries \(the state \[q; q'\]\), got 1$"),
    ({"t_span": (1.0, 0.0)}, ValueError, r"^`t_span` must be finite with t1 > t0"),
    ({"t_span": (0.0,)}, ValueError, r"^`t_span` must be \(t0, t1\)"),
    ({"t_eval": [20.0]}, ValueError, r"^`t_eval` must lie in `t_span`"),
    ({"forcing": 3.0}, TypeError, r"^`forcing` must be None"),
    ({"forcing": lambda t: [1.0, 2.0]}, ValueError, r"^`forcing` must return 1 values"),
])
def test_bad_simulation_input(kwargs, error, match):
    args = {"x0": [1.0, 0.0], "t_span": (0.0, 10.0), **kwargs}
    with pytest.raises(error, match=match):
        simulate(forced_mathieu(), **args)


def test_units_of_the_time_span():
    a = simulate(forced_mathieu(), [1.0, 0.0], ("0 s", "2000 ms"))
    b = simulate(forced_mathieu(), [1.0, 0.0], (0.0, 2.0))
    assert np.array_equal(a.t, b.t) and np.array_equal(a.x, b.x)


def test_results_have_a_one_line_repr_and_a_plot():
    s = chain(12)[0]
    fl = floquet(s)
    pr = periodic_response(forced_mathieu())
    sim = simulate(forced_mathieu(), [1.0, 0.0], (0.0, 5.0))
    assert isinstance(sim, SimulationResult)
    for r in (fl, pr, sim):
        text = repr(r)
        assert "\n" not in text and len(text) <= 200, text
    assert repr(fl).startswith("FloquetResult(j=")
    for r in (pr, sim):
        fig = r.plot()
        assert fig.axes[-1].get_xlabel() == "time (s)"
        assert len(fig.axes[0].lines) == 1
    assert fl.plot().axes[0].get_xlabel().startswith("Re b")


def test_a_family_shares_its_coefficients_and_matches_its_points():
    """The seam of a user's sweeps: a parametrised system at many values equals each
    point built alone (scipy's Mathieu convention: mathieu_system)."""
    from enginemount.periodic.family import family_systems

    base = PeriodicSystem(M=1.0, D=lambda t, p: p[2],
                          K=lambda t, p: p[0] - 2 * p[1] * np.cos(2 * t), period=np.pi,
                          parameter_values=[1.0, 0.0, 0.0])
    grid = [[1.0, 0.1, 0.0], [2.3, 0.7, 0.2], [5.0, 2.0, 0.05]]
    systems = family_systems(base, grid)
    assert all(s.coefficients is base.coefficients for s in systems)
    many = floquet_many(systems, accuracy=1e-10)
    for (a, q, c), r in zip(grid, many, strict=True):
        alone = floquet(mathieu_system(a, q, c), accuracy=1e-10)
        assert np.abs(r.multipliers - alone.multipliers).max() <= 1e-10
    built = family_systems(lambda a, q: mathieu_system(a, q), {"a": [1.0, 2.3], "q": 0.7})
    assert [s.parameter_values.tolist() for s in built] == [[1.0, 0.7, 0.0], [2.3, 0.7, 0.0]]
    with pytest.raises(ValueError, match="`values` must have 3 columns"):
        family_systems(base, [[1.0, 2.0]])
