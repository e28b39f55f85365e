"""Realisations of a design under its tolerances, and the NLP that holds its constraints
at several of them (the scenarios of a robust optimisation,
:mod:`enginemount.uncertainty.robust_design`).

A realisation of the design with parameter values ``v`` is ``a * v + b`` (elementwise):
per tolerance (:class:`~enginemount.problem.tolerances.Tolerance`) of a unit-cube point
``u``, a **relative** tolerance ``r`` scales the value by its draw at 1 (uniform
``1 + r (2u - 1)``, normal ``1 + (r/3) z``, lognormal ``exp(log(1 + r) z / 3)``, ``z =
Phi^-1(u)``), so that it follows the design's value; an **absolute** one adds its draw
(uniform ``h (2u - 1)``, normal ``(h/3) z``); an absolute lognormal scales by
``exp(log(1 + h/|v0|) z / 3)`` with ``v0`` the value in the problem file. At the problem
file's values these are the draws of :class:`~enginemount.uncertainty.sampling.
SampleDesign` (tested).

:class:`ScenarioNLP` is the design NLP (:class:`~enginemount.design.nlp.DesignNLP`, the
nominal design) with, for each :class:`Scenario`, the stability aggregate at the NLP's
speeds and at the scenario's own, and the speed-independent rows (static limits, mode
windows, natural frequencies: not the ratios, rules of the nominal drawing). With
``objective: mean`` the objective is the mean of the objective over the scenarios marked
``objective`` (a fixed sample of the tolerance set). Each family is one CasADi Function
of ``(x, f, a, b)`` built once: a scenario is numbers, not a graph.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from enginemount.design.constraints import (
    Rows,
    SpeedPoint,
    StaticPoint,
    speed_families,
    static_families,
)
from enginemount.design.monodromy_block import monodromy_block
from enginemount.design.nlp import DesignNLP
from enginemount.design.problem import NLP_INTEGRATORS
from enginemount.design.terms import response_block

__all__ = ["Scenario", "perturbations", "realisations", "ScenarioNLP"]


@dataclass(frozen=True, eq=False)
class Scenario:
    """One realisation: ``values = factor * v + offset`` (per model parameter), with its
    own constraint speeds ``speeds_hz`` (where its sample was worst), ``source`` what it
    is, and whether the mean objective averages over it."""

    factor: np.ndarray
    offset: np.ndarray
    speeds_hz: tuple = ()
    source: str = ""
    objective: bool = False


def perturbations(design, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(a, b)`` of unit-cube points ``u`` (m, D) of a
    :class:`~enginemount.uncertainty.sampling.SampleDesign`, each (m, n_p) (module
    docstring)."""
    from scipy.special import ndtri  # scipy where the numbers are drawn

    u = np.atleast_2d(np.asarray(u, dtype=float))
    a = np.ones((u.shape[0], design.base.size))
    b = np.zeros_like(a)
    for t, col, i in zip(design.tolerances, design.column, design.index, strict=True):
        x = u[:, col]
        rel = t.relative if t.relative is not None else t.half_width / abs(t.nominal)
        if t.distribution == "lognormal":
            a[:, i] = np.exp(np.log1p(rel) / 3 * ndtri(x))
        elif t.relative is not None:
            a[:, i] = 1 + t.relative * ((2 * x - 1) if t.distribution == "uniform"
                                        else ndtri(x) / 3)
        else:
            b[:, i] = t.half_width * ((2 * x - 1) if t.distribution == "uniform"
                                      else ndtri(x) / 3)
    return a, b


def realisations(values, a, b) -> np.ndarray:
    """The parameter vectors ``a * values + b`` (m, n_p) of a design's ``values``."""
    return np.asarray(a) * np.asarray(values, dtype=float)[None, :] + np.asarray(b)


def _perturbed(dmap, x, f, a, b):
    """``p = a * p(x) + b`` with the speed entry ``f`` (MX)."""
    p = a * dmap.symbolic(x) + b
    i = dmap.i_speed
    return ca.vertcat(p[:i], f, p[i + 1:])


