"""The NLP's terms as CasADi Functions of the scaled design ``x``, built once from its
blocks and constraint families.

* ``speed_terms(x, f) -> (objective_f, rows_f...)``: at speed ``f`` (Hz, a symbol: the
  same Function serves every speed), the objective's contribution (the response block:
  :class:`~enginemount.design.collocation.Collocation` or
  :class:`~enginemount.design.hill.HarmonicBalance`) and the rows of the per-speed
  families (:func:`~enginemount.design.constraints.speed_families`: the stability
  aggregate of the monodromy block, :mod:`enginemount.design.monodromy_block`);
* ``speed_terms_reverse``: the values and their gradients, each by one reverse
  (adjoint) sweep through its own subgraph, whose cost does not grow with the number of
  design variables;
* ``static_terms(x) -> g``: the rows of the speed-independent families
  (:func:`~enginemount.design.constraints.static_families`: static deflections per
  load case, mount and axis; ratios; natural frequencies of the time-averaged system;
  identified-mode frequencies and energy fractions), with a dense Jacobian.

Besides, :class:`DesignMap`: the scaled design and the parameters it sets.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from enginemount.design.collocation import Collocation
from enginemount.design.constraints import (
    Rows,
    SpeedPoint,
    StaticPoint,
    speed_families,
    static_families,
)
from enginemount.design.hill import HarmonicBalance
from enginemount.design.monodromy_block import block_type, monodromy_block
from enginemount.design.problem import NLP_INTEGRATORS, DesignProblem
from enginemount.monodromy.driver import floquet

__all__ = ["DesignMap", "design_map", "default_steps", "speed_functions", "SpeedTerms",
           "static_functions", "StaticBounds", "StaticTerms", "response_block"]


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


def default_steps(model, dmap: DesignMap, problem: DesignProblem, speeds) -> int:
    """Steps per revolution inside the NLP: 1.5 times (rounded up) what the adaptive
    Floquet engine needs at the start design, with the NLP's integrator
    (:data:`~enginemount.design.problem.NLP_INTEGRATORS`) at its block's accuracy
    (:attr:`~enginemount.design.monodromy_block.MonodromyBlock.steps_accuracy`), at the
    fastest-needing speed."""
    method = NLP_INTEGRATORS[problem.integrator]
    accuracy = block_type(method).steps_accuracy
    need = 1
    for f in speeds:
        v = dmap.values(dmap.start)
        v[dmap.i_speed] = f
        need = max(need, floquet(model.system(v), accuracy=accuracy, method=method).steps)
    return int(np.ceil(1.5 * need))


def response_block(problem: DesignProblem, harmonics: int | None):
    """The objective's response: harmonic balance with ``harmonics`` (hysteretic mounts),
    else collocation on the problem's mesh."""
    if harmonics is not None:
        return HarmonicBalance(harmonics)
    return Collocation(problem.intervals, problem.degree, problem.revolutions)


@dataclass(frozen=True)
class SpeedTerms:
    """The per-speed Functions (module docstring): ``terms(x, f) -> (obj, rows...)``,
    ``reverse(x, f) -> (obj, rows..., d obj / dx, d rows / dx...)``, ``monodromy(x, f) ->
    X``; ``lower``, ``upper`` the bounds of the rows at one speed; ``families`` the
    :class:`~enginemount.design.constraints.SpeedFamily` objects; ``callbacks`` the
    CasADi Callbacks inside (they must outlive the Functions)."""

    terms: ca.Function
    reverse: ca.Function
    monodromy: ca.Function
    lower: np.ndarray
    upper: np.ndarray
    families: tuple
    callbacks: tuple

    @property
    def rows(self) -> int:
        """Rows per speed."""
        return int(self.lower.size)


def speed_functions(model, dmap: DesignMap, problem: DesignProblem, steps: int,
                    sharpness: float, constant: bool = False,
                    harmonics: int | None = None) -> SpeedTerms:
    """The :class:`SpeedTerms` (module docstring); ``constant``: of the LTI model (the
    coefficients averaged over a revolution). The objective's response is
    :func:`response_block`'s (with ``harmonics`` the harmonic balance of hysteretic
    mounts, the response's model); the stability aggregate is of the time-domain model
    either way (the stand-in dashpots)."""
    x = ca.MX.sym("x", len(dmap.names))
    f = ca.MX.sym("f")
    p = dmap.symbolic(x, f)
    obj = response_block(problem, harmonics).objective(problem, model, p, f, constant)
    block = monodromy_block(NLP_INTEGRATORS[problem.integrator], steps, constant)
    X = block.graph(model.coefficients, p, f)
    at = SpeedPoint(model, problem, p, f, X)
    families = speed_families(problem, sharpness)
    keep, rows, names = [], [], []
    for fam in families:
        rows += fam.rows(at, keep)
        names += list(fam.names)
    terms = ca.Function("speed_terms", [x, f], [obj, *rows], ["x", "f"], ["obj", *names])
    # one reverse (adjoint) sweep per scalar, each through its own subgraph only: the
    # objective's through the response, each row's through its own (the aggregate's
    # through the monodromy)
    both = ca.Function("speed_terms_reverse", [x, f],
                       [obj, *rows, ca.gradient(obj, x), *(ca.gradient(g, x) for g in rows)])
    mono = ca.Function("monodromy", [x, f], [X])
    lower = np.array([v for fam in families for v in fam.lower], dtype=float)
    upper = np.array([v for fam in families for v in fam.upper], dtype=float)
    return SpeedTerms(terms, both, mono, lower, upper, families, tuple(keep))


@dataclass(frozen=True)
class StaticBounds:
    """Bounds of the speed-independent constraints, each row divided by ``scale`` (its
    largest finite bound): ``g_physical = g * scale``."""

    lower: np.ndarray
    upper: np.ndarray
    labels: tuple
    scale: np.ndarray


@dataclass(frozen=True)
class StaticTerms:
    """``function(x) -> (g, dg/dx)`` of the speed-independent rows, scaled (None without
    rows), their :class:`StaticBounds`, and the CasADi Callbacks inside."""

    function: ca.Function | None
    bounds: StaticBounds
    callbacks: tuple


def static_functions(model, dmap: DesignMap, problem: DesignProblem) -> StaticTerms:
    """The :class:`StaticTerms` of the problem's speed-independent families, written at
    the lowest design speed (module docstring)."""
    x = ca.MX.sym("x", len(dmap.names))
    f_low = float(min(problem.speeds_hz))
    p = dmap.symbolic(x, ca.DM(f_low))
    families = static_families(problem)
    at = StaticPoint.at(model, p, f_low, families)
    rows = Rows()
    for fam in families:
        fam.add(rows, at)
    lo, hi = np.array(rows.lower, float), np.array(rows.upper, float)
    # each row scaled by its largest finite bound, so that Ipopt sees O(1) constraints
    # (deflections of millimetres and frequencies in rad^2/s^2 alike)
    both = np.where(np.isfinite(np.c_[lo, hi]), np.abs(np.c_[lo, hi]), 0.0)
    row_scale = np.where(both.max(axis=1, initial=0.0) > 0, both.max(axis=1, initial=0.0),
                         1.0) if lo.size else np.ones(0)
    bounds = StaticBounds(lo / row_scale, hi / row_scale, tuple(rows.labels), row_scale)
    if not rows.g:
        return StaticTerms(None, bounds, tuple(rows.callbacks))
    G = ca.vertcat(*rows.g) / ca.DM(row_scale)
    fun = ca.Function("static_terms", [x], [G, ca.jacobian(G, x)])
    return StaticTerms(fun, bounds, tuple(rows.callbacks))
