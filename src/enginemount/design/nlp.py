"""The mount design problem and its NLP as CasADi MX graphs of the scaled design.

For every operating speed of the grid the NLP contains, as graphs of the design:

* the periodic forced response by collocation
  (:func:`~enginemount.design.symbolic.symbolic_collocation`), hence the mount forces
  (:meth:`~enginemount.plant.mounts.MountElement.force` on symbols) at the collocation
  nodes and, by Gauss quadrature, their mean squares over one period;
* the monodromy matrix by a fixed number of RK4 steps and the moduli of its eigenvalues
  (:class:`~enginemount.design.symbolic.MultiplierModuli`), constrained to ``<= rho_max``;
* optionally the static mount deflections and the natural frequencies of the
  time-averaged system.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from enginemount.design.symbolic import (
    GeneralizedEigenvalues,
    MultiplierModuli,
    symbolic_collocation,
    symbolic_monodromy,
)
from enginemount.monodromy.driver import floquet
from enginemount.plant.mounts import CASADI, mount_element

__all__ = ["OBJECTIVES", "DesignVariable", "DesignProblem", "design_functions", "speed_weights"]

OBJECTIVES = ("total_mean_square", "mount_rms_sum")


@dataclass(frozen=True)
class DesignVariable:
    """A model parameter the optimiser may change, within ``[lower, upper]``."""

    parameter: str
    lower: float
    upper: float
    start: float


@dataclass(frozen=True)
class DesignProblem:
    """What to optimise.

    Attributes
    ----------
    design : tuple of DesignVariable
    speeds_hz : tuple of float
    weights : tuple of float
        Weight of each speed in the objective (default: equal, summing to 1).
    objective : {"total_mean_square", "mount_rms_sum"}
        ``mean |F_total|^2 + mean |M_total|^2 / L^2`` (N^2) or the sum over mounts and axes
        of the force RMS (N).
    moment_length : float
        ``L`` (m) weighting the moment against the force.
    rho_max : float
        Bound on every multiplier modulus at every speed.
    max_static_deflection : float or None
        Bound on every mount's static deflection under gravity, m.
    natural_frequency_bounds_hz : (float or None, float or None) or None
        Bounds on every undamped natural frequency of the time-averaged system (mean M
        and K over a revolution at the lowest grid speed), Hz.
    intervals, degree : int
        Collocation mesh inside the NLP.
    steps : tuple of int or None
        RK4 steps per speed inside the NLP (default: the adaptive Floquet engine's count at
        the start design for accuracy 1e-7, times 1.5).
    max_iter : int
    """

    design: tuple
    speeds_hz: tuple
    weights: tuple | None = None
    objective: str = "total_mean_square"
    moment_length: float = 1.0
    rho_max: float = 0.999
    max_static_deflection: float | None = None
    natural_frequency_bounds_hz: tuple | None = None   # (min or None, max or None)
    intervals: int = 24
    degree: int = 4
    steps: tuple | None = None
    max_iter: int = 100


def _ground_loads_function(model):
    """SX Function ``(q, v, p) -> (F_total (3), M_total (3), f_mounts (3 x n_m))``."""
    pv = model.parameters
    q = ca.SX.sym("q", 6)
    v = ca.SX.sym("v", 6)
    mounts = [mount_element(m) for m in pv.symbolic.mount_list()]
    f = [m.force(q, v) for m in mounts]
    F = sum(f[1:], f[0])
    Mo = sum((m.moment(fm) for m, fm in zip(mounts, f, strict=True)), ca.SX.zeros(3))
    return ca.Function("ground_loads", [q, v, pv.symbols], [F, Mo, ca.horzcat(*f)])


def _objective_at(loads, q, v, p, weights, kind, L):
    n = q.shape[1]
    F, Mo, fm = loads.map(n)(q, v, ca.repmat(p, 1, n))
    w = ca.DM(weights).T
    if kind == "total_mean_square":
        return ca.sum2(w * ca.sum1(F**2)) + ca.sum2(w * ca.sum1(Mo**2)) / L**2
    ms = ca.sum2(ca.repmat(w, fm.shape[0], 1) * fm**2)      # (3, n_mounts) mean squares
    return ca.sum1(ca.sum2(ca.sqrt(ms + 1e-12)))


def speed_weights(problem: DesignProblem) -> np.ndarray:
    """Weight of each grid speed in the objective (default: equal, summing to 1)."""
    if problem.weights is None:
        return np.full(len(problem.speeds_hz), 1.0 / len(problem.speeds_hz))
    return np.asarray(problem.weights, dtype=float)


@dataclass(frozen=True)
class _NLP:
    names: tuple
    idx: list
    start: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    scale: np.ndarray
    x: ca.MX
    objective: ca.MX
    moduli: list
    static: list
    natural: object       # MX eigenvalues (rad^2/s^2) or None
    steps: tuple
    callback: object      # the Callback instances must outlive the graph


def _build(model, problem: DesignProblem) -> _NLP:
    pv = model.parameters
    names = tuple(d.parameter for d in problem.design)
    idx = [pv.index(n) for n in names]
    start = np.array([d.start for d in problem.design], dtype=float)
    lower = np.array([d.lower for d in problem.design], dtype=float)
    upper = np.array([d.upper for d in problem.design], dtype=float)
    scale = np.where(np.abs(start) > 0, np.abs(start), np.maximum(np.abs(upper), 1.0))
    p0 = pv.values.copy()
    p0[idx] = start
    i_speed = pv.index("speed_hz")
    n2 = 2 * len(model.dof_names)
    steps = problem.steps
    if steps is None:
        steps = []
        for f in problem.speeds_hz:
            v = p0.copy()
            v[i_speed] = f
            steps.append(int(1.5 * floquet(model.system(v), accuracy=1e-7,
                                           method="rk4").steps))
    steps = tuple(int(s) for s in steps)
    x = ca.MX.sym("x", len(names))
    E = np.zeros((pv.values.size, len(names)))
    E[idx, np.arange(len(names))] = 1.0
    base = p0.copy()
    base[idx] = 0.0
    p = ca.DM(base) + ca.mtimes(ca.DM(E), x * ca.DM(scale))
    loads = _ground_loads_function(model)
    moduli = MultiplierModuli("moduli", n2)
    obj, g = 0, []
    for f, wf, ns in zip(problem.speeds_hz, speed_weights(problem), steps, strict=True):
        e = np.zeros(pv.values.size)
        e[i_speed] = 1.0
        pf = p + ca.DM(e) * (f - base[i_speed])
        q, v, _, wq = symbolic_collocation(model.coefficients, pf, 1.0 / f, problem.intervals,
                                           problem.degree)
        obj = obj + wf * _objective_at(loads, q, v, pf, wq, problem.objective,
                                       problem.moment_length)
        g.append(moduli(ca.vec(symbolic_monodromy(model.coefficients, pf, 1.0 / f, ns))))
    static = []
    if problem.max_static_deflection is not None:
        qs = ca.solve(model.functions["K_mounts"](p), model.functions["F_static"](p))
        for k in range(len(pv.symbolic.mount_list())):
            static.append(ca.mtimes(_T_fun(pv, k)(p), qs))
    natural, geig = None, None
    if problem.natural_frequency_bounds_hz is not None:
        f_low = min(problem.speeds_hz)
        ts = np.arange(24) / (24 * f_low)
        e = np.zeros(pv.values.size)
        e[i_speed] = 1.0
        pf = p + ca.DM(e) * (f_low - base[i_speed])
        Mv, _, Kv, _ = model.coefficients.map(24)(ca.DM(ts).T, ca.repmat(pf, 1, 24))
        n = len(model.dof_names)
        Mbar = sum(Mv[:, k * n:(k + 1) * n] for k in range(24)) / 24
        Kbar = sum(Kv[:, k * n:(k + 1) * n] for k in range(24)) / 24
        geig = GeneralizedEigenvalues("natural", n)
        natural = geig(ca.vec(Kbar), ca.vec(Mbar))
    return _NLP(names, idx, start, lower, upper, scale, x, obj, g, static, natural, steps,
                (moduli, geig))


def design_functions(model, problem: DesignProblem):
    """CasADi Functions of the physical design values: ``objective(d)``,
    ``constraints(d)`` (all multiplier moduli at every speed, then the static mount
    deflections) and their gradients/Jacobian, as the optimiser sees them."""
    nlp = _build(model, problem)
    d = ca.MX.sym("d", len(nlp.names))
    subs = lambda e: ca.substitute(e, nlp.x, d / ca.DM(nlp.scale))  # noqa: E731
    f = subs(nlp.objective)
    extra = [] if nlp.natural is None else [nlp.natural]
    g = subs(ca.vertcat(*nlp.moduli, *nlp.static, *extra))
    funcs = (ca.Function("objective", [d], [f]), ca.Function("constraints", [d], [g]),
             ca.Function("objective_gradient", [d], [ca.gradient(f, d)]),
             ca.Function("constraints_jacobian", [d], [ca.jacobian(g, d)]))
    return funcs + (nlp,)   # nlp last: keep it referenced while using the Functions



def _T_fun(pv, k):
    m = mount_element(pv.symbolic.mount_list()[k])
    return ca.Function(f"T{k}", [pv.symbols], [m.T(CASADI)])


