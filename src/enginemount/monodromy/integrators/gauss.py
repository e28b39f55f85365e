"""Gauss-Legendre collocation for the monodromy of ``M(t) q'' + D(t) q' + K(t) q = 0``.

The ``s``-stage Gauss-Legendre method has order ``2s``, is A-stable and symplectic
(undamped Lagrangian systems keep their multipliers on the unit circle), and its error
per step on an oscillation of frequency ``w`` is the Pade error of the diagonal
``[s/s]`` approximant of ``exp``, ``(s!)^2 / ((2s)! (2s+1)!) (h w)^(2s+1)``. With
``s = 8`` (order 16) a step may span a third of the fastest natural period at 1e-8,
where RK4 needs hundreds of steps per period: that is what makes low speeds cheap.

The method's numbers are in :mod:`~enginemount.monodromy.integrators.gauss_tableau`,
its steps (on the second-order form, no ``M^-1``; compiled kernel or numpy) in
:mod:`~enginemount.monodromy.integrators.gauss_steps`. :class:`GaussLegendre` is the
integrator behind the names ``"gauss<order>"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from enginemount.monodromy.integrators import MAX_STEPS
from enginemount.monodromy.integrators.base import Integrator, Product
from enginemount.monodromy.integrators.gauss_steps import (
    BATCH_STEPS,
    gauss_many_parts,
    gauss_product,
    monodromy_gauss,
    monodromy_gauss_many,
)
from enginemount.monodromy.integrators.gauss_tableau import (
    gauss_tableau,
    kernel_tableau,
    pade_error_constant,
)
from enginemount.monodromy.ladder import asymptotic, ladder_factor
from enginemount.monodromy.spectra import trace_integrals_of

__all__ = ["GaussLegendre", "gauss_tableau", "kernel_tableau", "monodromy_gauss",
           "monodromy_gauss_many", "gauss_product", "pade_error_constant", "BATCH_STEPS",
           "Product"]


@dataclass(frozen=True)
class GaussLegendre(Integrator):
    """``s``-stage Gauss-Legendre collocation of order ``2s``: ``"gauss<order>"``.

    Parameters
    ----------
    order : int
        Even, 2 to 40 (``"gauss16"``: 8 stages, the default method).
    batch_steps : int
        Steps per call of the compiled kernel (:data:`BATCH_STEPS`).
    split_dofs : bool
        Step uncoupled DOF groups separately (False: all coupled, for benchmarks).
    native : bool
        Compiled step and trace kernels when they can be built (False: numpy, the
        fallback without a compiler; the same to round-off).

    Step control: a first guess from the Pade error ``rho T c_s (h rho)^(2s)`` (at least
    3 steps), levels growing by :func:`~enginemount.monodromy.ladder.ladder_factor`, the
    observed ratio trusted only in the asymptotic range
    (:func:`~enginemount.monodromy.ladder.asymptotic`); the levels of many systems are
    integrated together (:func:`monodromy_gauss_many`).
    """

    order: int = 16
    batch_steps: int = BATCH_STEPS
    split_dofs: bool = True
    native: bool = True

    def __post_init__(self):
        if not (isinstance(self.order, int) and self.order % 2 == 0
                and 2 <= self.order <= 40):
            raise ValueError(f"`order` must be an even integer from 2 to 40, "
                             f"got {self.order!r}")
        object.__setattr__(self, "_factor", ladder_factor(self.order))

    @property
    def name(self) -> str:
        return f"gauss{self.order}"

    @property
    def stages(self) -> int:
        """``s = order / 2``."""
        return self.order // 2

    def initial_steps(self, rho_t: float, accuracy: float) -> int:
        stages = self.stages
        c = pade_error_constant(stages)
        hrho = min(3.0, (0.25 * accuracy / (c * max(rho_t, 1e-300))) ** (1.0 / (2 * stages)))
        return int(min(MAX_STEPS, max(3, math.ceil(rho_t / hrho))))

    def first_levels(self, fine: int) -> tuple[int, int, bool]:
        r = self._factor
        aimed_up = fine < 32 * r * r
        if aimed_up:
            fine = math.ceil(r * fine)
        mid = max(2, round(fine / r))
        coarse = max(1, min(mid - 1, round(fine / r**2)))
        return coarse, mid, coarse < 32 or aimed_up

    def grow(self, k: int) -> int:
        return max(k + 1, math.ceil(self._factor * k))

    def trusts(self, ratio, d_prev, expected, b, coarse_steps) -> bool:
        return asymptotic(ratio, d_prev, expected, b, coarse_steps)

    @property
    def nodes(self):
        """The Gauss nodes on [0, 1]: where a step samples the coefficients."""
        return gauss_tableau(self.stages)[2]

    def products(self, systems, steps, check: bool = True) -> list[Product]:
        """:func:`monodromy_gauss_many` with details; no trace (see
        :meth:`trace_integrals`)."""
        return monodromy_gauss_many(systems, steps, self.stages, check=check,
                                    batch_steps=self.batch_steps,
                                    split_dofs=self.split_dofs, native=self.native,
                                    details=True)

    def product_arrays(self, systems, steps, check: bool = True) -> tuple:
        """:meth:`products` as arrays, without a :class:`Product` per system
        (:func:`~enginemount.monodromy.integrators.gauss_steps.gauss_many_parts`)."""
        X, peak, rough = gauss_many_parts(systems, steps, self.stages, check,
                                          self.batch_steps, self.split_dofs, self.native)
        return np.array(X), np.array(peak), rough, [None] * len(X)

    def trace_integrals(self, systems, traces):
        return trace_integrals_of(systems, native=self.native)
