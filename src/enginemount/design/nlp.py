"""The mount-design NLP: built once, evaluated for any set of speeds.

Per speed the NLP holds smooth scalars of the scaled design ``x``
(:mod:`enginemount.design.terms`): the objective's contribution and the rows of the
per-speed constraint families (the stability aggregate). Their gradients come from one
reverse (adjoint) sweep each, so a gradient costs a fixed multiple of a function value
whatever the number of design variables (measured in
``benchmarks/optimize_vs_slsqp.py``). The speed is an input of one CasADi Function, so
adding a speed (the outer loop of :mod:`enginemount.design.rounds`) builds nothing. The
constraint vector is the rows of each speed in turn, then the speed-independent rows.

Ipopt sees the NLP through a ``casadi.Callback`` whose Jacobian callback stacks the
per-speed gradients; values and gradients at the same ``x`` are computed once.

With ``threads > 1`` the speeds are evaluated in parallel by CasADi's threaded ``map``
of the same Functions (the speeds are independent; each column is the same arithmetic as
a call for that speed alone, so the values are identical, tested); CasADi runs the map's
columns on native threads, and the one Python callback inside (the eigen-decomposition of
the stability aggregate) takes the interpreter lock for its short part. That needs a
CasADi built with thread support and with the interpreter lock released around calls
(:func:`threads_supported`; CasADi 3.8 wheels are); on another build the speeds run one
after another whatever ``threads`` says. An exception inside a threaded column reaches
Python as CasADi's "Evaluation failed" (the original error is printed by CasADi).

The stability aggregate is conservative: ``KS(log|b|) >= max log|b|``, so the
constraint ``KS <= log rho_max`` implies that every multiplier modulus is at most
``rho_max`` (tested). It overestimates by at most ``log(2n) / r``; the default
sharpness (:func:`default_sharpness`) makes that a quarter of the margin
``|log rho_max|``.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.design.hill import default_harmonics, uses_harmonic_balance
from enginemount.design.problem import DesignProblem, speed_weights
from enginemount.design.terms import (
    default_steps,
    design_map,
    speed_functions,
    static_functions,
)

__all__ = ["DesignNLP", "IPOPT_DEFAULT_MEMORY", "default_sharpness", "design_functions",
           "threads_supported",
           "lbfgs_memory"]

#: Ipopt's own default of ``limited_memory_max_history``.
IPOPT_DEFAULT_MEMORY = 6


def lbfgs_memory(n: int) -> int:
    """Correction pairs of Ipopt's limited-memory (L-BFGS) Hessian for ``n`` design
    variables: ``max(6, n)``.

    Ipopt keeps 6 by default, so its quasi-Newton model has curvature information in at
    most 6 directions and is a multiple of the identity in the others. The mount design's
    reduced Hessian is badly conditioned (log-damping directions, in which the objective
    is nearly flat, beside log-stiffness directions crossing resonances): with 6 pairs
    Ipopt converges linearly and slowly, and the 24-variable design with a full-load case
    hit its iteration limit (``docs/optimisation.md``). One pair per variable lets the
    model span the whole space; its cost (O(n * memory) per iteration) is nothing beside
    one NLP evaluation. Below 7 variables the default stays, so those problems are
    solved exactly as before.
    """
    return max(IPOPT_DEFAULT_MEMORY, int(n))


def threads_supported() -> bool:
    """Whether this CasADi may run the NLP's Functions on threads: built with thread
    support (``CASADI_WITH_THREAD``) and releasing the interpreter lock around calls
    (``CASADI_WITH_PYTHON_GIL_RELEASE``), which the Python callback inside needs."""
    try:
        return ("CASADI_WITH_PYTHON_GIL_RELEASE" in ca.CasadiMeta.swig_flags()
                and "CASADI_WITH_THREAD" in ca.CasadiMeta.compiler_flags())
    except AttributeError:
        return False


def default_sharpness(rho_max: float, size: int) -> float:
    """``r = log(size) / (|log rho_max| / 4)``: KS overestimates ``max log|b|`` by at
    most a quarter of the margin."""
    return float(np.log(size) / (0.25 * abs(np.log(rho_max))))


class DesignNLP:
    """The NLP of a :class:`~enginemount.design.problem.DesignProblem` (module
    docstring). Values are of the scaled design ``x`` (:class:`~enginemount.design.terms.
    DesignMap`); the physical-unit views take the design ``d``.

    Attributes
    ----------
    dmap : DesignMap
    steps : int
        Monodromy steps per revolution inside the NLP.
    sharpness : float
    rows_per_speed : int
        Rows of the per-speed constraint families at each speed
        (:func:`~enginemount.design.constraints.speed_families`: 1, the stability
        aggregate); ``speed_lower``, ``speed_upper`` their bounds.
    bounds : StaticBounds
        Of the speed-independent constraints
        (:func:`~enginemount.design.constraints.static_families`).
    evaluations : dict
        Counts of ``values`` and ``gradients`` evaluations (per speed).
    constant : bool
        The LTI model (coefficients averaged over a revolution) instead of the
        time-varying one.
    threads : int
        Speeds evaluated in parallel (1: one after another; always 1 where
        :func:`threads_supported` is false).
    harmonics : int or None
        The truncation of the objective's harmonic balance (hysteretic mounts at the
        start design, :mod:`enginemount.design.hill`); None: collocation.
    """

    def __init__(self, model, problem: DesignProblem, constant: bool = False,
                 threads: int = 1):
        self.problem = problem
        self.dmap = design_map(model, problem)
        n2 = 2 * len(model.dof_names)
        self.sharpness = problem.sharpness or default_sharpness(problem.rho_max, n2)
        self.steps = (int(max(problem.steps)) if problem.steps is not None
                      else default_steps(model, self.dmap, problem, problem.all_speeds()))
        self.constant = constant
        self.harmonics = (default_harmonics(model, self.dmap, problem)
                          if uses_harmonic_balance(model, self.dmap.values(self.dmap.start))
                          else None)
        speed = speed_functions(model, self.dmap, problem, self.steps, self.sharpness,
                                constant, self.harmonics)
        self.terms, self.reverse, self.monodromy = speed.terms, speed.reverse, speed.monodromy
        self.speed_lower, self.speed_upper = speed.lower, speed.upper
        self.rows_per_speed = speed.rows
        static = static_functions(model, self.dmap, problem)
        self.static, self.bounds = static.function, static.bounds
        self._keep = speed.callbacks + static.callbacks    # Callbacks outlive the Functions
        self.evaluations = {"values": 0, "gradients": 0}
        self._cache = {}
        self.threads = max(1, int(threads)) if threads_supported() else 1
        self._maps = {}

    # -- evaluation ---------------------------------------------------------------------
    def _key(self, x, speeds):
        return (np.asarray(x, float).tobytes(), np.asarray(speeds, float).tobytes())

    def speed_values(self, x, speeds, gradients: bool = False):
        """Per speed: ``obj (s,), rows (s, r)`` (the rows of the per-speed families,
        :attr:`rows_per_speed` of them) and, with ``gradients``, their gradients
        ``(s, n)`` and ``(s, r, n)``."""
        key = self._key(x, speeds) + (gradients,)
        hit = self._cache.get(key)
        if hit is None and not gradients:
            hit = self._cache.get(key[:2] + (True,))
        if hit is not None:
            return hit
        if self.threads > 1 and len(speeds) > 1:
            res = self._mapped(x, speeds, gradients)
        else:
            r, out = self.rows_per_speed, []
            for f in speeds:
                if gradients:
                    v = self.reverse(x, f)
                    out.append((float(v[0]), [float(g) for g in v[1:1 + r]],
                                np.array(v[1 + r]).ravel(),
                                [np.array(d).ravel() for d in v[2 + r:]]))
                else:
                    v = self.terms(x, f)
                    out.append((float(v[0]), [float(g) for g in v[1:]]))
            res = tuple(np.array(a) for a in zip(*out, strict=True))
        self.evaluations["gradients" if gradients else "values"] += len(speeds)
        if len(self._cache) > 8:
            self._cache.clear()
        self._cache[key] = res
        return res

    def _mapped(self, x, speeds, gradients: bool):
        """``speed_values`` by a threaded map over the speeds (built once per count)."""
        count = len(speeds)
        key = (count, gradients)
        fn = self._maps.get(key)
        if fn is None:
            base = self.reverse if gradients else self.terms
            fn = self._maps[key] = base.map(count, "thread", min(self.threads, count))
        x = np.asarray(x, dtype=float)
        out = fn(np.repeat(x[:, None], count, axis=1), np.asarray(speeds, float)[None, :])
        r = self.rows_per_speed
        res = [np.array(out[0]).ravel(),
               np.stack([np.array(g).ravel() for g in out[1:1 + r]], axis=1)]
        if gradients:
            # C order, as the one-speed-at-a-time rows are: a product with a transposed
            # view takes another BLAS path and differs in the last bits
            res += [np.ascontiguousarray(np.array(out[1 + r]).T),
                    np.ascontiguousarray(np.stack([np.array(d).T for d in out[2 + r:]],
                                                  axis=1))]
        return tuple(res)

    def instability_factors(self, x, speeds) -> np.ndarray:
        """Largest multiplier modulus per speed in the NLP's discretisation."""
        return np.array([np.abs(np.linalg.eigvals(np.array(self.monodromy(x, f)))).max()
                         for f in speeds])

    def static_values(self, x):
        """``(g (m,), J (m, n))`` of the speed-independent constraints."""
        if self.static is None:
            n = len(self.dmap.names)
            return np.zeros(0), np.zeros((0, n))
        g, J = self.static(x)
        return np.array(g).ravel(), np.array(J)

    def evaluate(self, x, speeds, weights, gradients: bool = False):
        """``f, g`` (and ``df (n,), dg (m, n)``) of the NLP over ``speeds``; ``weights``
        weights the objective per speed (0 for constraint-only speeds)."""
        w = np.asarray(weights, dtype=float)
        vals = self.speed_values(x, speeds, gradients)
        gs, Js = self.static_values(x)
        f = float(w @ vals[0])
        g = np.r_[vals[1].ravel(), gs]          # speed-major: the rows of each speed
        if not gradients:
            return f, g
        n = len(self.dmap.names)
        return f, g, w @ vals[2], np.vstack([vals[3].reshape(-1, n), Js])

    # -- physical-unit views --------------------------------------------------------------
    def objective(self, d, speeds=None) -> float:
        """The design objective at the physical design ``d`` (N^2 or N)."""
        sp, w = self._grid(speeds)
        return self.evaluate(self.dmap.to_x(d), sp, w)[0]

    def constraints(self, d, speeds=None) -> np.ndarray:
        sp, w = self._grid(speeds)
        return self.evaluate(self.dmap.to_x(d), sp, w)[1]

    def gradient(self, d, speeds=None) -> np.ndarray:
        sp, w = self._grid(speeds)
        x = self.dmap.to_x(d)
        return self.evaluate(x, sp, w, True)[2] / self.dmap.dd_dx(x)

    def jacobian(self, d, speeds=None) -> np.ndarray:
        sp, w = self._grid(speeds)
        x = self.dmap.to_x(d)
        return self.evaluate(x, sp, w, True)[3] / self.dmap.dd_dx(x)[None, :]

    def _grid(self, speeds):
        return self.grid() if speeds is None else speeds

    def grid(self, extra=()):
        """``(speeds, weights)``: the objective's speeds, then ``extra`` with weight 0."""
        sp = np.r_[np.asarray(self.problem.speeds_hz, float), np.asarray(extra, float)]
        return sp, np.r_[speed_weights(self.problem), np.zeros(len(extra))]

    def bounds_g(self, count: int):
        """``(lbg, ubg)`` for ``count`` speeds (their rows, speed-major) and the static
        constraints."""
        return (np.r_[np.tile(self.speed_lower, count), self.bounds.lower],
                np.r_[np.tile(self.speed_upper, count), self.bounds.upper])

    def constraint_count(self, count: int) -> int:
        """Rows of the NLP on ``count`` speeds."""
        return count * self.rows_per_speed + self.bounds.lower.size

    @property
    def full(self) -> DesignNLP:
        """The NLP of the whole design space: this one (a
        :class:`~enginemount.design.search.SubspaceNLP` gives the NLP it is a view of)."""
        return self


