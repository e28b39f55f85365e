"""The NLP's monodromy ``X(T; p)`` over one revolution ``T = 1 / f``, with the speed ``f``
(Hz) a symbol so that one graph serves every speed: the product of ``steps`` step
matrices of an integrator of :mod:`enginemount.monodromy.integrators` (the Floquet
engine's own objects), written in CasADi.

Each block is a small class built from the integrator object (its tableau, its stages)
and the step count (:func:`monodromy_block` picks the class by the integrator's family,
:data:`BLOCKS`):

* :class:`GaussMonodromy`: ``s``-stage Gauss-Legendre in second-order form
  (:mod:`enginemount.monodromy.integrators.gauss`), its Butcher tableau from
  :func:`~enginemount.monodromy.integrators.gauss_tableau.gauss_tableau` of the
  integrator's ``stages``. A step solves a linear system for its stage accelerations;
  CasADi differentiates that solve by the implicit-function theorem (the derivative of
  ``L^-1 R`` is ``L^-1 (dR - dL L^-1 R)``), so no iteration is differentiated.
* :class:`RK4Monodromy`: the RK4 integrator's own CasADi step
  (:func:`~enginemount.monodromy.integrators.rk4.rk4_step_function`), the reference.
* :class:`AveragedMonodromy`: the LTI model (coefficients averaged over a revolution,
  :func:`~enginemount.design.averaged.averaged_matrices`): every step is the same
  Gauss-Legendre matrix and ``X`` its power, by repeated squaring. Its step is
  Gauss-Legendre whatever the time-varying block (for RK4, the default ``gauss16``).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.design.averaged import averaged_matrices
from enginemount.monodromy.integrators import DEFAULT_METHOD, integrator_for
from enginemount.monodromy.integrators.gauss import GaussLegendre
from enginemount.monodromy.integrators.gauss_tableau import gauss_tableau
from enginemount.monodromy.integrators.rk4 import RK4, rk4_step_function

__all__ = ["MonodromyBlock", "GaussMonodromy", "RK4Monodromy", "AveragedMonodromy",
           "BLOCKS", "block_type", "monodromy_block", "monodromy_graph",
           "gauss_step_function"]


def _gauss_step(h, Ms, Ds, Ks, stages: int):
    """One Gauss-Legendre step matrix from the stage matrices (lists of ``stages``)."""
    A, b, c = gauss_tableau(stages)
    A2, bA = A @ A, b @ A
    n = Ms[0].shape[0]
    rows, rhs = [], []
    for i in range(stages):
        blocks = []
        for k in range(stages):
            blk = h * A[i, k] * Ds[i] + h**2 * A2[i, k] * Ks[i]
            if i == k:
                blk = blk + Ms[i]
            blocks.append(blk)
        rows.append(ca.horzcat(*blocks))
        rhs.append(ca.horzcat(-Ks[i], -(h * c[i] * Ks[i] + Ds[i])))
    acc = ca.solve(ca.vertcat(*rows), ca.vertcat(*rhs))       # (s n, 2n)
    eye = ca.MX.eye(n)
    top = ca.horzcat(eye, h * eye)
    bot = ca.horzcat(ca.MX.zeros(n, n), eye)
    for i in range(stages):
        ai = acc[i * n:(i + 1) * n, :]
        top = top + h**2 * bA[i] * ai
        bot = bot + h * b[i] * ai
    return ca.vertcat(top, bot)


def gauss_step_function(coefficients: ca.Function, stages: int) -> ca.Function:
    """CasADi Function ``gauss_step(t, h, p) -> Phi`` (2n x 2n): one ``stages``-stage
    Gauss-Legendre step of ``M q'' + D q' + K q = 0`` in second-order form (module
    docstring of :mod:`enginemount.monodromy.integrators.gauss`)."""
    _, _, c = gauss_tableau(stages)
    np_ = coefficients.size1_in(1)
    t, h = ca.MX.sym("t"), ca.MX.sym("h")
    p = ca.MX.sym("p", np_)
    Ms, Ds, Ks = [], [], []
    for ci in c:
        M, D, K, _ = coefficients(t + ci * h, p)
        Ms.append(M)
        Ds.append(D)
        Ks.append(K)
    return ca.Function("gauss_step", [t, h, p], [_gauss_step(h, Ms, Ds, Ks, stages)])


class MonodromyBlock:
    """``X(1 / f)`` as the product of ``steps`` step matrices of ``integrator``.

    A subclass gives :meth:`step_function` (the CasADi step ``(t, h, p) -> Phi``, or a
    list whose first output is ``Phi``) and :attr:`steps_accuracy`: the accuracy at
    which the adaptive Floquet engine's step count at the start design, times 1.5, is
    the NLP's default step count (:func:`~enginemount.design.terms.default_steps`).
    """

    steps_accuracy: float = 1e-9

    def __init__(self, integrator, steps: int):
        self.integrator = integrator
        self.steps = int(steps)

    def step_function(self, coefficients: ca.Function) -> ca.Function:
        raise NotImplementedError

    def graph(self, coefficients: ca.Function, p: ca.MX, f: ca.MX) -> ca.MX:
        """``X(1 / f)`` (MX, 2n x 2n) at parameters ``p`` and speed ``f`` (symbols)."""
        steps = self.steps
        m = 2 * coefficients.size1_out(0)
        h = 1.0 / (f * steps)
        Xs, Ps = ca.MX.sym("X", m, m), ca.MX.sym("P", m, m)
        step = self.step_function(coefficients)
        t = ca.DM(np.arange(steps)).T * h
        Phi = step.map(steps)(t, h, ca.repmat(p, 1, steps))
        Phi = Phi[0] if isinstance(Phi, (list, tuple)) else Phi
        acc = ca.Function("acc", [Xs, Ps], [ca.mtimes(Ps, Xs)]).mapaccum(steps)
        return acc(ca.MX.eye(m), Phi)[:, -m:]


class GaussMonodromy(MonodromyBlock):
    """Gauss-Legendre steps with the integrator's ``stages`` (order ``2 stages``)."""

    steps_accuracy = 1e-9

    def step_function(self, coefficients):
        return gauss_step_function(coefficients, self.integrator.stages)


