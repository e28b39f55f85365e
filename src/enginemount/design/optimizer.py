"""Mount design by Ipopt: least transmitted force, free of parametric instability.

The design variables are named model parameters (mount stiffness, damping, positions)
with bounds. For every operating speed of the grid the NLP contains, as CasADi graphs
of the design:

* the periodic forced response by collocation (:func:`~enginemount.sensitivity.
  symbolic_collocation`), hence the mount forces at the collocation nodes and, by
  Gauss quadrature, their mean squares over one period;
* the monodromy matrix by a fixed number of RK4 steps and the moduli of its eigenvalues
  (:class:`~enginemount.sensitivity.MultiplierModuli`), constrained to ``<= rho_max``.

Ipopt gets exact first derivatives by automatic differentiation (limited-memory
Hessian). Every optimum is then verified without the optimiser's discretisation: the
multipliers on a speed grid four times denser by the adaptive Floquet engine (its own
step count, accuracy 1e-9), and the response at each speed by shooting.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from enginemount.monodromy.driver import floquet
from enginemount.plant.mounts import mount_forces
from enginemount.design.symbolic import MultiplierModuli, symbolic_collocation, symbolic_monodromy

__all__ = ["DesignVariable", "DesignProblem", "OptimizationResult", "optimize_mounts",
           "objective_value", "design_functions"]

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


@dataclass(frozen=True)
class OptimizationResult:
    """Outcome of :func:`optimize_mounts`, with its independent verification."""

    success: bool
    message: str
    solver_status: str
    iterations: int
    wall_time_s: float
    names: tuple
    start: np.ndarray
    optimum: np.ndarray
    objective_initial: float
    objective_final: float
    history: tuple
    j_initial: np.ndarray          # per speed, at the start design (NLP discretisation)
    j_final: np.ndarray
    verification: dict = field(default_factory=dict)
    objective_evaluations: int = 0


def _ground_loads_function(model):
    """SX Function ``(q, v, p) -> (F_total (3), M_total (3), f_mounts (3 x n_m))``."""
    pv = model.parameters
    q = ca.SX.sym("q", 6)
    v = ca.SX.sym("v", 6)
    mounts = pv.symbolic.mount_list()
    f = [mount_forces(m, q, v) for m in mounts]
    F = sum(f[1:], f[0])
    Mo = sum((ca.cross(ca.vertcat(*m.position.as_list()), fm) for m, fm in zip(mounts, f,
                                                                              strict=True)),
             ca.SX.zeros(3))
    return ca.Function("ground_loads", [q, v, pv.symbols], [F, Mo, ca.horzcat(*f)])


def _objective_at(loads, q, v, p, weights, kind, L):
    n = q.shape[1]
    F, Mo, fm = loads.map(n)(q, v, ca.repmat(p, 1, n))
    w = ca.DM(weights).T
    if kind == "total_mean_square":
        return ca.sum2(w * ca.sum1(F**2)) + ca.sum2(w * ca.sum1(Mo**2)) / L**2
    ms = ca.sum2(ca.repmat(w, fm.shape[0], 1) * fm**2)      # (3, n_mounts) mean squares
    return ca.sum1(ca.sum2(ca.sqrt(ms + 1e-12)))


def objective_value(model, values, problem: DesignProblem, method: str = "collocation"):
    """The design objective at parameter values by the analysis path (used to verify the
    optimiser's value with the second periodic method, shooting)."""
    from enginemount.response.forced import _response

    total = 0.0
    for f, wf in zip(problem.speeds_hz, _weights(problem), strict=True):
        v = values.copy()
        v[model.parameters.index("speed_hz")] = f
        fr = _response(model, model.system(v), v, f, method, {}, 12).forces
        if problem.objective == "total_mean_square":
            total += wf * (np.mean((fr.total_force**2).sum(0))
                           + np.mean((fr.total_moment**2).sum(0)) / problem.moment_length**2)
        else:
            total += wf * float(np.sqrt(np.mean(fr.mount_force**2, axis=-1)).sum())
    return float(total)


def _weights(problem):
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
    for f, wf, ns in zip(problem.speeds_hz, _weights(problem), steps, strict=True):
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
        from enginemount.design.symbolic import GeneralizedEigenvalues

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


def optimize_mounts(model, problem: DesignProblem, verify: bool = True) -> OptimizationResult:
    """Solve the mount design problem with Ipopt and verify the optimum."""
    nlp = _build(model, problem)
    start, scale = nlp.start, nlp.scale
    fobj = ca.Function("objective", [nlp.x], [nlp.objective])
    f0 = float(fobj(start / scale))
    if not np.isfinite(f0) or f0 <= 0:
        f0 = 1.0
    extra = [] if nlp.natural is None else [nlp.natural]
    G = ca.vertcat(*nlp.moduli, *nlp.static, *extra)
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": problem.max_iter,
            "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6}
    solver = ca.nlpsol("mounts", "ipopt", {"x": nlp.x, "f": nlp.objective / f0, "g": G}, opts)
    ng_mod = sum(int(gi.shape[0]) for gi in nlp.moduli)
    dmax = problem.max_static_deflection or 0.0
    lbg = np.r_[np.zeros(ng_mod), -np.full(3 * len(nlp.static), dmax)]
    ubg = np.r_[np.full(ng_mod, problem.rho_max), np.full(3 * len(nlp.static), dmax)]
    if nlp.natural is not None:
        lo, hi = problem.natural_frequency_bounds_hz
        n_nat = int(nlp.natural.shape[0])
        lbg = np.r_[lbg, np.full(n_nat, 0.0 if lo is None else (2 * np.pi * lo) ** 2)]
        ubg = np.r_[ubg, np.full(n_nat, np.inf if hi is None else (2 * np.pi * hi) ** 2)]
    jfun = ca.Function("j", [nlp.x], [ca.vertcat(*[m[0] for m in nlp.moduli])])
    j0 = np.array(jfun(start / scale)).ravel()
    t0 = time.perf_counter()
    sol = solver(x0=start / scale, lbx=nlp.lower / scale, ubx=nlp.upper / scale, lbg=lbg,
                 ubg=ubg)
    wall = time.perf_counter() - t0
    stats = solver.stats()
    # Ipopt may end a hair outside a bound (bound relaxation): clip to the box.
    xopt = np.clip(np.array(sol["x"]).ravel() * scale, nlp.lower, nlp.upper)
    fopt = float(sol["f"]) * f0
    j1 = np.array(jfun(xopt / scale)).ravel()
    history = tuple(float(v) * f0 for v in stats.get("iterations", {}).get("obj", []))
    status = str(stats.get("return_status", "unknown"))
    ok = bool(stats.get("success", False))
    del solver
    result = OptimizationResult(ok, "Ipopt: " + status, status, int(stats.get("iter_count", 0)),
                                wall, nlp.names, start, xopt, f0, fopt, history, j0, j1, {},
                                int(stats.get("n_call_nlp_f", 0)))
    if verify:
        result = _verify(model, problem, result, nlp.idx)
    return result


def _T_fun(pv, k):
    from enginemount.plant.mounts import displacement_map

    m = pv.symbolic.mount_list()[k]
    return ca.Function(f"T{k}", [pv.symbols], [displacement_map(m.position)])


def _verify(model, problem, result, idx) -> OptimizationResult:
    """Independent check of the optimum (see module docstring)."""
    from dataclasses import replace

    pv = model.parameters
    values = pv.values.copy()
    values[idx] = result.optimum
    sp = np.asarray(problem.speeds_hz, dtype=float)
    dense = (np.linspace(sp.min(), sp.max(), 4 * (sp.size - 1) + 1) if sp.size > 1 else sp)
    j, err = [], []
    for f in dense:
        v = values.copy()
        v[pv.index("speed_hz")] = f
        r = floquet(model.system(v), accuracy=1e-9)
        j.append(r.instability_factor)
        err.append(r.error_estimate)
    j, err = np.array(j), np.array(err)
    stable_ok = bool(np.all(j <= problem.rho_max + err + 1e-9))
    obj_shoot = objective_value(model, values, problem, method="shooting")
    natural = None
    if problem.natural_frequency_bounds_hz is not None:
        import scipy.linalg as sl

        v = values.copy()
        v[pv.index("speed_hz")] = min(problem.speeds_hz)
        s = model.system(v)
        c = s.evaluate(np.arange(256) * (s.period / 256))
        lam = sl.eigh(c.K.mean(0), c.M.mean(0), eigvals_only=True)
        natural = np.sqrt(np.maximum(lam, 0)) / (2 * np.pi)
        lo, hi = problem.natural_frequency_bounds_hz
        tol = 1e-6
        nat_ok = bool((lo is None or natural.min() >= lo * (1 - tol))
                      and (hi is None or natural.max() <= hi * (1 + tol)))
        if not nat_ok:
            stable_ok = False
    rel = abs(obj_shoot - result.objective_final) / max(abs(obj_shoot), 1e-300)
    ver = {"speeds_hz": dense, "instability_factor": j, "error_estimate": err,
           "max_instability_factor": float(j.max()), "rho_max_satisfied": stable_ok,
           "natural_frequencies_hz": natural,
           "objective_by_shooting": obj_shoot, "objective_relative_difference": rel}
    success = result.success and stable_ok
    message = result.message
    if not stable_ok and j.max() <= problem.rho_max + err.max() + 1e-9:
        message += (f"; verification FAILED: natural frequencies "
                    f"{np.round(natural, 4).tolist()} Hz outside the bounds")
    elif not stable_ok:
        k = int(np.argmax(j - problem.rho_max))
        message += (f"; verification FAILED: max |multiplier| = {j[k]:.6f} > rho_max = "
                    f"{problem.rho_max} at {dense[k]:.4f} Hz on the 4x denser grid")
    else:
        message += (f"; verified: max |multiplier| = {j.max():.6f} <= {problem.rho_max} on "
                    f"{dense.size} speeds, objective by shooting within {rel:.1e}")
    return replace(result, success=success, message=message, verification=ver)
