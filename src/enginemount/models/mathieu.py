"""The damped Mathieu equation ``x'' + c x' + (a - 2 q cos 2t) x = 0`` (period pi)."""

from __future__ import annotations

from functools import cache

import casadi as ca
import numpy as np

from enginemount.periodic.system import PeriodicSystem

__all__ = ["mathieu_system"]


@cache
def _coefficients() -> ca.Function:
    t = ca.SX.sym("t")
    p = ca.SX.sym("p", 3)
    a, q, c = p[0], p[1], p[2]
    return ca.Function("coefficients", [t, p], [ca.SX(1), c, a - 2 * q * ca.cos(2 * t), ca.SX(0)],
                       ["t", "p"], ["M", "D", "K", "F"])


def mathieu_system(a: float, q: float, damping: float = 0.0) -> PeriodicSystem:
    """Mathieu's equation in scipy's convention (``scipy.special.mathieu_a(m, q)``).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.special import mathieu_a
    >>> from enginemount import floquet
    >>> X = floquet(mathieu_system(mathieu_a(1, 0.8), 0.8), steps=2000).monodromy
    >>> round(float(np.trace(X)) / 2, 8)     # a_1: pi-antiperiodic solution
    -1.0
    """
    return PeriodicSystem.from_function(_coefficients(), np.pi, [a, q, damping], name="mathieu")
