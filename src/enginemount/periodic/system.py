"""Linear second-order systems with time-periodic coefficients.

``M(t) q'' + D(t) q' + K(t) q = F(t)``, all coefficients of period ``T``.

A :class:`PeriodicSystem` is the one object every analysis consumes. It has two
backends:

* ``casadi``: the coefficients are CasADi expressions or Functions of ``t`` and,
  optionally, of a parameter vector ``p``. They are frozen once into a single
  Function ``coefficients(t, p) -> (M, D, K, F)``, which the Floquet engine turns into
  an RK4 step map and the optimiser can differentiate. It is sampled by the Function's
  :class:`~enginemount.periodic.sampling.CoefficientSampler` (:attr:`PeriodicSystem.sampler`),
  shared by every system built on the same Function.
* ``numpy``: any of the coefficients is a plain Python callable of ``t``; evaluation
  is numeric.

Sampled values are :class:`~enginemount.periodic.coefficients.Coefficients`; the checks
of the samples are in :mod:`enginemount.periodic.checks`.
"""

from __future__ import annotations

import copy

import casadi as ca
import numpy as np

from enginemount.periodic.checks import check_mass
from enginemount.periodic.coefficients import Coefficients, split_flat, state_matrices
from enginemount.periodic.grid import StepRun, check_breakpoints, step_runs
from enginemount.periodic.sampling import CoefficientSampler, sampler_for

__all__ = ["PeriodicSystem", "sample_many"]


def _is_casadi_expr(obj) -> bool:
    return isinstance(obj, (ca.SX, ca.MX, ca.DM))


def _to_function(name: str, obj, time, params, n_params: int) -> ca.Function | None:
    """Return ``obj`` as a Function ``(t, p) -> value``, or None if it is a callable."""
    if isinstance(obj, ca.Function):
        if obj.n_in() == 1:
            t = ca.MX.sym("t")
            p = ca.MX.sym("p", n_params)
            return ca.Function(name, [t, p], [obj(t)])
        if obj.n_in() == 2:
            return obj
        raise ValueError(f"`{name}`: a CasADi Function must take (t) or (t, p), "
                         f"got {obj.n_in()} inputs")
    if _is_casadi_expr(obj) and not isinstance(obj, ca.DM):
        symbols = ca.symvar(obj)
        psyms = [] if params is None else ca.symvar(params)
        free = [s for s in symbols if not any(ca.is_equal(s, q) for q in psyms)]
        if time is None:
            if len(free) > 1:
                raise ValueError(f"`{name}` depends on several symbols; pass `time=` "
                                 f"to say which one is t")
            time_sym = free[0] if free else type(obj).sym("t")
        else:
            time_sym = time
            extra = [s for s in free if not ca.is_equal(s, time_sym)]
            if extra:
                raise ValueError(f"`{name}` depends on symbols other than `time` and "
                                 f"`parameters`: {[str(s) for s in extra]}")
        p_sym = params if params is not None else type(obj).sym("p", n_params)
        return ca.Function(name, [time_sym, p_sym], [obj])
    if callable(obj):
        return None
    value = np.asarray(obj, dtype=float)
    t = ca.SX.sym("t")
    p = ca.SX.sym("p", n_params)
    return ca.Function(name, [t, p], [ca.DM(np.atleast_1d(value) if value.ndim == 0
                                             else value)])


