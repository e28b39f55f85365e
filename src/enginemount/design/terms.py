"""The NLP's terms as CasADi Functions of the scaled design ``x``, built once.

* ``speed_terms(x, f) -> (objective_f, stability_f)``: at speed ``f`` (Hz, a symbol:
  the same Function serves every speed), the objective's contribution (the collocated
  periodic response, its mount forces and their mean squares) and the stability
  aggregate ``(KS(log|b|) - log rho_max) / |log rho_max|`` (<= 0 when stable, see
  :mod:`enginemount.design.blocks`);
* ``speed_terms_reverse``: the values and their two gradients, each by one reverse
  (adjoint) sweep through its own subgraph, whose cost does not grow with the number of
  design variables;
* ``static_terms(x) -> g``: the speed-independent constraints (static deflections per
  load case, mount and axis; stiffness ratios; natural frequencies of the time-averaged
  system; identified-mode frequencies and energy fractions), with a dense Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from enginemount.design.blocks import (
    StabilityAggregate,
    averaged_matrices,
    collocation_graph,
    monodromy_graph,
)
from enginemount.design.hill import harmonic_objective
from enginemount.design.modal import ModeCallback
from enginemount.design.problem import DesignProblem, StaticLimit
from enginemount.design.symbolic import GeneralizedEigenvalues
from enginemount.design.windows import WindowCallback
from enginemount.plant.mounts import CASADI, mount_element
from enginemount.response.static import STANDARD_GRAVITY, LoadCase

__all__ = ["DesignMap", "design_map", "ground_loads_function", "speed_functions",
           "static_functions", "StaticBounds"]


@dataclass(frozen=True)
class DesignMap:
    """The scaled design ``x`` and the parameters ``p(x) = base + E d(x)``.

    A variable with a positive lower bound (stiffness, damping: quantities that span
    decades) is scaled logarithmically, ``d = ref exp(x)`` with ``ref`` the geometric
    mean of its bounds; any other (a position) linearly, ``d = scale x``. Ipopt then sees
    steps of the same relative size for a stiffness of 1e5 N/m and a damping of 1 N s/m.
    """

    names: tuple
    base: np.ndarray
    E: np.ndarray
    scale: np.ndarray
    log: np.ndarray          # bool per variable
    start: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    i_speed: int

    def values(self, d: np.ndarray) -> np.ndarray:
        """Parameter values at the physical design ``d``."""
        return self.base + self.E @ np.asarray(d, dtype=float)

    def to_x(self, d) -> np.ndarray:
        d = np.asarray(d, dtype=float)
        return np.where(self.log, np.log(np.where(self.log, d, 1.0) / self.scale),
                        d / self.scale)

    def to_d(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.where(self.log, self.scale * np.exp(np.where(self.log, x, 0.0)),
                        self.scale * x)

    def dd_dx(self, x) -> np.ndarray:
        """``d d / d x`` per variable at ``x``."""
        return np.where(self.log, self.to_d(x), self.scale)

    def symbolic(self, x: ca.MX, f: ca.MX | None = None) -> ca.MX:
        lg = ca.DM(self.log.astype(float))
        d = ca.DM(self.scale) * (lg * ca.exp(lg * x) + (1 - lg) * x)
        p = ca.DM(self.base) + ca.mtimes(ca.DM(self.E), d)
        if f is None:
            return p
        return ca.vertcat(p[:self.i_speed], f, p[self.i_speed + 1:])


def design_map(model, problem: DesignProblem) -> DesignMap:
    pv = model.parameters
    n = len(problem.design)
    E = np.zeros((pv.values.size, n))
    for j, d in enumerate(problem.design):
        for name, w in zip(d.parameters, d.weights, strict=True):
            E[pv.index(name), j] = w
    base = pv.values.copy()
    base[np.any(E != 0, axis=1)] = 0.0
    start = np.array([d.start for d in problem.design], dtype=float)
    lower = np.array([d.lower for d in problem.design], dtype=float)
    upper = np.array([d.upper for d in problem.design], dtype=float)
    log = lower > 0
    linear = np.where(np.abs(start) > 0, np.abs(start), np.maximum(np.abs(upper), 1.0))
    scale = np.where(log, np.sqrt(np.where(log, lower * upper, 1.0)), linear)
    return DesignMap(tuple(d.label for d in problem.design), base, E, scale, log, start,
                     lower, upper, pv.index("speed_hz"))


def ground_loads_function(model) -> ca.Function:
    """SX Function ``(q, v, p) -> (F_total (3), M_total (3), f_mounts (3 x n_m))``."""
    pv = model.parameters
    q, v = ca.SX.sym("q", 6), ca.SX.sym("v", 6)
    mounts = [mount_element(m) for m in pv.symbolic.mount_list()]
    f = [m.force(q, v) for m in mounts]
    F = sum(f[1:], f[0])
    Mo = sum((m.moment(fm) for m, fm in zip(mounts, f, strict=True)), ca.SX.zeros(3))
    return ca.Function("ground_loads", [q, v, pv.symbols], [F, Mo, ca.horzcat(*f)])


def _objective(problem, loads, q, v, p, frac, w):
    n = q.shape[1]
    F, Mo, fm = loads.map(n)(q, v, ca.repmat(p, 1, n))
    wr = ca.DM(w).T
    wr3 = ca.repmat(wr, 3, 1)
    L = problem.moment_length

    def part(X):
        # the dynamic part (orders > 0): X minus its mean over the period, unless the
        # objective includes the static part (order 0)
        return X if problem.include_static else X - ca.repmat(ca.sum2(wr3 * X), 1, n)

    if problem.objective == "total_mean_square":
        return ca.sum2(wr * ca.sum1(part(F)**2)) + ca.sum2(wr * ca.sum1(part(Mo)**2)) / L**2
    if problem.objective == "mount_rms_sum":
        # fm is 3 x (n_mounts * n), node-major (the map's outputs side by side): the
        # columns of mount k are k, k + n_mounts, ...
        n_m = fm.shape[1] // n
        return sum(ca.sum1(ca.sqrt(ca.sum2(wr3 * part(fm[:, k::n_m]) ** 2) + 1e-12))
                   for k in range(n_m))
    total = 0
    R = problem.revolutions        # order k: c_k = mean(x e^{-2 pi i k R tau}), ms = 2 |c_k|^2
    for k in (0, *problem.orders) if problem.include_static else problem.orders:
        c = ca.DM(w * np.cos(2 * np.pi * k * R * frac)).T
        s = ca.DM(w * np.sin(2 * np.pi * k * R * frac)).T
        for X, scale in ((F, 1.0), (Mo, 1.0 / L**2)):
            re, im = ca.sum2(ca.repmat(c, 3, 1) * X), ca.sum2(ca.repmat(s, 3, 1) * X)
            # order 0 (the mean, static part) has the mean square c_0^2
            total = total + (2 if k else 1) * scale * ca.sum1(re**2 + im**2)
    return total


def default_steps(model, dmap: DesignMap, problem: DesignProblem, speeds) -> tuple:
    """Steps per revolution inside the NLP: 1.5 times (rounded up) what the adaptive
    Floquet engine needs at the start design, accuracy 1e-9, at the fastest-needing
    speed (Gauss-Legendre of order 16 or RK4)."""
    from enginemount.monodromy.driver import floquet

    method = "gauss16" if problem.integrator == "gauss" else "rk4"
    accuracy = 1e-9 if problem.integrator == "gauss" else 1e-7
    need = 1
    for f in speeds:
        v = dmap.values(dmap.start)
        v[dmap.i_speed] = f
        need = max(need, floquet(model.system(v), accuracy=accuracy, method=method).steps)
    return int(np.ceil(1.5 * need))


def speed_functions(model, dmap: DesignMap, problem: DesignProblem, steps: int,
                    sharpness: float, constant: bool = False, harmonics: int | None = None):
    """``(speed_terms, speed_terms_reverse, monodromy, callbacks)`` (module docstring;
    ``monodromy(x, f)`` is the NLP's ``X(T)``); ``constant``: of the LTI model (the
    coefficients averaged over a revolution, :func:`~enginemount.design.blocks.
    averaged_matrices`). The objective's response is the collocation of
    :func:`~enginemount.design.blocks.collocation_graph`, or with ``harmonics`` the
    harmonic balance of :func:`~enginemount.design.hill.hill_graph` with that many
    harmonics (hysteretic mounts: the response's model); the stability aggregate is of
    the time-domain model either way (the stand-in dashpots)."""
    x = ca.MX.sym("x", len(dmap.names))
    f = ca.MX.sym("f")
    p = dmap.symbolic(x, f)
    if harmonics is not None:
        obj = harmonic_objective(problem, model, p, f, harmonics, constant)
    else:
        q, v, frac, w = collocation_graph(model.coefficients, p, f, problem.intervals,
                                          problem.degree, constant=constant,
                                          revolutions=problem.revolutions)
        obj = _objective(problem, ground_loads_function(model), q, v, p, frac, w)
    n2 = 2 * len(model.dof_names)
    agg = StabilityAggregate("stability", n2, sharpness)
    X = monodromy_graph(model.coefficients, p, f, steps, problem.integrator, 8,
                        constant=constant)
    margin = abs(np.log(problem.rho_max))
    stab = (agg(ca.vec(X)) - np.log(problem.rho_max)) / margin
    terms = ca.Function("speed_terms", [x, f], [obj, stab], ["x", "f"], ["obj", "stab"])
    # one reverse (adjoint) sweep per scalar, each through its own subgraph only: the
    # objective's through the collocation solve, the aggregate's through the monodromy
    both = ca.Function("speed_terms_reverse", [x, f],
                       [obj, stab, ca.gradient(obj, x), ca.gradient(stab, x)])
    mono = ca.Function("monodromy", [x, f], [X])
    return terms, both, mono, (agg,)


@dataclass(frozen=True)
class StaticBounds:
    """Bounds of the speed-independent constraints, each row divided by ``scale`` (its
    largest finite bound): ``g_physical = g * scale``."""

    lower: np.ndarray
    upper: np.ndarray
    labels: tuple
    scale: np.ndarray


def static_functions(model, dmap: DesignMap, problem: DesignProblem):
    """``(static_terms or None, StaticBounds, callbacks)`` (module docstring)."""
    pv = model.parameters
    x = ca.MX.sym("x", len(dmap.names))
    f_low = float(min(problem.speeds_hz))
    p = dmap.symbolic(x, ca.DM(f_low))
    g, lo, hi, labels, keep = [], [], [], [], []
    limits = list(problem.static_limits)
    if problem.max_static_deflection is not None:
        dm = problem.max_static_deflection
        limits.insert(0, StaticLimit(LoadCase("gravity"), (dm, dm, dm)))
    mounts = pv.symbolic.mount_list()
    need_mean = bool(limits) or problem.natural_frequency_bounds_hz or problem.mode_windows
    Mbar = Kbar = None
    if need_mean:
        Mbar, _, Kbar = averaged_matrices(model.coefficients, p, f_low)
    for lim in limits:
        case = lim.case
        Q = model.functions["F_static"](p) if case.gravity else ca.DM.zeros(6)
        Q = Q - ca.DM(np.r_[0, 0, 0, case.drive_torque_Nm, 0, 0])
        a = STANDARD_GRAVITY * np.asarray(case.acceleration_g, dtype=float)
        if np.any(a):
            Q = Q - ca.mtimes(Mbar, ca.DM(np.r_[a, 0.0, 0.0, 0.0]))
        qs = ca.solve(model.functions["K_mounts"](p), Q)
        chosen = range(len(mounts)) if lim.mounts is None else lim.mounts
        for k in chosen:
            T = ca.Function(f"T{k}", [pv.symbols], [mount_element(mounts[k]).T(CASADI)])
            d = ca.mtimes(T(p), qs)
            for ax, dmax in enumerate(lim.max_m):
                if dmax is None:
                    continue
                g.append(d[ax])
                lo.append(-dmax)
                hi.append(dmax)
                labels.append(f"static {case.name}: mount {k + 1} {'xyz'[ax]} (m)")
    for r in problem.ratios:
        num = p[pv.index(r.numerator)]
        den = p[pv.index(r.denominator)]
        g.append(num / den)
        lo.append(-np.inf if r.lower is None else r.lower)
        hi.append(np.inf if r.upper is None else r.upper)
        labels.append(f"ratio {r.numerator} / {r.denominator}")
    if problem.natural_frequency_bounds_hz is not None:
        n = len(model.dof_names)
        geig = GeneralizedEigenvalues("natural", n)
        keep.append(geig)
        lam = geig(ca.vec(Kbar), ca.vec(Mbar))
        lo_hz, hi_hz = problem.natural_frequency_bounds_hz
        for i in range(n):
            g.append(lam[i])
            lo.append(0.0 if lo_hz is None else (2 * np.pi * lo_hz) ** 2)
            hi.append(np.inf if hi_hz is None else (2 * np.pi * hi_hz) ** 2)
            labels.append(f"natural frequency {i + 1} (rad^2/s^2)")
    framed = [w for w in problem.mode_windows if w.framed]
    if problem.mode_windows:
        n = len(model.dof_names)
        cb = ModeCallback("modes", n, [w.dof for w in problem.mode_windows])
        keep.append(cb)
        lam, e = cb(ca.vec(Kbar), ca.vec(Mbar))
        for i, w in enumerate(problem.mode_windows):
            if w.framed and not problem.window_candidates:
                low, high = w.eigenvalue_bounds
                g.append(lam[i])
                lo.append(low)
                hi.append(high)
                labels.append(f"{w.mode} mode frequency (rad^2/s^2)")
            if w.min_fraction is not None:
                g.append(e[i])
                lo.append(w.min_fraction)
                hi.append(1.0 + 1e-12)
                labels.append(f"{w.mode} mode energy fraction")
    if framed and problem.window_candidates:
        # every mode that could be the window's, one row each (design/windows.py)
        n = len(model.dof_names)
        cb = WindowCallback("mode_candidates", n, [w.dof for w in framed])
        keep.append(cb)
        lam, H = cb(ca.vec(Kbar), ca.vec(Mbar))
        for r, w in enumerate(framed):
            low, high = w.eigenvalue_bounds
            inside = 2 * low if w.max_hz is None else 0.5 * (low + high)
            for i in range(n):
                g.append(H[r, i] * lam[i] + (1 - H[r, i]) * inside)
                lo.append(low)
                hi.append(high)
                labels.append(f"{w.mode} mode frequency (rad^2/s^2), mode {i + 1} if a "
                              "candidate")
    lo, hi = np.array(lo, float), np.array(hi, float)
    # each row scaled by its largest finite bound, so that Ipopt sees O(1) constraints
    # (deflections of millimetres and frequencies in rad^2/s^2 alike)
    both = np.where(np.isfinite(np.c_[lo, hi]), np.abs(np.c_[lo, hi]), 0.0)
    row_scale = np.where(both.max(axis=1, initial=0.0) > 0, both.max(axis=1, initial=0.0),
                         1.0) if lo.size else np.ones(0)
    bounds = StaticBounds(lo / row_scale, hi / row_scale, tuple(labels), row_scale)
    if not g:
        return None, bounds, tuple(keep)
    G = ca.vertcat(*g) / ca.DM(row_scale)
    fun = ca.Function("static_terms", [x], [G, ca.jacobian(G, x)])
    return fun, bounds, tuple(keep)
