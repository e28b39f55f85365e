"""From what a user passes as a coefficient to what :class:`~enginemount.periodic.system.
PeriodicSystem` evaluates: a CasADi Function ``(t, p) -> value`` wherever possible.

A coefficient is a number or array (constant), a CasADi expression of the time symbol
(and of the parameters), a CasADi Function of ``(t)`` or ``(t, p)``, or a Python callable
of ``t`` or ``(t, p)``. A Python callable is *traced* once: called with CasADi symbols,
which numpy's functions (``np.cos``, arithmetic, ``np.array`` of entries) pass through.
The trace is kept only if it gives the callable's own values at a few times (a callable
that branches on ``t``, calls ``math.cos`` or interpolates a table cannot be traced, and
is evaluated in Python sample by sample instead: correct, but 10 to 100 times slower).
A traced coefficient is a CasADi Function like any other: sampled in one call per step
batch, compiled when worth it, and shared by :meth:`PeriodicSystem.with_parameters`.
"""

from __future__ import annotations

import inspect
import warnings

import casadi as ca
import numpy as np

from enginemount.quantities import value_of, values_of

__all__ = ["to_function", "negated", "PythonCoefficient", "real_array", "size_of",
           "period_of", "times_of", "n_parameters", "evaluate_one", "sample_python",
           "TRACE_RTOL"]

#: A trace is kept when it agrees with the callable to this, relative to the largest
#: entry at the check times (the two evaluate the same operations; only their order of
#: rounding may differ).
TRACE_RTOL = 1e-12

#: Fractions of the period where a trace is compared with its callable.
_CHECK_FRACTIONS = (0.0, 0.0917, 0.3779, 0.6180, 0.8571)


def _is_expr(obj) -> bool:
    return isinstance(obj, (ca.SX, ca.MX)) and not isinstance(obj, ca.DM)


def real_array(name: str, value) -> np.ndarray:
    """``value`` as a float array; TypeError naming ```name``` for a complex value with an
    imaginary part (the analyses are of real systems) or for what is not numeric."""
    arr = np.asarray(value)
    if np.iscomplexobj(arr):
        imag = float(np.abs(arr.imag).max()) if arr.size else 0.0
        if imag > 0:
            raise TypeError(f"`{name}` must be real, got a complex value (imaginary part up "
                            f"to {imag:.3g}); write a complex system in real form (real and "
                            f"imaginary parts as separate states)")
        arr = arr.real
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number) \
            and arr.dtype != bool:
        raise TypeError(f"`{name}` must be numeric, got {type(value).__name__} "
                        f"{_short(value)}")
    return arr.astype(float)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _arity(fun) -> int:
    """1 for a callable of ``t``, 2 for one of ``(t, p)``."""
    try:
        params = [p for p in inspect.signature(fun).parameters.values()
                  if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
                  and p.default is p.empty]
    except (TypeError, ValueError):       # a builtin without a signature
        return 1
    return 2 if len(params) >= 2 else 1


class PythonCoefficient:
    """A Python callable of ``t`` (s) or ``(t, p)`` as ``(t, p) -> float array``, real
    values checked at every call (``negate``: minus the value)."""

    def __init__(self, name: str, fun, negate: bool = False):
        self.name, self.fun, self.negate = name, fun, negate
        self.arity = _arity(fun)

    def __call__(self, t: float, p: np.ndarray) -> np.ndarray:
        value = self.fun(t) if self.arity == 1 else self.fun(t, p)
        value = real_array(self.name, value)
        return -value if self.negate else value


