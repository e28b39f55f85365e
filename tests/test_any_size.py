"""Every analysis on systems of any size (issue 27, item 1): n = 1, 2, 7 and 60.

References, all independent of the code under test:

- the monodromy of a spring chain with a periodic spring, by scipy's DOP853 at rtol 1e-12
  (:func:`test_native_memory.dop853_monodromy`; Gauss-Legendre itself is tested there);
- the forced periodic response of that chain, ``x0 = (I - X(T))^-1 x_p(T)`` from DOP853
  on the augmented matrix equation, then DOP853 from ``x0`` to the output times;
- the steady state of a constant system under harmonic forcing, from numpy's complex
  solve of ``(K - w^2 M + i w D) Q = F``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from enginemount import PeriodicSystem, floquet, periodic_response
from enginemount.monodromy.driver import floquet_many
from enginemount.monodromy.integrators.hill import hill_multipliers
from enginemount.monodromy.spectra import match_multipliers
from enginemount.response.harmonic import harmonic_balance
from test_native_memory import chain, dop853_monodromy

SIZES = [1, 2, 7, 60]
W, DAMPING = 2.6, 0.05


def _multiplier_error(reference: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(match_multipliers(reference, b) - reference).max())


@pytest.mark.parametrize("n", SIZES)
def test_rk4_and_hill_at_any_size(n):
    system, K0, K1 = chain(n)
    ref = np.linalg.eigvals(dop853_monodromy(n, K0, K1, 0.3))
    rk4 = floquet(system, method="rk4", steps=200)
    # RK4's step-doubling estimate covers its error; 200 steps give about 1e-8 here
    assert _multiplier_error(ref, rk4.multipliers) <= 2 * rk4.error_estimate + 1e-12
    assert _multiplier_error(ref, rk4.multipliers) <= 1e-7
    if n <= 7:
        hill = floquet(system, method="hill", accuracy=1e-10)
        assert hill.converged
        assert _multiplier_error(ref, hill.multipliers) <= 1e-9
    else:   # 2 harmonics each side: a 600 x 600 eigenproblem (the automatic one is 3000)
        b, _ = hill_multipliers(system, 2)
        assert b.size == 2 * n
        assert _multiplier_error(ref, b) <= 1e-7


def test_floquet_many_mixes_sizes():
    systems = [chain(n, eps)[0] for n, eps in ((1, 0.3), (7, 0.2), (2, 0.3), (7, 0.4))]
    many = floquet_many(systems, accuracy=1e-9)
    for sy, r in zip(systems, many, strict=True):
        assert r.multipliers.size == 2 * sy.n
        alone = floquet(sy, accuracy=1e-9)
        assert np.abs(alone.monodromy - r.monodromy).max() <= 1e-12


def forced_chain(n: int, eps: float = 0.3):
    """:func:`test_native_memory.chain` with damping 0.05 and ``F = cos(2.6 t) e1``."""
    t = ca.SX.sym("t")
    K0 = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K1 = np.zeros((n, n))
    K1[0, 0] = 1.0
    K = ca.DM(K0) + eps * ca.cos(W * t) * ca.DM(K1)
    F = ca.vertcat(ca.cos(W * t), ca.DM.zeros(n - 1, 1))
    system = PeriodicSystem(M=np.eye(n), D=DAMPING * np.eye(n), K=K, F=F, period=2 * np.pi / W,
                            time=t)
    return system, K0, K1


def periodic_reference(n, K0, K1, eps, t_eval) -> np.ndarray:
    """``[q; q']`` (2n, m) of the periodic response at ``t_eval`` by DOP853."""
    T = 2 * np.pi / W

    def accel(t, q, v):
        a = -DAMPING * v - (K0 + eps * np.cos(W * t) * K1) @ q
        a[0] += np.cos(W * t)
        return a

    def rhs(t, y):
        Y = y.reshape(2 * n, 2 * n + 1)
        q, v = Y[:n], Y[n:]
        a = -DAMPING * v - (K0 + eps * np.cos(W * t) * K1) @ q
        a[0, -1] += np.cos(W * t)
        return np.vstack([v, a]).ravel()

    y0 = np.hstack([np.eye(2 * n), np.zeros((2 * n, 1))]).ravel()
    Y = solve_ivp(rhs, (0, T), y0, method="DOP853", rtol=1e-12, atol=1e-13).y[:, -1]
    Y = Y.reshape(2 * n, 2 * n + 1)
    x0 = np.linalg.solve(np.eye(2 * n) - Y[:, :-1], Y[:, -1])
    sol = solve_ivp(lambda t, x: np.concatenate([x[n:], accel(t, x[:n], x[n:])]), (0, T), x0,
                    method="DOP853", rtol=1e-12, atol=1e-13, t_eval=t_eval)
    return sol.y


@pytest.mark.parametrize("n", SIZES)
def test_forced_responses_at_any_size(n):
    """Collocation, shooting and harmonic balance at resolutions that keep n = 60 cheap:
    each within 1e-7 of the reference and within its own error estimate."""
    system, K0, K1 = forced_chain(n)
    multipliers = floquet(system).multipliers
    runs = {"collocation": periodic_response(system, intervals=8, samples=32,
                                             multipliers=multipliers),
            "shooting": periodic_response(system, "shooting", steps=64, samples=32,
                                          multipliers=multipliers),
            "harmonic balance": harmonic_balance(system, harmonics=4, samples=32,
                                                 multipliers=multipliers)}
    for label, r in runs.items():
        ref = periodic_reference(n, K0, K1, 0.3, r.t)
        x = np.vstack([r.q, r.qdot])
        err = float(np.abs(x - ref).max() / np.abs(ref).max())
        assert r.q.shape == (n, 32), label
        assert err <= 1e-7, label
        assert err <= 3 * r.error_estimate + 1e-10, label


def _random_lti(n: int, seed: int):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    M = A @ A.T / n + np.eye(n)
    B = rng.standard_normal((n, n))
    K = B @ B.T / n + 2 * np.eye(n)
    D = 0.05 * M + 0.02 * K
    f1, f2 = rng.standard_normal(n), rng.standard_normal(n)
    return M, D, K, f1, f2


@pytest.mark.parametrize("n", SIZES)
def test_constant_systems_against_the_complex_solve(n):
    """``F = f1 cos(w t) + f2 sin(2 w t)`` on a constant system: the steady state is
    ``Re sum_k Q_k exp(i k w t)`` with ``(K - (k w)^2 M + i k w D) Q_k = F_k``."""
    M, D, K, f1, f2 = _random_lti(n, n)
    w = 1.3
    t = ca.SX.sym("t")
    F = ca.DM(f1) * ca.cos(w * t) + ca.DM(f2) * ca.sin(2 * w * t)
    system = PeriodicSystem(M=M, D=D, K=K, F=F, period=2 * np.pi / w, time=t)
    multipliers = floquet(system).multipliers
    hb = harmonic_balance(system, harmonics=4, samples=40, multipliers=multipliers)
    col = periodic_response(system, intervals=8, samples=40, multipliers=multipliers)
    Q1 = np.linalg.solve(K - w**2 * M + 1j * w * D, f1)
    Q2 = np.linalg.solve(K - (2 * w) ** 2 * M + 2j * w * D, -1j * f2)
    e1, e2 = np.exp(1j * w * hb.t), np.exp(2j * w * hb.t)
    q = (np.outer(Q1, e1) + np.outer(Q2, e2)).real
    qdot = (np.outer(1j * w * Q1, e1) + np.outer(2j * w * Q2, e2)).real
    scale = np.abs(np.vstack([q, qdot])).max()
    for r, tol in ((hb, 1e-11), (col, 1e-5)):
        err = np.abs(np.vstack([r.q - q, r.qdot - qdot])).max() / scale
        assert err <= tol, r.method
        assert err <= 3 * r.error_estimate + 1e-12, r.method
