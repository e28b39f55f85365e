"""Classical RK4 for the linear matrix ODE ``X' = P(t) X``.

For a linear ODE one RK4 step is a matrix ``Phi_k`` that depends only on ``P`` at
``t_k``, ``t_k + h/2`` and ``t_k + h``::

    K1 = P1
    K2 = P2 (I + h/2 K1)
    K3 = P2 (I + h/2 K2)
    K4 = P4 (I + h K3)
    Phi = I + h/6 (K1 + 2 K2 + 2 K3 + K4)

so ``X(T) = Phi_{N-1} ... Phi_0``. Two kernels produce the ``Phi_k``:

* :func:`rk4_step_function`, a CasADi Function ``rk4_step(t, h, p) -> Phi`` built
  once per model and evaluated with ``map`` (also differentiable, for the optimiser);
* :func:`step_matrices`, numpy on sampled ``P`` stacks (any backend).

The product is formed by pairwise (tree) reduction of batched matrix products.

``numpy`` is the default kernel: on the 6-DOF paper model it takes about 13 us per
step against 41 us for the mapped ``rk4_step`` Function (whose symbolic 6 x 6 solve
runs in CasADi's virtual machine); both give the same matrices to round-off (tested).
The CasADi Function stays the differentiable path for the optimiser.

:class:`RK4` is the integrator behind the name ``"rk4"`` (the paper's method): its step
control doubles the steps and trusts the observed convergence ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from enginemount.errors import ModelError
from enginemount.monodromy.integrators import MAX_STEPS
from enginemount.monodromy.integrators.base import Integrator, Level, Product
from enginemount.monodromy.spectra import block_spectra
from enginemount.periodic.checks import check_mass
from enginemount.periodic.coefficients import state_matrices
from enginemount.periodic.sampling import function_cache
from enginemount.periodic.system import PeriodicSystem

__all__ = ["RK4", "rk4_step_function", "step_matrices", "monodromy_rk4", "rk4_product",
           "period_step_matrices", "ordered_product", "CHUNK"]

#: Steps handled per vectorised chunk (bounds memory for very long periods).
CHUNK = 2048

#: Unit round-off of float64.
_U = np.finfo(float).eps / 2


def step_matrices(P1: np.ndarray, P2: np.ndarray, P4: np.ndarray, h: float) -> np.ndarray:
    """RK4 step matrices from ``P`` at the start, middle and end of each step.

    Parameters
    ----------
    P1, P2, P4 : ndarray, shape (N, m, m)
        ``P(t_k)``, ``P(t_k + h/2)``, ``P(t_k + h)``.
    h : float
        Step, s.

    Returns
    -------
    ndarray, shape (N, m, m)
    """
    m = P1.shape[-1]
    eye = np.eye(m)
    K2 = P2 + 0.5 * h * (P2 @ P1)
    K3 = P2 + 0.5 * h * (P2 @ K2)
    K4 = P4 + h * (P4 @ K3)
    return eye + (h / 6.0) * (P1 + 2.0 * K2 + 2.0 * K3 + K4)


def ordered_product(Phi: np.ndarray) -> np.ndarray:
    """``Phi[N-1] @ ... @ Phi[0]`` by pairwise reduction (log2 N batched products)."""
    A = Phi
    while A.shape[0] > 1:
        if A.shape[0] % 2:
            last = A[-1:]
            A = A[:-1]
        else:
            last = None
        A = A[1::2] @ A[0::2]
        if last is not None:
            A = np.concatenate([A, last], axis=0)
    return A[0]


def rk4_step_function(coefficients: ca.Function, order: int = 2) -> ca.Function:
    """CasADi Function ``rk4_step(t, h, p) -> (Phi, trace_integral)`` (``order`` 1: of the
    first-order system ``x' = -D x``, ``M = I``).

    ``trace_integral`` is Simpson's rule for the integral of ``tr P`` over the step
    (the same three nodes as RK4), used for Liouville's formula. Built once per
    coefficient Function and kept on it
    (:func:`~enginemount.periodic.sampling.function_cache`).
    """
    store = function_cache(coefficients)
    key = "rk4_step" if order == 2 else "rk4_step_first"
    cached = store.get(key)
    if cached is not None:
        return cached
    np_ = coefficients.size1_in(1) * coefficients.size2_in(1)
    n = coefficients.size1_out(0)
    sym = ca.SX if coefficients.is_a("SXFunction") else ca.MX
    t = sym.sym("t")
    h = sym.sym("h")
    p = sym.sym("p", np_)

    def P(tt):
        M, D, K, _ = coefficients(tt, p)
        if order == 1:
            return -D
        sol = ca.solve(M, ca.horzcat(K, D))
        top = ca.horzcat(sym.zeros(n, n), sym.eye(n))
        return ca.vertcat(top, -sol)

    P1, P2, P4 = P(t), P(t + h / 2), P(t + h)
    eye = sym.eye(n if order == 1 else 2 * n)
    K1 = P1
    K2 = P2 + 0.5 * h * ca.mtimes(P2, K1)
    K3 = P2 + 0.5 * h * ca.mtimes(P2, K2)
    K4 = P4 + h * ca.mtimes(P4, K3)
    Phi = eye + (h / 6) * (K1 + 2 * K2 + 2 * K3 + K4)
    tr = (h / 6) * (ca.trace(P1) + 4 * ca.trace(P2) + ca.trace(P4))
    fun = ca.Function("rk4_step", [t, h, p], [Phi, tr], ["t", "h", "p"], ["Phi", "trace_integral"])
    store[key] = fun
    return fun


def _chunk_numpy(system: PeriodicSystem, t0: np.ndarray, h: float):
    nodes = np.empty(2 * t0.size + 1)
    nodes[0::2] = np.append(t0, t0[-1] + h)
    nodes[1::2] = t0 + 0.5 * h
    c = system.evaluate(nodes)
    check_mass(c)
    P = state_matrices(c, system.order)
    P1, P2, P4 = P[0:-1:2], P[1::2], P[2::2]
    tr = np.trace(P, axis1=1, axis2=2)
    trace_int = (h / 6.0) * float(np.sum(tr[0:-1:2] + 4.0 * tr[1::2] + tr[2::2]))
    return step_matrices(P1, P2, P4, h), trace_int


class _StepEvaluator:
    """``rk4_step`` mapped over ``m`` steps, bound to numpy buffers (zero copy)."""

    def __init__(self, step: ca.Function, m: int):
        self.m = m
        f = step.map(m, [False, True, True], [False, False])
        self.buf, self.run = f.buffer()
        n2 = step.size1_out(0)
        self.t = np.zeros(m)
        self.h = np.zeros(1)
        self.p = np.zeros(step.size1_in(2))
        self.Phi = np.zeros(n2 * n2 * m)
        self.tr = np.zeros(m)
        for i, arr in enumerate((self.t, self.h, self.p)):
            self.buf.set_arg(i, memoryview(arr))
        self.buf.set_res(0, memoryview(self.Phi))
        self.buf.set_res(1, memoryview(self.tr))
        self.n2 = n2

    def __call__(self, t0, h, p):
        self.t[:] = t0
        self.h[0] = h
        self.p[:] = p
        self.run()
        Phi = self.Phi.reshape(self.m, self.n2, self.n2).transpose(0, 2, 1).copy()
        return Phi, float(self.tr.sum())


def _chunk_casadi(system: PeriodicSystem, t0: np.ndarray, h: float):
    step = rk4_step_function(system.coefficients, system.order)
    # the step's mapped evaluators by size, kept on the step Function
    evaluators = function_cache(step).setdefault("evaluators", {})
    evaluator = evaluators.get(t0.size)
    if evaluator is None:
        if len(evaluators) > 32:
            evaluators.clear()
        evaluator = evaluators[t0.size] = _StepEvaluator(step, t0.size)
    Phi, tr = evaluator(t0, h, system.parameter_values)
    if not np.isfinite(Phi).all():
        nodes = np.concatenate([t0, [t0[-1] + h], t0 + 0.5 * h])
        check_mass(system.evaluate(nodes))
        raise ModelError("RK4 step matrices are not finite (is M(t) singular?)")
    return Phi, tr


def period_step_matrices(system: PeriodicSystem, steps: int, kernel: str = "numpy"):
    """All step matrices ``Phi_k`` of one period, shape (steps, states, states), and the
    trace integral (see :func:`monodromy_rk4`)."""
    out, trace_int = [], 0.0
    for Phi, tr in _chunks(system, steps, kernel):
        out.append(Phi)
        trace_int += tr
    return np.concatenate(out, axis=0), trace_int


def _chunks(system: PeriodicSystem, steps: int, kernel: str):
    """``(Phi, trace part)`` chunk by chunk, in order, over the system's step grid
    (equal steps between its breakpoints)."""
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"`steps` must be >= 1, got {steps}")
    if kernel not in ("numpy", "casadi"):
        raise ValueError(f"`kernel` must be 'numpy' or 'casadi', got {kernel!r}")
    if kernel == "casadi" and system.backend != "casadi":
        raise ValueError("kernel 'casadi' needs a CasADi-backed system")
    chunk = _chunk_casadi if kernel == "casadi" else _chunk_numpy
    for run in system.runs(steps):
        for start in range(0, run.count, CHUNK):
            k = np.arange(start, min(start + CHUNK, run.count))
            yield chunk(system, run.start + k * run.h, run.h)


def rk4_product(system: PeriodicSystem, steps: int, kernel: str = "numpy") -> Product:
    """:func:`monodromy_rk4` as a :class:`~enginemount.monodromy.integrators.base.Product`;
    its ``peak`` is the largest norm of the running product at the chunk
    boundaries (every :data:`CHUNK` steps) and at the end, a lower bound of the largest
    over all steps (RK4's floors are rarely what limits it)."""
    X = np.eye(system.states)
    peak = float(np.linalg.norm(X))
    trace_int = 0.0
    for Phi, tr in _chunks(system, steps, kernel):
        X = ordered_product(Phi) @ X
        peak = max(peak, float(np.linalg.norm(X)))
        trace_int += tr
    return Product(X, peak, math.nan, trace_int)


def monodromy_rk4(system: PeriodicSystem, steps: int, kernel: str = "numpy"):
    """Monodromy matrix ``X(T)`` from ``X(0) = I`` with ``steps`` RK4 steps.

    Parameters
    ----------
    system : PeriodicSystem
    steps : int
        Number of equal steps over one period.
    kernel : {"numpy", "casadi"}
        ``"numpy"`` samples ``P(t)`` and forms the step matrices with batched numpy;
        ``"casadi"`` evaluates the model's ``rk4_step`` Function with ``map``.

    Returns
    -------
    X : ndarray, shape (states, states)
    trace_integral : float
        Simpson approximation of the integral of ``tr P`` over the period.
    """
    prod = rk4_product(system, steps, kernel)
    return prod.X, prod.trace


@dataclass(frozen=True)
class RK4(Integrator):
    """Classical RK4 (order 4), the paper's method: ``"rk4"``.

    Parameters
    ----------
    kernel : {"numpy", "casadi"}
        Step-matrix kernel (:func:`monodromy_rk4`).

    Step control: a first guess from the phase error ``rho T (h rho)^4 / 120`` over the
    period (at least 8 steps), levels ``N/4, N/2, N, 2N, ...``, the observed convergence
    ratio always used (capped at 16), and ``floquet(..., extrapolate=True)`` allowed.
    """

    kernel: str = "numpy"
    name = "rk4"
    order = 4
    richardson = True

    def spectral_samples(self, samples: int) -> int:
        return samples

    def initial_steps(self, rho_t: float, accuracy: float) -> int:
        hrho = min(0.5, (120.0 * accuracy / max(rho_t, 1e-300)) ** 0.25)
        return int(min(MAX_STEPS, max(8, math.ceil(rho_t / hrho))))

    def first_levels(self, fine: int) -> tuple[int, int, bool]:
        mid = max(2, fine // 2)
        return (mid // 2 if mid >= 4 else mid), mid, False

    def grow(self, k: int) -> int:
        return 2 * k

    def with_kernel(self, kernel: str) -> RK4:
        return self if kernel == self.kernel else RK4(kernel)

    def products(self, systems, steps, check: bool = True) -> list[Product]:
        """:func:`rk4_product` of each system (the mass matrix is always checked)."""
        return [rk4_product(sy, N, kernel=self.kernel)
                for sy, N in zip(systems, steps, strict=True)]

    def levels(self, systems, steps, want, check: bool = True) -> list[Level]:
        """One :func:`rk4_product` per system; the eigenvalues of each whole matrix,
        and :func:`~enginemount.monodromy.spectra.conditioning_error` where wanted."""
        out = []
        for sy, N, w, p in zip(systems, steps, want,
                               self.products(systems, steps, check), strict=True):
            total = sum(r.count for r in sy.runs(N))
            floor = kappa = math.nan
            if w:
                _, fl, kp = block_spectra(p.X[None], [total], [p.peak], with_kappa=True)
                floor, kappa = float(fl[0]), float(kp[0])
            out.append(Level(total, p.X, np.linalg.eigvals(p.X), floor,
                             4 * _U * math.sqrt(total) * p.peak, math.nan, p.trace, kappa))
        return out

    def trace_integrals(self, systems, traces) -> np.ndarray:
        """Simpson's rule on the last level's RK4 nodes."""
        return np.asarray(traces, dtype=float)
