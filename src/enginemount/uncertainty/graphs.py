"""The differentiable graphs of the sensitivities, as CasADi Functions of the full
parameter vector ``p`` (its speed entry the operating speed), built once per run:

- :func:`monodromy_functions`: ``X(p)`` by the design NLP's Gauss-Legendre graph
  (:func:`~enginemount.design.monodromy_block.monodromy_graph`, order 16) and the adjoint
  ``(p, G) -> d <G, X> / dp``: one reverse sweep gives the derivative of any linear
  function of ``X`` (the derivative of a multiplier's modulus is one, see
  :mod:`~enginemount.uncertainty.derivatives`) with respect to every parameter;
- :func:`mean_matrices_function`: ``M_bar``, ``K_bar`` (the time-averaged system of
  :func:`~enginemount.design.averaged.averaged_matrices`) and their Jacobians;
- :func:`static_function`: every mount's static deflection per load case on the linear
  mounts (the optimiser's model of a static limit) and its Jacobian;
- :func:`force_function`: the RMS of the dynamic total force and moment over the period
  from the collocated periodic response (:func:`~enginemount.design.collocation.
  collocation_graph`, the objective's response) and their gradients.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.design.averaged import averaged_matrices
from enginemount.design.collocation import collocation_graph, ground_loads_function
from enginemount.design.monodromy_block import monodromy_graph
from enginemount.plant.mounts import CASADI, mount_element
from enginemount.response.static import STANDARD_GRAVITY

__all__ = ["monodromy_functions", "mean_matrices_function", "static_function",
           "force_function", "GAUSS_STAGES"]

#: Stages of the Gauss-Legendre graph: order 16, the Floquet engine's default method.
GAUSS_STAGES = 8


def _symbols(model):
    p = ca.MX.sym("p", len(model.parameters))
    return p, p[model.parameters.index("speed_hz")]


def monodromy_functions(model, steps: int) -> tuple[ca.Function, ca.Function]:
    """``(monodromy(p) -> X, adjoint(p, G) -> d<G, X>/dp)`` with ``steps``
    Gauss-Legendre steps per revolution."""
    p, f = _symbols(model)
    X = monodromy_graph(model.coefficients, p, f, int(steps), f"gauss{2 * GAUSS_STAGES}")
    G = ca.MX.sym("G", *X.shape)
    mono = ca.Function("monodromy", [p], [X])
    adjoint = ca.Function("monodromy_adjoint", [p, G], [ca.gradient(ca.dot(G, X), p)])
    return mono, adjoint


def mean_matrices_function(model) -> ca.Function:
    """``(p) -> (M_bar, K_bar, d vec M_bar / dp, d vec K_bar / dp)`` (column-major)."""
    p, f = _symbols(model)
    M, _, K = averaged_matrices(model.coefficients, p, f)
    return ca.Function("mean_matrices", [p], [M, K, ca.jacobian(ca.vec(M), p),
                                              ca.jacobian(ca.vec(K), p)])


def _load(model, case, p, M_bar):
    """The generalised load of a load case as a graph: the CasADi twin of
    :func:`~enginemount.response.static.static_load` (tested equal)."""
    Q = model.functions["F_static"](p) if case.gravity else ca.DM.zeros(6)
    Q = Q - ca.DM(np.r_[0, 0, 0, case.drive_torque_Nm, 0, 0])
    a = STANDARD_GRAVITY * np.asarray(case.acceleration_g, dtype=float)
    if np.any(a):
        Q = Q - ca.mtimes(M_bar, ca.DM(np.r_[a, 0.0, 0.0, 0.0]))
    return Q


def static_function(model, cases) -> ca.Function:
    """``(p) -> (d, dd/dp)`` with ``d`` the deflections (cases, mounts, 3) flattened in
    that order (m), on the linear mounts: ``K_mounts q = Q``, ``d_m = T(r_m) q``."""
    p, f = _symbols(model)
    M_bar, _, _ = averaged_matrices(model.coefficients, p, f)
    sym = model.parameters.symbols
    mounts = model.parameters.symbolic.mount_list()
    T = [ca.Function(f"T{k}", [sym], [mount_element(m).T(CASADI)])(p)
         for k, m in enumerate(mounts)]
    out = []
    for case in cases:
        q = ca.solve(model.functions["K_mounts"](p), _load(model, case, p, M_bar))
        out += [ca.mtimes(Tk, q) for Tk in T]
    d = ca.vertcat(*out)
    return ca.Function("static_deflection", [p], [d, ca.jacobian(d, p)])


def force_function(model, intervals: int, degree: int, revolutions: int = 1) -> ca.Function:
    """``(p) -> (F_rms, M_rms, dF_rms/dp, dM_rms/dp)``: the RMS over the period of the
    dynamic part (orders > 0) of the total force's magnitude (N) and moment's (N m),
    from the collocated response with viscous mounts."""
    p, f = _symbols(model)
    q, v, _, w = collocation_graph(model.coefficients, p, f, intervals, degree,
                                   revolutions=revolutions)
    n = q.shape[1]
    F, Mo, _ = ground_loads_function(model).map(n)(q, v, ca.repmat(p, 1, n))
    wr = ca.DM(w).T

    def rms(X):
        dyn = X - ca.repmat(ca.sum2(ca.repmat(wr, 3, 1) * X), 1, n)
        return ca.sqrt(ca.sum2(wr * ca.sum1(dyn ** 2)))

    fr, mr = rms(F), rms(Mo)
    return ca.Function("force_rms", [p], [fr, mr, ca.gradient(fr, p), ca.gradient(mr, p)])
