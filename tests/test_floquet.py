"""Floquet engine against independent references: expm, scipy Mathieu, Liouville,
an adaptive integrator, and the structure of Hamiltonian systems."""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.linalg import expm
from scipy.special import mathieu_a, mathieu_b

from enginemount import ModelError, PeriodicSystem, floquet
from enginemount.monodromy.integrators.rk4 import monodromy_rk4
from reference_adaptive import monodromy_adaptive


def mathieu(a, q):
    t = ca.SX.sym("t")
    return PeriodicSystem(M=1.0, D=0.0, K=a - 2 * q * ca.cos(2 * t), period=np.pi, time=t)


def random_lti(n, seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    M = A @ A.T + n * np.eye(n)
    B = rng.normal(size=(n, n))
    K = B @ B.T + np.eye(n)
    Cm = rng.normal(size=(n, n))
    D = 0.1 * (Cm @ Cm.T) + 0.5 * (Cm - Cm.T)   # damping plus a gyroscopic part
    return M, D, K


@pytest.mark.parametrize("n", [1, 3, 6])
@pytest.mark.parametrize("kernel", ["numpy", "casadi"])
def test_constant_coefficients_match_expm(n, kernel):
    M, D, K = random_lti(n, seed=n)
    T = 0.7
    r = floquet(PeriodicSystem(M=M, D=D, K=K, period=T), accuracy=1e-9, kernel=kernel,
                method="rk4")
    Minv = np.linalg.inv(M)
    P = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])
    X = expm(P * T)
    b_ref = np.linalg.eigvals(X)
    err = max(np.abs(b_ref - r.multipliers[np.argmin(np.abs(b_ref[:, None] - r.multipliers),
                                                      axis=1)]))
    assert err < 1e-9
    assert err <= 10 * r.error_estimate + 1e-13  # the estimate is not optimistic
    assert np.allclose(r.monodromy, X, atol=1e-8)
    # Liouville: det X = exp(-T tr(M^-1 D))
    assert np.isclose(r.trace_integral, -T * np.trace(Minv @ D), rtol=1e-12)
    assert r.liouville_residual < 2 * n * 1e-9   # det error from 2n multiplier errors


@pytest.mark.parametrize("q", [0.5, 2.0])
@pytest.mark.parametrize("m", [0, 1, 2, 3])
def test_mathieu_characteristic_values(m, q):
    """At a = a_m(q) or b_m(q) the solution has period pi or 2 pi, so the trace of
    X(pi) is 2 (-1)^m exactly; between b_m and a_m (m >= 1) the equation is unstable."""
    for a in ([mathieu_a(m, q)] + ([mathieu_b(m, q)] if m >= 1 else [])):
        r = floquet(mathieu(a, q), steps=4000)
        assert np.trace(r.monodromy) / 2 == pytest.approx((-1) ** m, abs=1e-10)
    if m >= 1:
        mid = 0.5 * (mathieu_a(m, q) + mathieu_b(m, q))
        assert floquet(mathieu(mid, q)).stability == "unstable"
        above = mathieu_a(m, q) + 0.05 * (mathieu_b(m + 1, q) - mathieu_a(m, q))
        inside = floquet(mathieu(above, q))
        assert inside.stability == "marginally stable"
        assert inside.stable


def test_mathieu_exponent_inside_stable_band():
    """Between the curves, cos(pi nu) = tr X(pi) / 2 gives |b| = 1 and arg b = pi nu."""
    r = floquet(mathieu(2.5, 0.6))
    c = np.trace(r.monodromy) / 2
    assert abs(c) < 1
    assert np.allclose(np.abs(r.multipliers), 1, atol=1e-8)
    assert np.isclose(abs(np.angle(r.multipliers[0])), np.arccos(c), atol=1e-8)


