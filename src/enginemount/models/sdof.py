"""The single-degree-of-freedom rotor-mount system (paper eqs 27-29).

Only the pitch ``q5`` is free, no pistons, A at D. In the crank angle ``g = omega t``
(dimensionless time) the paper's eq 29 reads::

    (1 - eps sin^2 g) q'' - 3/2 eps sin(2g) q' + delta q = 0,     period pi

with ``eps = (JB0_22 - JB0_33) / (JA22 + JB0_22)`` and ``delta = lambda^2 / omega^2``.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from ..system import PeriodicSystem

__all__ = ["sdof_coefficients", "sdof_system", "SDOF_PARAMETERS"]

#: Parameter names (dimensionless) of the SDOF system, in the order of ``p``.
SDOF_PARAMETERS = ("delta", "eps")

#: Velocity coefficient of eq 29 per formulation.
_VELOCITY = {"paper": 1.5}


@lru_cache(maxsize=None)
def sdof_coefficients(formulation: str = "paper") -> ca.Function:
    """Function ``(g, p=[delta, eps]) -> (M, D, K, F)`` of eq 29, built once."""
    if formulation not in _VELOCITY:
        raise ValueError(f"`formulation` must be one of {sorted(_VELOCITY)}, got {formulation!r}")
    g = ca.SX.sym("g")
    p = ca.SX.sym("p", 2)
    delta, eps = p[0], p[1]
    M = 1 - eps * ca.sin(g) ** 2
    D = -_VELOCITY[formulation] * eps * ca.sin(2 * g)
    return ca.Function("coefficients", [g, p], [M, D, delta, ca.SX(0)],
                       ["t", "p"], ["M", "D", "K", "F"])


def sdof_system(delta: float, eps: float, formulation: str = "paper") -> PeriodicSystem:
    """Eq 29 as a :class:`PeriodicSystem` in dimensionless time (period pi).

    Examples
    --------
    >>> from enginemount import floquet
    >>> floquet(sdof_system(delta=0.3, eps=0.0)).stability
    'marginally stable'
    """
    return PeriodicSystem.from_function(sdof_coefficients(formulation), np.pi,
                                        [delta, eps], name=f"sdof-{formulation}")