class PeriodicSystem:
    """``M(t) q'' + D(t) q' + K(t) q = F(t)`` with coefficients of period ``period``.

    Parameters
    ----------
    M, D, K : callable, array_like, CasADi expression or casadi.Function
        Coefficient matrices, each (n, n). A callable takes ``t`` (s) and returns an
        array; a CasADi expression depends on the symbol ``time`` (and on
        ``parameters``); a Function takes ``(t)`` or ``(t, p)``; an array is constant.
    period : float
        Period ``T`` of the coefficients, s. Must be > 0.
    F : same kinds as above, optional
        Forcing, shape (n,). Zero when omitted.
    time : casadi.SX or casadi.MX, optional
        The time symbol used in expression coefficients. Needed only when an
        expression has several free symbols.
    parameters : casadi.SX or casadi.MX, optional
        Parameter symbol vector ``p`` used by expression or ``(t, p)`` Function
        coefficients.
    parameter_values : array_like, optional
        Numeric value of ``p``; defaults to zeros.
    name : str, optional
        Label used in messages and plots.
    breakpoints : sequence of float, optional
        Times (s, taken modulo the period) where a coefficient jumps or kinks, e.g. the
        switching times of a square wave. Every step grid of the Floquet engine and of
        the forced response is aligned to them, so that each step sees smooth
        coefficients and the method keeps its order. Breakpoints that are not declared
        are searched for by :func:`~enginemount.monodromy.driver.floquet` when the step
        control sees the coefficients converge at low order.

    Examples
    --------
    The Mathieu equation ``x'' + (a - 2 q cos 2t) x = 0`` (period pi):

    >>> import numpy as np, casadi as ca
    >>> t = ca.SX.sym("t")
    >>> mathieu = PeriodicSystem(M=1.0, D=0.0, K=2.0 - 2 * 0.5 * ca.cos(2 * t),
    ...                          period=np.pi, time=t)
    >>> mathieu.n, mathieu.backend
    (1, 'casadi')
    """

    def __init__(self, M, D, K, period: float, F=None, *, time=None, parameters=None,
                 parameter_values=None, name: str = "system", breakpoints=None):
        period = float(period)
        if not np.isfinite(period) or period <= 0:
            raise ValueError(f"`period` must be a finite number > 0, got {period}")
        self.period = period
        self.name = name
        self.breakpoints = check_breakpoints(breakpoints, period)
        n_params = 0 if parameters is None else int(parameters.numel())
        for fun in (M, D, K):
            if isinstance(fun, ca.Function) and fun.n_in() == 2:
                n_params = max(n_params, int(fun.size1_in(1) * fun.size2_in(1)))
        self._n_params = n_params
        if parameter_values is None:
            parameter_values = np.zeros(n_params)
        self.parameter_values = np.asarray(parameter_values, dtype=float).reshape(-1)
        if self.parameter_values.size != n_params:
            raise ValueError(f"`parameter_values` has {self.parameter_values.size} entries, "
                             f"the parameters have {n_params}")
        funs = {k: _to_function(k, v, time, parameters, n_params)
                for k, v in (("M", M), ("D", D), ("K", K))}
        funs["F"] = None if F is None else _to_function("F", F, time, parameters, n_params)
        self._raw = {"M": M, "D": D, "K": K, "F": F}
        if all(f is not None for k, f in funs.items() if not (k == "F" and F is None)):
            self.backend = "casadi"
            self._build_casadi(funs)
        else:
            self.backend = "numpy"
            self._funs = funs
            M0 = np.atleast_2d(np.asarray(self._eval_one("M", 0.0), dtype=float))
            self.n = M0.shape[0]
        self._check_shapes()

    # ------------------------------------------------------------------ build
    def _build_casadi(self, funs):
        t = ca.MX.sym("t")
        p = ca.MX.sym("p", self._n_params)
        Mx = funs["M"](t, p)
        n = Mx.shape[0]
        out = [Mx, funs["D"](t, p), funs["K"](t, p)]
        out = [o * ca.MX.eye(n) if o.shape == (1, 1) and n > 1 else o for o in out]
        out.append(ca.MX.zeros(n, 1) if funs["F"] is None else ca.reshape(funs["F"](t, p), n, 1))
        fun = ca.Function("coefficients", [t, p], out, ["t", "p"], ["M", "D", "K", "F"])
        try:
            fun = fun.expand()
        except RuntimeError:
            pass
        self.coefficients = fun
        self.n = n

    @classmethod
    def from_function(cls, coefficients: ca.Function, period: float, parameter_values,
                      name: str = "system", breakpoints=None) -> PeriodicSystem:
        """Wrap a Function ``(t, p) -> (M, D, K, F)`` without rebuilding it.

        Many systems that differ only in ``p`` (a sweep) share one Function, so they
        share its sampler and the Floquet engine builds their step map once.
        """
        self = cls.__new__(cls)
        self.period = float(period)
        if not np.isfinite(self.period) or self.period <= 0:
            raise ValueError(f"`period` must be a finite number > 0, got {period}")
        self.name = name
        self.breakpoints = check_breakpoints(breakpoints, self.period)
        self.backend = "casadi"
        self.coefficients = coefficients
        self.parameter_values = np.asarray(parameter_values, dtype=float).reshape(-1)
        self._n_params = self.parameter_values.size
        self.n = coefficients.size1_out(0)
        self._raw = None
        self._check_shapes()
        return self

    def _check_shapes(self):
        n = self.n
        for i, key in enumerate(("M", "D", "K", "F")):
            if self.backend == "casadi":
                shape = tuple(self.coefficients.size_out(i))
            else:
                shape = np.shape(self._eval_one(key, 0.0)) if key != "F" or self._raw["F"] \
                    is not None else (n,)
            want = (n,) if key == "F" else (n, n)
            ok = (shape == want or (key == "F" and shape in ((n, 1), (1, n)))
                  or (self.backend == "numpy" and int(np.prod(shape)) == 1
                      and (n == 1 or key != "F")))
            if not ok:
                raise ValueError(f"`{key}` must be of shape {want}, got {shape}")

    # ------------------------------------------------------------ step grid
    def with_breakpoints(self, breakpoints) -> PeriodicSystem:
        """This system with ``breakpoints`` (s) added to its own; the coefficients (and
        their sampler) are shared, not rebuilt."""
        other = copy.copy(self)
        other.breakpoints = check_breakpoints([*self.breakpoints, *np.atleast_1d(
            np.asarray(breakpoints, dtype=float)).tolist()], self.period)
        return other

    def runs(self, steps: int) -> list[StepRun]:
        """The step grid of ``steps`` steps over one period, aligned to the breakpoints
        (:func:`~enginemount.periodic.grid.step_runs`)."""
        return step_runs(self.period, self.breakpoints, steps)

    # ------------------------------------------------------------- evaluation
    def _eval_one(self, key: str, t: float):
        obj = self._raw[key]
        f = self._funs[key]
        value = obj(t) if f is None else np.asarray(f(t, self.parameter_values))
        value = np.asarray(value, dtype=float)
        if key != "F" and value.size == 1 and getattr(self, "n", 1) > 1:
            value = value.reshape(()) * np.eye(self.n)
        return value

    def evaluate(self, t) -> Coefficients:
        """Sample the coefficients.

        Parameters
        ----------
        t : array_like, shape (m,)
            Times, s.

        Returns
        -------
        Coefficients
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        m, n = t.size, self.n
        if self.backend == "casadi":
            sampler = self.sampler
            return split_flat(sampler.sample_flat(t, self.parameter_values,
                                                  self.constant_row()), n, t)
        out = {k: np.empty((m, n, n)) for k in ("M", "D", "K")}
        Fv = np.zeros((m, n))
        for i, ti in enumerate(t):
            for k in ("M", "D", "K"):
                out[k][i] = np.asarray(self._eval_one(k, ti), dtype=float).reshape(n, n)
            if self._raw["F"] is not None:
                Fv[i] = np.asarray(self._eval_one("F", ti), dtype=float).reshape(n)
        return Coefficients(t, out["M"], out["D"], out["K"], Fv)

    @property
    def sampler(self) -> CoefficientSampler:
        """The sampler of the coefficient Function (CasADi backend), kept on the Function
        and so shared by all systems built on it
        (:func:`~enginemount.periodic.sampling.sampler_for`)."""
        return sampler_for(self.coefficients)

    def constant_row(self) -> np.ndarray:
        """The time-independent coefficient entries at this system's parameters, one flat
        row ``[M, D, K, F]`` (see :meth:`CoefficientSampler.constants
        <enginemount.periodic.sampling.CoefficientSampler.constants>`); CasADi backend,
        cached on the system."""
        row = getattr(self, "_constants", None)
        if row is None:
            row = self.sampler.constants(self.parameter_values)
            self._constants = row
        return row

    def state_matrix(self, t) -> np.ndarray:
        """First-order form ``X' = P(t) X`` with ``X = [q; q']``.

        Returns
        -------
        ndarray, shape (m, 2n, 2n)
            ``P = [[0, I], [-M^-1 K, -M^-1 D]]`` at each time.
        """
        c = self.evaluate(t)
        check_mass(c)
        return state_matrices(c)

    def __repr__(self) -> str:
        return (f"PeriodicSystem(name={self.name!r}, n={self.n}, period={self.period:.6g} s, "
                f"backend={self.backend!r})")


def sample_many(systems, times) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients of several systems at their own times, in one buffer.

    Parameters
    ----------
    systems : sequence of PeriodicSystem
    times : sequence of array_like
        ``times[g]``, s, for system ``g``.

    Returns
    -------
    flat : ndarray, shape (m, 3 n^2 + n)
        Rows ``[M, D, K, F]`` flattened (row-major), the samples of system 0 first.
    which : ndarray of int, shape (m,)
        The system of each row.

    Systems that share one CasADi coefficient Function are sampled together
    (:meth:`~enginemount.periodic.sampling.CoefficientSampler.sample_rows`), with the same
    arithmetic per sample as :meth:`PeriodicSystem.evaluate`; others one by one.
    """
    systems = list(systems)
    times = [np.atleast_1d(np.asarray(t, dtype=float)) for t in times]
    which = np.repeat(np.arange(len(systems)), [t.size for t in times])
    t = np.concatenate(times) if times else np.zeros(0)
    first = systems[0] if systems else None
    if first is not None and all(s.backend == "casadi" and s.coefficients is first.coefficients
                                 for s in systems):
        sampler = first.sampler
        missing = [s for s in systems if getattr(s, "_constants", None) is None]
        if missing:
            rows = sampler.constants_many(np.stack([s.parameter_values for s in missing]))
            for s, row in zip(missing, rows, strict=True):
                s._constants = row
        out = sampler.sample_rows(t, which, np.stack([s.parameter_values for s in systems]),
                                  np.stack([s._constants for s in systems]))
        return out, which
    parts = []
    for s, tg in zip(systems, times, strict=True):
        c = s.evaluate(tg)
        parts.append(c.flat if c.flat is not None else np.concatenate(
            [c.M.reshape(tg.size, -1), c.D.reshape(tg.size, -1), c.K.reshape(tg.size, -1),
             c.F.reshape(tg.size, -1)], axis=1))
    n = first.n if first is not None else 0
    return (np.concatenate(parts) if parts else np.zeros((0, 3 * n * n + n))), which