def test_hamiltonian_multipliers_in_reciprocal_pairs():
    """Two coupled Mathieu oscillators (undamped, Lagrangian): the spectrum of X(T)
    is closed under b -> 1/b, and det X(T) = 1."""
    t = ca.SX.sym("t")
    K = ca.vertcat(ca.horzcat(1.2 - 1.6 * ca.cos(2 * t), 0.3),
                   ca.horzcat(0.3, 4.1 - 0.8 * ca.cos(2 * t)))
    M = np.array([[1.0, 0.2], [0.2, 1.5]])
    r = floquet(PeriodicSystem(M=M, D=np.zeros((2, 2)), K=K, period=np.pi, time=t))
    b = r.multipliers
    assert r.instability_factor > 1.01   # a point inside a tongue, so pairs are real
    for bi in b:
        assert np.min(np.abs(b - 1 / bi)) < 1e-7
    assert np.isclose(np.linalg.det(r.monodromy), 1.0, atol=1e-9)


def test_liouville_time_varying_damping():
    """q'' + c (1 + 0.5 cos t) q' + (2 + cos t) q = 0: det X(2 pi) = exp(-2 pi c)."""
    c = 0.3
    sysm = PeriodicSystem(M=lambda t: np.eye(1),
                          D=lambda t: np.array([[c * (1 + 0.5 * np.cos(t))]]),
                          K=lambda t: np.array([[2 + np.cos(t)]]), period=2 * np.pi)
    r = floquet(sysm)
    assert np.isclose(r.trace_integral, -2 * np.pi * c, rtol=1e-10)
    assert np.isclose(np.linalg.det(r.monodromy), np.exp(-2 * np.pi * c), rtol=1e-8)
    assert r.liouville_residual < 1e-8
    assert r.stability == "asymptotically stable"


def _reference_monodromy(system, rtol=1e-12):
    return monodromy_adaptive(system, rtol=rtol, atol=1e-13)


def test_rk4_is_fourth_order():
    s = mathieu(1.7, 0.9)
    X_ref = _reference_monodromy(s)
    errs = [np.abs(monodromy_rk4(s, N)[0] - X_ref).max() for N in (40, 80, 160, 320)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 4) < 0.15), orders


def test_automatic_steps_meet_accuracy_against_adaptive_integrator():
    s = mathieu(3.3, 1.1)
    b_ref = np.linalg.eigvals(_reference_monodromy(s))
    for acc in (1e-6, 1e-9):
        r = floquet(s, accuracy=acc)
        assert r.converged and r.error_estimate <= acc
        err = np.abs(np.sort_complex(b_ref) - np.sort_complex(r.multipliers)).max()
        assert err < 3 * acc


def test_callable_and_casadi_backends_agree():
    """A numpy callable traces into CasADi; one written with ``math`` does not (a
    ``math`` function turns a symbol into a number) and is evaluated sample by sample.
    All three give the same monodromy."""
    t = ca.SX.sym("t")
    sym = PeriodicSystem(M=1 + 0.3 * ca.sin(t), D=0.05, K=4 + ca.cos(t), period=2 * np.pi, time=t)
    traced = PeriodicSystem(M=lambda t: [[1 + 0.3 * np.sin(t)]], D=lambda t: [[0.05]],
                            K=lambda t: [[4 + np.cos(t)]], period=2 * np.pi)
    num = PeriodicSystem(M=lambda t: [[1 + 0.3 * math.sin(t)]], D=lambda t: [[0.05]],
                         K=lambda t: [[4 + math.cos(t)]], period=2 * np.pi)
    assert sym.backend == "casadi" and traced.backend == "casadi" and num.backend == "numpy"
    a, b, c = (floquet(s, steps=500) for s in (sym, traced, num))
    assert np.allclose(a.monodromy, b.monodromy, rtol=0, atol=1e-13)
    assert np.allclose(a.monodromy, c.monodromy, rtol=0, atol=1e-13)


def test_casadi_function_input():
    t = ca.SX.sym("t")
    Kf = ca.Function("K", [t], [3 - ca.cos(2 * t)])
    r = floquet(PeriodicSystem(M=1.0, D=0.0, K=Kf, period=np.pi), steps=800)
    r2 = floquet(mathieu(3.0, 0.5), steps=800)
    assert np.allclose(r.monodromy, r2.monodromy, atol=1e-14)