def _expression_of(value):
    """The SX matrix of a traced value (an SX, a number, or an array or nested list of
    numbers and SX entries), or None."""
    if isinstance(value, ca.SX):
        return value
    if isinstance(value, ca.DM):
        return ca.SX(value)
    if isinstance(value, (int, float, np.number)) and not isinstance(value, complex):
        return ca.SX(float(value))
    try:
        arr = np.asarray(value, dtype=object)
    except Exception:     # a ragged list
        return None
    if arr.ndim == 0:
        return _expression_of(arr.item()) if arr.item() is not value else None
    if arr.ndim > 2 or arr.size == 0:
        return None
    arr = arr.reshape(arr.shape[0], -1)
    rows = []
    for row in arr:
        entries = []
        for e in row:
            if isinstance(e, (ca.SX, ca.DM)) and e.shape == (1, 1):
                entries.append(ca.SX(e))
            elif isinstance(e, (int, float, np.floating, np.integer)):
                entries.append(ca.SX(float(e)))
            else:
                return None
        rows.append(ca.horzcat(*entries))
    return ca.vertcat(*rows)


def _trace(name: str, fun: PythonCoefficient, n_params: int, p0: np.ndarray,
           period: float) -> ca.Function | None:
    """The Function ``(t, p)`` that the callable traces to, if it agrees with it at
    :data:`_CHECK_FRACTIONS` of the period (see the module docstring); else None."""
    t = ca.SX.sym("t")
    p = ca.SX.sym("p", n_params)
    try:
        with warnings.catch_warnings():
            # CasADi announces once that numpy functions pass its symbols through
            warnings.simplefilter("ignore")
            traced = fun.fun(t) if fun.arity == 1 else fun.fun(t, p)
            expr = _expression_of(traced)
    except Exception:      # anything the callable does not support on a symbol
        return None
    if expr is None:
        return None
    f = ca.Function(name, [t, p], [expr])
    try:
        for frac in _CHECK_FRACTIONS:
            ti = frac * period
            want = fun(ti, p0).reshape(-1)
            got = np.asarray(f(ti, p0), dtype=float).reshape(-1)
            scale = max(float(np.abs(want).max()) if want.size else 0.0, 1e-300)
            if got.size != want.size or not np.all(np.abs(got - want) <= TRACE_RTOL * scale):
                return None
    except Exception:      # a value the callable cannot give (the checks run it)
        return None
    return f


def to_function(name: str, obj, context) -> ca.Function | PythonCoefficient:
    """``obj`` as a Function ``(t, p) -> value``, or a :class:`PythonCoefficient` where a
    Python callable does not trace.

    ``context``: ``time``, ``parameters`` (symbols or None), ``n_params``,
    ``parameter_values`` and ``period`` of the system being built.
    """
    n_params = context["n_params"]
    if isinstance(obj, ca.Function):
        if obj.n_in() == 1:
            t = ca.MX.sym("t")
            p = ca.MX.sym("p", n_params)
            return ca.Function(name, [t, p], [obj(t)])
        if obj.n_in() == 2:
            return obj
        raise ValueError(f"`{name}`: a CasADi Function must take (t) or (t, p), "
                         f"got {obj.n_in()} inputs")
    if _is_expr(obj):
        return _expression_function(name, obj, context)
    if callable(obj):
        py = PythonCoefficient(name, obj)
        traced = _trace(name, py, n_params, context["parameter_values"], context["period"])
        return py if traced is None else traced
    if isinstance(obj, ca.DM):
        obj = np.asarray(obj)
    expr = None
    if isinstance(obj, (list, tuple, np.ndarray)) and np.asarray(obj, dtype=object).dtype \
            == object and any(_is_expr(e) for e in np.asarray(obj, dtype=object).ravel()):
        expr = _expression_of(obj)      # a nested list with CasADi entries
    if expr is not None:
        return _expression_function(name, expr, context)
    value = real_array(name, obj)
    t = ca.SX.sym("t")
    p = ca.SX.sym("p", n_params)
    return ca.Function(name, [t, p], [ca.DM(np.atleast_1d(value) if value.ndim == 0
                                             else value)])