class _Jacobian(ca.Callback):
    def __init__(self, owner, name, opts):
        ca.Callback.__init__(self)
        self.owner = owner
        self.construct(name, opts)

    def get_n_in(self):
        return 3

    def get_n_out(self):
        return 2

    def get_sparsity_in(self, i):
        o = self.owner
        return ca.Sparsity.dense(*[(o.n, 1), (1, 1), (o.m, 1)][i])

    def get_sparsity_out(self, i):
        o = self.owner
        return ca.Sparsity.dense(*[(1, o.n), (o.m, o.n)][i])

    def eval(self, arg):
        o = self.owner
        f, g, df, dg = o.nlp.evaluate(np.array(arg[0]).ravel(), o.speeds, o.weights, True)
        return [ca.DM(df / f).T, ca.DM(dg)]


class NLPCallback(ca.Callback):
    """``x -> (log(f / f0), g)`` of a :class:`DesignNLP` over fixed speeds, for
    ``nlpsol``. The logarithm makes the objective's derivatives relative: the transmitted
    force changes by orders of magnitude near a forced resonance, and a step sized by
    the raw gradient jumps across resonance ridges to poor local optima."""

    def __init__(self, nlp: DesignNLP, speeds, weights, f0: float):
        ca.Callback.__init__(self)
        self.nlp, self.speeds, self.weights, self.f0 = nlp, speeds, weights, f0
        self.n = len(nlp.dmap.names)
        self.m = nlp.constraint_count(len(speeds))
        self._jac = None
        self.construct("design_nlp", {})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 2

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.n, 1)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(*[(1, 1), (self.m, 1)][i])

    def eval(self, arg):
        f, g = self.nlp.evaluate(np.array(arg[0]).ravel(), self.speeds, self.weights)
        return [ca.DM(np.log(max(f, 1e-300) / self.f0)), ca.DM(g)]

    def has_jacobian(self):
        return True

    def get_jacobian(self, name, inames, onames, opts):
        self._jac = _Jacobian(self, name, opts)
        return self._jac


def design_functions(model, problem: DesignProblem) -> DesignNLP:
    """The NLP of ``problem`` with physical-unit views ``objective(d)``,
    ``constraints(d)`` (the stability aggregate per speed, then the speed-independent
    constraints), ``gradient(d)`` and ``jacobian(d)``."""
    return DesignNLP(model, problem)
