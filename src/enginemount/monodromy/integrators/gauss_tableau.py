"""The Butcher tableau of ``s``-stage Gauss-Legendre collocation, and its error constant.

Kept apart from the steps (:mod:`~enginemount.monodromy.integrators.gauss_steps`) and the
integrator (:mod:`~enginemount.monodromy.integrators.gauss`) so that both, and the
design NLP's monodromy blocks, take the method's numbers from one place.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np
from numpy.polynomial import legendre

__all__ = ["gauss_tableau", "kernel_tableau", "pade_error_constant"]


@cache
def gauss_tableau(stages: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Butcher tableau ``(A, b, c)`` of the ``stages``-stage Gauss-Legendre method.

    ``c`` are the Gauss nodes on [0, 1], ``b`` the weights, and
    ``A_ij = int_0^{c_i} l_j`` with ``l_j`` the Lagrange basis on ``c``, computed through
    the Legendre expansion ``l_j = b_j sum_k (2k+1) P_k(c_j) P_k`` (shifted), which
    stays accurate where a Vandermonde inverse does not (``stages`` > 10).
    """
    s = int(stages)
    if s < 1:
        raise ValueError(f"`stages` must be >= 1, got {stages}")
    x, w = legendre.leggauss(s)
    c, b = (x + 1.0) / 2.0, w / 2.0

    def P(k, arg):
        return legendre.legval(arg, np.eye(k + 1)[k])

    # int_0^{c} P_k(2 tau - 1) dtau = (P_{k+1}(x) - P_{k-1}(x)) / (2 (2k+1)), k >= 1
    integ = np.empty((s, s))
    integ[:, 0] = c
    for k in range(1, s):
        integ[:, k] = (P(k + 1, x) - P(k - 1, x)) / (2 * (2 * k + 1))
    Pc = np.stack([P(k, x) for k in range(s)], axis=1)
    A = (integ * (2 * np.arange(s) + 1)) @ Pc.T * b[None, :]
    for arr in (A, b, c):
        arr.setflags(write=False)
    return A, b, c


@cache
def kernel_tableau(stages: int) -> np.ndarray:
    """``[A, A^2, c, bA, b]`` of ``stages``-stage Gauss-Legendre, packed for the compiled
    step (:func:`~enginemount.native.floquet_kernels.segments_kernel`); read-only."""
    A, b, c = gauss_tableau(stages)
    T = np.concatenate([A.ravel(), (A @ A).ravel(), c, b @ A, b])
    T.setflags(write=False)
    return T


@cache
def pade_error_constant(stages: int) -> float:
    """``(s!)^2 / ((2s)! (2s+1)!)``: the local error constant of ``s``-stage Gauss."""
    s = int(stages)
    return math.factorial(s) ** 2 / (math.factorial(2 * s) * math.factorial(2 * s + 1))