class _Terms:
    """The scenario Functions, built once: ``rows(x, f, a, b) -> (g..., dg/dx...)`` of
    the per-speed families, ``full(x, f, a, b) -> (obj, g..., dobj/dx, dg/dx...)`` with
    the objective (``objective: mean``), ``rows_values`` and ``full_values`` the same
    without the gradients, and ``static(x, a, b) -> (g, dg/dx)`` of the
    speed-independent rows (scaled as the nominal NLP's, without the ratios)."""

    def __init__(self, model, nlp: DesignNLP, with_objective: bool):
        problem, dmap = nlp.problem, nlp.dmap
        n_p = dmap.base.size
        x, f = ca.MX.sym("x", len(dmap.names)), ca.MX.sym("f")
        a, b = ca.MX.sym("a", n_p), ca.MX.sym("b", n_p)
        p = _perturbed(dmap, x, f, a, b)
        block = monodromy_block(NLP_INTEGRATORS[problem.integrator], nlp.steps, nlp.constant)
        at = SpeedPoint(model, problem, p, f, block.graph(model.coefficients, p, f))
        self.keep: list = []
        rows = [g for fam in speed_families(problem, nlp.sharpness)
                for g in fam.rows(at, self.keep)]
        self.rows = ca.Function("scenario_rows", [x, f, a, b],
                                [*rows, *(ca.gradient(g, x) for g in rows)])
        self.rows_values = ca.Function("scenario_row_values", [x, f, a, b], rows)
        self.full = self.full_values = None
        if with_objective:
            obj = response_block(problem, nlp.harmonics).objective(problem, model, p, f,
                                                                   nlp.constant)
            self.full = ca.Function("scenario_terms", [x, f, a, b],
                                    [obj, *rows, ca.gradient(obj, x),
                                     *(ca.gradient(g, x) for g in rows)])
            self.full_values = ca.Function("scenario_term_values", [x, f, a, b],
                                           [obj, *rows])
        self.static, self.lower, self.upper = self._static(model, nlp, x, a, b)

    def _static(self, model, nlp, x, a, b):
        lean = replace(nlp.problem, ratios=())
        f_low = float(min(lean.speeds_hz))
        families = static_families(lean)
        out = Rows()
        p = _perturbed(nlp.dmap, x, ca.DM(f_low), a, b)
        at = StaticPoint.at(model, p, f_low, families)
        for fam in families:
            fam.add(out, at)
        self.keep += out.callbacks
        if not out.g:
            return None, np.zeros(0), np.zeros(0)
        lo, hi = np.array(out.lower, float), np.array(out.upper, float)
        both = np.where(np.isfinite(np.c_[lo, hi]), np.abs(np.c_[lo, hi]), 0.0).max(axis=1)
        scale = np.where(both > 0, both, 1.0)
        G = ca.vertcat(*out.g) / ca.DM(scale)
        return (ca.Function("scenario_static", [x, a, b], [G, ca.jacobian(G, x)]),
                lo / scale, hi / scale)