def test_fixed_steps_reported():
    r = floquet(mathieu(2.0, 0.3), steps=123)
    assert r.steps == 123 and r.accuracy is None and r.error_estimate > 0


def test_singular_mass_matrix_is_reported():
    """A user's M(t) that changes sign is refused when the system is built; a model's
    system (built from its Function, not checked then) by the engine."""
    t = ca.SX.sym("t")
    with pytest.raises(ValueError, match="`M` must be positive definite"):
        PeriodicSystem(M=ca.cos(t), D=0.0, K=1.0, period=2 * np.pi, time=t)
    p = ca.SX.sym("p", 0)
    fun = ca.Function("coefficients", [t, p], [ca.cos(t), ca.SX(0), ca.SX(1), ca.SX(0)])
    with pytest.raises(ModelError, match="singular"):
        floquet(PeriodicSystem.from_function(fun, 2 * np.pi, []))


@pytest.mark.parametrize("kwargs, match", [
    ({"period": 0.0}, "period"),
    ({"period": float("nan")}, "period"),
    ({"period": 1.0, "M": np.eye(2), "K": np.ones((2, 3))}, "`K` must be of shape"),
])
def test_bad_system_arguments(kwargs, match):
    args = {"M": 1.0, "D": 0.0, "K": 1.0, **kwargs}
    with pytest.raises(ValueError, match=match):
        PeriodicSystem(**args)


def test_input_kinds_agree():
    """Scalar callables, MX expressions, mixed arrays and callables: the same system."""
    t = ca.MX.sym("t")
    systems = [
        PeriodicSystem(M=lambda t: 1.0, D=lambda t: 0.0, K=lambda t: 2 - np.cos(2 * t),
                       period=np.pi),
        PeriodicSystem(M=1.0, D=0.0, K=2 - ca.cos(2 * t), period=np.pi, time=t),
        PeriodicSystem(M=[[1.0]], D=[[0.0]], K=lambda t: [[2 - np.cos(2 * t)]], period=np.pi),
    ]
    X = [floquet(s, steps=300).monodromy for s in systems]
    for Xi in X[1:]:
        np.testing.assert_allclose(Xi, X[0], atol=1e-13)


def test_mathieu_producer_matches_expression():
    from enginemount.models.mathieu import mathieu_system

    a = floquet(mathieu_system(1.7, 0.9), steps=400).monodromy
    b = floquet(mathieu(1.7, 0.9), steps=400).monodromy
    np.testing.assert_allclose(a, b, atol=1e-13)


@pytest.mark.parametrize("n", [1, 4])
def test_richardson_extrapolation_error_estimate_holds(n):
    M, D, K = random_lti(n, seed=10 + n)
    T = 3.0
    r = floquet(PeriodicSystem(M=M, D=D, K=K, period=T), accuracy=1e-9, extrapolate=True,
                method="rk4")
    Minv = np.linalg.inv(M)
    P = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ D]])
    b_ref = np.linalg.eigvals(expm(P * T))
    from enginemount.monodromy.spectra import match_multipliers

    err = np.abs(match_multipliers(b_ref, r.multipliers) - b_ref).max()
    assert r.converged and err <= max(r.error_estimate, 1e-13)
    assert np.allclose(r.monodromy, expm(P * T), atol=1e-9)


@pytest.mark.parametrize("stages", [1, 2, 3, 5, 8, 12])
def test_gauss_tableau_is_the_collocation_method_of_order_2s(stages):
    """B(2s) and C(s): b integrates t^k exactly up to k = 2s - 1, and A integrates the
    polynomials of degree < s from 0 to each node; c are the Legendre roots."""
    from enginemount.monodromy.integrators.gauss import gauss_tableau

    A, b, c = gauss_tableau(stages)
    k = np.arange(2 * stages)
    np.testing.assert_allclose(b @ c[:, None] ** k, 1.0 / (k + 1), rtol=0, atol=1e-14)
    j = np.arange(stages)
    np.testing.assert_allclose(A @ c[:, None] ** j, c[:, None] ** (j + 1) / (j + 1),
                               rtol=0, atol=1e-14)
    if stages == 3:   # the classical 3-stage coefficients
        r15 = np.sqrt(15.0)
        np.testing.assert_allclose(A[0], [5 / 36, 2 / 9 - r15 / 15, 5 / 36 - r15 / 30],
                                   atol=1e-15)