class RK4Monodromy(MonodromyBlock):
    """Classical RK4 steps (the paper's method, the reference)."""

    steps_accuracy = 1e-7

    def step_function(self, coefficients):
        return rk4_step_function(coefficients)


class AveragedMonodromy(MonodromyBlock):
    """The LTI model's ``X = Phi^steps``, ``Phi`` one Gauss-Legendre step of the averaged
    coefficients (module docstring)."""

    def graph(self, coefficients, p, f):
        steps, stages = self.steps, self.integrator.stages
        h = 1.0 / (f * steps)
        Mb, Db, Kb = averaged_matrices(coefficients, p, f)
        Phi = _gauss_step(h, [Mb] * stages, [Db] * stages, [Kb] * stages, stages)
        X, power, k = None, Phi, int(steps)          # Phi^steps by repeated squaring
        while k:
            if k & 1:
                X = power if X is None else ca.mtimes(power, X)
            k >>= 1
            if k:
                power = ca.mtimes(power, power)
        return X


#: Integrator family (class of :mod:`enginemount.monodromy.integrators`) -> the block of
#: its steps. Hill's method (harmonic balance) has no step matrix: no block.
BLOCKS = ((GaussLegendre, GaussMonodromy), (RK4, RK4Monodromy))


def block_type(integrator) -> type:
    """The :class:`MonodromyBlock` class of an integrator (a name of
    :data:`~enginemount.monodromy.integrators.INTEGRATORS` or an instance)."""
    integrator = integrator_for(integrator)
    for family, block in BLOCKS:
        if isinstance(integrator, family):
            return block
    raise ValueError(f"the NLP's monodromy has no step graph for the integrator "
                     f"{integrator.name!r} (only {', '.join(b.__name__ for _, b in BLOCKS)})")


def monodromy_block(integrator, steps: int, constant: bool = False) -> MonodromyBlock:
    """The block of ``integrator`` (name or instance) with ``steps`` steps per revolution;
    with ``constant`` the LTI model's (:class:`AveragedMonodromy`, Gauss-Legendre: the
    integrator's own if it is one, else ``gauss16``)."""
    integrator = integrator_for(integrator)
    kind = block_type(integrator)
    if constant:
        gauss = integrator if kind is GaussMonodromy else integrator_for(DEFAULT_METHOD)
        return AveragedMonodromy(gauss, steps)
    return kind(integrator, steps)


def monodromy_graph(coefficients: ca.Function, p: ca.MX, f: ca.MX, steps: int,
                    integrator="rk4", constant: bool = False) -> ca.MX:
    """``X(1 / f)`` (MX, 2n x 2n) at parameters ``p`` and speed ``f`` (symbols):
    :meth:`MonodromyBlock.graph` of :func:`monodromy_block`."""
    return monodromy_block(integrator, steps, constant).graph(coefficients, p, f)