def _expression_function(name: str, obj, context) -> ca.Function:
    time, params, n_params = context["time"], context["parameters"], context["n_params"]
    symbols = ca.symvar(obj)
    psyms = [] if params is None else ca.symvar(params)
    free = [s for s in symbols if not any(ca.is_equal(s, q) for q in psyms)]
    if time is None:
        if len(free) > 1:
            raise ValueError(f"`{name}` depends on several symbols "
                             f"({', '.join(str(s) for s in free)}); pass `time=` to say "
                             f"which one is t, and `parameters=` for the others")
        time_sym = free[0] if free else type(obj).sym("t")
    else:
        time_sym = time
        extra = [s for s in free if not ca.is_equal(s, time_sym)]
        if extra:
            raise ValueError(f"`{name}` depends on symbols other than `time` and "
                             f"`parameters`: {[str(s) for s in extra]}")
    if isinstance(obj, ca.SX) != isinstance(time_sym, ca.SX) \
            or (params is not None and isinstance(params, ca.SX) != isinstance(obj, ca.SX)):
        kinds = {type(x).__name__ for x in (obj, time_sym, params) if x is not None}
        raise TypeError(f"`{name}`, `time` and `parameters` must all be SX or all MX, "
                        f"got {sorted(kinds)}")
    p_sym = params if params is not None else type(obj).sym("p", n_params)
    return ca.Function(name, [time_sym, p_sym], [obj])


def negated(name: str, fun):
    """Minus a coefficient made by :func:`to_function`."""
    if isinstance(fun, PythonCoefficient):
        return PythonCoefficient(name, fun.fun, negate=not fun.negate)
    sym = ca.SX if fun.is_a("SXFunction") else ca.MX
    t = sym.sym("t")
    p = sym.sym("p", fun.size1_in(1) * fun.size2_in(1))
    return ca.Function(name, [t, p], [-fun(t, p)])


def size_of(fun, p0: np.ndarray) -> tuple[int, ...]:
    """The shape of a coefficient's value (at ``t = 0`` for a Python callable)."""
    if isinstance(fun, ca.Function):
        return tuple(fun.size_out(0))
    return np.shape(fun(0.0, p0))


def period_of(value) -> float:
    period = value_of(value, "s", "time", "period")
    if not np.isfinite(period) or period <= 0:
        raise ValueError(f"`period` must be a finite time > 0, got {period:g} s")
    return period


def times_of(values, name: str):
    """A time or times (numbers in s, strings or pint quantities) as floats, or None."""
    if values is None:
        return None
    if isinstance(values, np.ndarray) and values.dtype != object:
        return values.astype(float)
    return np.array(values_of(values, "s", "time", name), dtype=float)


def n_parameters(coefficients, parameters, parameter_values) -> int:
    n = 0 if parameters is None else int(parameters.numel())
    for fun in coefficients:
        if isinstance(fun, ca.Function) and fun.n_in() == 2:
            n = max(n, int(fun.size1_in(1) * fun.size2_in(1)))
    if parameters is None and n == 0 and parameter_values is not None:
        n = int(np.asarray(parameter_values, dtype=float).size)   # for (t, p) callables
    return n


def evaluate_one(fun, key: str, t: float, p: np.ndarray, n: int) -> np.ndarray:
    """One coefficient at ``t``: a float array (a 1 x 1 matrix coefficient is that times
    the identity of size ``n``)."""
    if isinstance(fun, PythonCoefficient):
        value = fun(t, p)
    else:
        value = np.asarray(fun(t, p), dtype=float)
    if key != "F" and value.size == 1 and n > 1:
        value = value.reshape(()) * np.eye(n)
    return value


def sample_python(funs: dict, t: np.ndarray, p: np.ndarray, n: int):
    """``M, D, K`` (m, n, n) and ``F`` (m, n) at the times ``t``, sample by sample (the
    numpy backend); ``F`` zero when ``funs`` has none."""
    m = t.size
    out = {k: np.empty((m, n, n)) for k in ("M", "D", "K")}
    Fv = np.zeros((m, n))
    for i, ti in enumerate(t):
        for k in ("M", "D", "K"):
            out[k][i] = evaluate_one(funs[k], k, ti, p, n).reshape(n, n)
        if "F" in funs:
            Fv[i] = evaluate_one(funs["F"], "F", ti, p, n).reshape(n)
    return out["M"], out["D"], out["K"], Fv
