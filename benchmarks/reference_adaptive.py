"""The monodromy matrix by scipy's adaptive ``solve_ivp`` on the matrix ODE.

``X' = P(t) X`` with ``X(0) = I``, all ``(2n)^2`` entries as one ODE and ``P(t)`` sampled
at each right-hand side: the code a user would write. It is the independent reference of
the tests and the baseline of ``benchmarks/floquet_performance.py``, not a path of the
tool (it is 50 to 100 times slower than :func:`enginemount.floquet`).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from enginemount.periodic.system import PeriodicSystem

__all__ = ["monodromy_adaptive"]


def monodromy_adaptive(system: PeriodicSystem, rtol: float = 1e-12, atol: float = 1e-14,
                       method: str = "DOP853") -> np.ndarray:
    """``X(T)``, shape (2n, 2n), by ``solve_ivp(method, rtol, atol)`` over one period."""
    m = 2 * system.n

    def rhs(t, x):
        return (system.state_matrix([t])[0] @ x.reshape(m, m)).ravel()

    sol = solve_ivp(rhs, (0.0, system.period), np.eye(m).ravel(), method=method,
                    rtol=rtol, atol=atol)
    return sol.y[:, -1].reshape(m, m)