class ScenarioNLP:
    """The nominal :class:`~enginemount.design.nlp.DesignNLP` with the rows of every
    :class:`Scenario` appended (module docstring): the same interface to Ipopt
    (``evaluate``, ``bounds_g``, ``constraint_count``, ``grid``, ``dmap``, ``problem``),
    its constraint vector the nominal NLP's, then per scenario its stability rows at the
    speeds given and at its own, then its speed-independent rows."""

    def __init__(self, model, nominal: DesignNLP, scenarios=(), mean: bool = False,
                 terms: _Terms | None = None):
        self.model, self.nominal, self.mean = model, nominal, bool(mean)
        self.scenarios = tuple(scenarios)
        self.terms = terms if terms is not None else _Terms(model, nominal, mean)
        self.dmap, self.problem = nominal.dmap, nominal.problem
        self.evaluations = nominal.evaluations
        self.steps, self.harmonics = nominal.steps, nominal.harmonics
        self.rows_per_speed = nominal.rows_per_speed
        self._cache: dict = {}

    def with_scenarios(self, scenarios) -> ScenarioNLP:
        """The same NLP (its Functions) with ``scenarios``."""
        return ScenarioNLP(self.model, self.nominal, scenarios, self.mean, self.terms)

    @property
    def full(self):
        return self

    def grid(self, extra=()):
        return self.nominal.grid(extra)

    def instability_factors(self, x, speeds) -> np.ndarray:
        return self.nominal.instability_factors(x, speeds)

    def evaluate(self, x, speeds, weights, gradients: bool = False):
        """As :meth:`DesignNLP.evaluate`, with the scenarios' rows after the nominal's;
        with ``mean`` the objective is the mean over the objective scenarios."""
        out = self.nominal.evaluate(x, speeds, weights, gradients)
        f, g = out[0], [out[1]]
        df, dg = (out[2], [out[3]]) if gradients else (None, None)
        fs, dfs = [], []
        for s in self.scenarios:
            mean = self.mean and s.objective
            of, og, odf, odg = self._cached(s, x, speeds, weights, mean, gradients)
            g.append(og)
            if gradients:
                dg.append(odg)
            if mean:
                fs.append(of)
                dfs.append(odf)
        if fs:
            f = float(np.mean(fs))
            df = np.mean(dfs, axis=0) if gradients else None
        g = np.concatenate(g)
        return (f, g) if not gradients else (f, g, df, np.vstack(dg))

    def _cached(self, s, x, speeds, weights, with_objective, gradients):
        """:meth:`_evaluate_one`, kept for the last few ``x`` (a value request takes the
        gradients' entry where there is one)."""
        key = (id(s), np.asarray(x, float).tobytes(), np.asarray(speeds, float).tobytes(),
               np.asarray(weights, float).tobytes(), with_objective)
        hit = self._cache.get(key + (True,))
        if hit is None and not gradients:
            hit = self._cache.get(key + (False,))
        if hit is None:
            if len(self._cache) > 8 * max(1, len(self.scenarios)):
                self._cache.clear()
            hit = self._cache[key + (gradients,)] = self._evaluate_one(
                s, x, speeds, weights, with_objective, gradients)
        return hit

    def _evaluate_one(self, s, x, speeds, weights, with_objective, gradients=True):
        """``(f, g, df, dg)`` of one scenario: ``f`` the weighted objective over
        ``speeds`` where ``with_objective``; ``df``, ``dg`` None without
        ``gradients``."""
        n, r = len(self.dmap.names), self.rows_per_speed
        w = np.asarray(weights, dtype=float)
        f, df, g, dg = 0.0, np.zeros(n), [], []
        all_speeds = np.r_[np.asarray(speeds, float), np.asarray(s.speeds_hz, float)]
        t = self.terms
        for k, sp in enumerate(all_speeds):
            full = with_objective and k < len(speeds) and w[k] != 0
            fn = ((t.full if gradients else t.full_values) if full
                  else (t.rows if gradients else t.rows_values))
            v = fn(x, sp, s.factor, s.offset)
            v = [np.array(e).ravel() for e in (v if isinstance(v, (list, tuple)) else [v])]
            if full:
                f += w[k] * float(v[0][0])
                v = v[1:]
                if gradients:
                    df += w[k] * v[r]
                    v = v[:r] + v[r + 1:]
            g += [float(e[0]) for e in v[:r]]
            dg += [np.asarray(e, float) for e in v[r:]]
        self.evaluations["gradients" if gradients else "values"] += all_speeds.size
        if t.static is not None:
            gs, Js = t.static(x, s.factor, s.offset)
            g += list(np.array(gs).ravel())
            dg += list(np.array(Js))
        if not gradients:
            return f, np.array(g), None, None
        return f, np.array(g), df, np.array(dg).reshape(len(g), n)

    def scenario_rows(self, count: int) -> int:
        """Rows of the scenarios on ``count`` speeds."""
        per = self.rows_per_speed
        st = self.terms.lower.size
        return sum((count + len(s.speeds_hz)) * per + st for s in self.scenarios)

    def bounds_g(self, count: int):
        lo, hi = self.nominal.bounds_g(count)
        los, his = [lo], [hi]
        for s in self.scenarios:
            m = count + len(s.speeds_hz)
            los.append(np.r_[np.tile(self.nominal.speed_lower, m), self.terms.lower])
            his.append(np.r_[np.tile(self.nominal.speed_upper, m), self.terms.upper])
        return np.concatenate(los), np.concatenate(his)

    def constraint_count(self, count: int) -> int:
        return self.nominal.constraint_count(count) + self.scenario_rows(count)