@pytest.mark.parametrize("method, stages", [("gauss6", 3), ("gauss10", 5), ("gauss16", 8)])
def test_gauss_matches_expm_and_has_order_2s(method, stages):
    M, D, K = random_lti(3, seed=21)
    T = 1.3
    Minv = np.linalg.inv(M)
    P = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ D]])
    X = expm(P * T)
    s = PeriodicSystem(M=M, D=D, K=K, period=T)
    r = floquet(s, accuracy=1e-10, method=method)
    assert r.method == method
    assert np.allclose(r.monodromy, X, atol=1e-10)
    assert np.isclose(r.trace_integral, -T * np.trace(Minv @ D), rtol=1e-12)
    from enginemount.monodromy.integrators.gauss import monodromy_gauss

    # Order from a log-log fit; the reference is 12-stage Gauss (order 24) with
    # many steps, checked against DOP853 below.
    m = mathieu(20.0, 0.9)
    X_ref = monodromy_gauss(m, 64, 12)[0]
    assert np.abs(X_ref - _reference_monodromy(m)).max() < 1e-10
    Ns = {3: (10, 20, 40), 5: (6, 8, 10, 12, 14), 8: (3, 4, 5, 6, 7)}[stages]
    errs = [np.abs(monodromy_gauss(m, N, stages)[0] - X_ref).max() for N in Ns]
    order = -np.polyfit(np.log(Ns), np.log(errs), 1)[0]
    assert abs(order - 2 * stages) < 0.3, order


def test_reduced_gauss_step_equals_first_order_collocation():
    """The stage system on the second-order form (no M^-1) is the same step as the
    first-order Gauss collocation of X' = P(t) X."""
    from enginemount.monodromy.integrators.gauss import gauss_tableau, monodromy_gauss

    t = ca.SX.sym("t")
    M = ca.DM([[2.0, 0.3], [0.3, 1.0]]) + 0.4 * ca.sin(t) * ca.DM([[1, 0.2], [0.2, 0.5]])
    D = ca.DM([[0.1, 0.5], [-0.5, 0.2]]) * (1 + 0.3 * ca.cos(2 * t))
    K = ca.DM([[5.0, -1.0], [-1.0, 3.0]]) + ca.cos(t) * ca.DM([[1.0, 0], [0, 0.5]])
    s = PeriodicSystem(M=M, D=D, K=K, period=2 * np.pi, time=t)
    A, b, c = gauss_tableau(4)
    N, m = 7, 4
    h = s.period / N
    X = np.eye(m)
    for k in range(N):
        P = s.state_matrix((k + c) * h)
        G = np.eye(4 * m) - h * np.block([[A[i, j] * P[i] for j in range(4)] for i in range(4)])
        Ks = np.linalg.solve(G, np.concatenate(P, axis=0)).reshape(4, m, m)
        X = (np.eye(m) + h * np.tensordot(b, Ks, axes=1)) @ X
    np.testing.assert_allclose(monodromy_gauss(s, N, 4)[0], X, rtol=0, atol=1e-12)


def test_gauss6_keeps_undamped_multipliers_on_the_circle():
    """Symplectic: a stable undamped Mathieu system keeps |b| = 1 to round-off, where
    RK4 pulls the multipliers inside by its truncation error."""
    s = mathieu(2.5, 0.6)
    g = floquet(s, steps=40, method="gauss6")
    g16 = floquet(s, steps=10, method="gauss16")
    r = floquet(s, steps=40, method="rk4")
    assert abs(np.abs(g16.multipliers).max() - 1) < 1e-13
    assert abs(np.abs(g.multipliers).max() - 1) < 1e-13
    assert 1 - np.abs(r.multipliers).max() > 1e-9
