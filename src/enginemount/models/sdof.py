"""The single-degree-of-freedom rotor-mount system (paper eqs 27-29).

Only the pitch ``q5`` is free, no pistons, A at D. In the crank angle ``g = omega t``
(dimensionless time) the paper's eq 29 reads::

    (1 - eps sin^2 g) q'' - 3/2 eps sin(2g) q' + delta q = 0,     period pi

with ``eps = (JB0_22 - JB0_33) / (JA22 + JB0_22)`` and ``delta = lambda^2 / omega^2``.

The consistent formulation reduces to ``d/dt[(JA22 + JB22(t)) q5'] + K55 q5 = 0``, i.e.
the same equation with ``eps sin(2g)`` (coefficient 1) in place of ``3/2 eps sin(2g)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import casadi as ca
import numpy as np

from enginemount.errors import ProblemError
from enginemount.periodic.system import PeriodicSystem
from enginemount.plant.parameters import ParameterVector, quantity

__all__ = ["sdof_coefficients", "sdof_system", "SDOF_PARAMETERS", "SdofModel", "SdofParameters"]

#: Parameter names (dimensionless) of the SDOF system, in the order of ``p``.
SDOF_PARAMETERS = ("delta", "eps")

#: Velocity coefficient of eq 29 per formulation.
_VELOCITY = {"paper": 1.5, "consistent": 1.0}


@cache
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


@dataclass(frozen=True)
class SdofParameters:
    """Parameters of eq 29 (both dimensionless)."""

    delta: object = quantity("1", "lambda^2 / omega^2")
    eps: object = quantity("1", "(JB0_22 - JB0_33) / (JA22 + JB0_22)")


@dataclass(frozen=True)
class SdofModel:
    """Eq 29 with the same interface as :class:`~enginemount.models.base.EngineModel`.

    Time is the crank angle ``g`` (rad), so the period is pi.
    """

    formulation: str
    parameters: ParameterVector
    coefficients: ca.Function
    dof_names: tuple = ("q5",)
    dof_units: tuple = ("rad",)
    time_unit: str = "rad"

    @classmethod
    def build(cls, delta: float, eps: float, formulation: str = "paper") -> SdofModel:
        return cls(formulation, ParameterVector(SdofParameters(delta, eps)),
                   sdof_coefficients(formulation))

    def values(self, overrides=None) -> np.ndarray:
        return self.parameters.values_with(overrides)

    def system(self, values=None, overrides=None) -> PeriodicSystem:
        v = self.values(overrides) if values is None else np.asarray(values, dtype=float)
        if not v[1] < 1:
            raise ProblemError("eps", f"must be < 1, got {v[1]}")
        return PeriodicSystem.from_function(self.coefficients, np.pi, v,
                                            name=f"sdof-{self.formulation}")
