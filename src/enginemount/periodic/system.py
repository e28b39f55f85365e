"""Linear systems with time-periodic coefficients, of second or first order.

``M(t) q'' + D(t) q' + K(t) q = F(t)`` (:class:`PeriodicSystem`), or
``x' = A(t) x + f(t)`` (:meth:`PeriodicSystem.first_order`), all coefficients of period
``T``.

A :class:`PeriodicSystem` is the one object every analysis consumes. It has two
backends:

* ``casadi``: the coefficients are CasADi expressions or Functions of ``t`` and,
  optionally, of a parameter vector ``p``, or Python callables that trace into CasADi
  (:mod:`enginemount.periodic.building`). They are frozen once into a single
  Function ``coefficients(t, p) -> (M, D, K, F)``, which the Floquet engine steps and
  the optimiser can differentiate. It is sampled by the Function's
  :class:`~enginemount.periodic.sampling.CoefficientSampler` (:attr:`PeriodicSystem.sampler`),
  shared by every system built on the same Function
  (:meth:`PeriodicSystem.with_parameters`).
* ``numpy``: a coefficient is a Python callable that does not trace; evaluation is
  numeric, sample by sample.

A first-order system is held in the same form, ``M = I``, ``D = -A``, ``K = 0``,
``F = f``, with :attr:`PeriodicSystem.order` 1: its state is ``x`` itself (``n``
entries, where a second-order system has ``[q; q']``, ``2 n``), and every analysis
(the Floquet engine, the responses, the simulation) takes the first-order form of its
equations from ``order``.

Sampled values are :class:`~enginemount.periodic.coefficients.Coefficients`; the checks
of the samples are in :mod:`enginemount.periodic.checks`, those of the user's input in
:mod:`enginemount.periodic.validation`.
"""

from __future__ import annotations

import copy

import casadi as ca
import numpy as np

from enginemount.periodic.building import (
    evaluate_one,
    n_parameters,
    negated,
    parameter_names,
    period_of,
    sample_python,
    size_of,
    times_of,
    to_function,
)
from enginemount.periodic.checks import check_mass
from enginemount.periodic.coefficients import Coefficients, split_flat, state_matrices
from enginemount.periodic.grid import StepRun, check_breakpoints, step_runs
from enginemount.periodic.samples import sample_many
from enginemount.periodic.sampling import CoefficientSampler, sampler_for
from enginemount.periodic.validation import check_coefficients, check_forced, system_options

# check_forced is re-exported: scripts import it from here, where it was defined
__all__ = ["PeriodicSystem", "sample_many", "check_system", "check_forced"]

_KEYS = ("M", "D", "K", "F")


def check_system(system, name: str = "system"):
    """TypeError unless ``system`` is a :class:`PeriodicSystem`; returns it."""
    if isinstance(system, PeriodicSystem):
        return system
    hint = (": its `.system` is one" if isinstance(getattr(system, "system", None),
                                                   PeriodicSystem)
            else ": build one first, e.g. PeriodicSystem(M, D, K, period=T) or "
                 "PeriodicSystem.first_order(A, period=T)" if callable(system) else "")
    raise TypeError(f"`{name}` must be a PeriodicSystem, got {type(system).__name__}{hint}")


class PeriodicSystem:
    """``M(t) q'' + D(t) q' + K(t) q = F(t)`` with coefficients of period ``period``.

    Parameters
    ----------
    M, D, K : number, array_like, callable, CasADi expression or casadi.Function
        Coefficient matrices, each (n, n) (a number is that times the identity). A
        callable takes ``t`` (s), or ``(t, p)``, and returns an array; a CasADi
        expression depends on the symbol ``time`` (and on ``parameters``); a Function
        takes ``(t)`` or ``(t, p)``; an array is constant. Real values only.
    period : float, str or pint quantity
        Period ``T`` of the coefficients, s (``"20 ms"`` is read with its unit). Must be
        > 0. Each coefficient is checked to be periodic with it at a few times.
    F : same kinds as above, optional
        Forcing, shape (n,). None: no forcing (its periodic response is zero and is
        refused).

    Other Parameters
    ----------------
    **options
        Keyword-only, with the names and defaults of
        :data:`~enginemount.periodic.validation.SYSTEM_OPTIONS` (another name is a
        TypeError): ``time``, ``parameters``, ``parameter_values``, ``name`` and
        ``breakpoints``, as follows.
    time : casadi.SX or casadi.MX, optional
        The time symbol used in expression coefficients. Needed only when an
        expression has several free symbols.
    parameters : casadi.SX or casadi.MX, optional
        Parameter symbols ``p`` of expression or ``(t, p)`` Function coefficients;
        their names are :attr:`parameter_names` (``p[0]``, ... where they have none).
    parameter_values : array_like, optional
        Numeric value of ``p``; defaults to zeros.
    name : str, optional
        Label used in messages and plots.
    breakpoints : sequence of float (s), optional
        Times (taken modulo the period) where a coefficient jumps or kinks, e.g. the
        switching times of a square wave. Every step grid of the Floquet engine and of
        the forced response is aligned to them, so that each step sees smooth
        coefficients and the method keeps its order. Breakpoints that are not declared
        are searched for by :func:`~enginemount.monodromy.driver.floquet` when the step
        control sees the coefficients converge at low order.

    Raises
    ------
    ValueError
        For a wrong shape, a coefficient that is not periodic with ``period``, or a mass
        matrix that is not positive definite at a check time (one line naming the
        argument).
    TypeError
        For a complex or non-numeric coefficient, or an option that is not one.

    Examples
    --------
    The Mathieu equation ``x'' + (a - 2 q cos 2t) x = 0`` (period pi):

    >>> import numpy as np, casadi as ca
    >>> t = ca.SX.sym("t")
    >>> mathieu = PeriodicSystem(M=1.0, D=0.0, K=2.0 - 2 * 0.5 * ca.cos(2 * t),
    ...                          period=np.pi, time=t)
    >>> mathieu.n, mathieu.order, mathieu.states, mathieu.backend
    (1, 2, 2, 'casadi')
    """

    #: 2: ``M q'' + D q' + K q = F``; 1: ``x' = A x + f`` (:meth:`first_order`).
    order: int = 2
    #: False when built without forcing.
    forced: bool = True

    def __init__(self, M, D, K, period: float, F=None, **options):
        self._setup({"M": M, "D": D, "K": K, "F": F}, period,
                    system_options("PeriodicSystem", options), 2)
        check_coefficients(self, {k: k for k in _KEYS if k != "F" or F is not None})

    @classmethod
    def first_order(cls, A, f=None, period=None, **options) -> PeriodicSystem:
        """``x' = A(t) x + f(t)``, ``A`` of period ``period``.

        Parameters
        ----------
        A : same kinds as the coefficients of :class:`PeriodicSystem`
            The (n, n) matrix of the homogeneous system (a number for ``n = 1``).
        f : same kinds, optional
            Forcing, shape (n,). None: no forcing.
        period, **options
            As for :class:`PeriodicSystem` (``time``, ``parameters``,
            ``parameter_values``, ``name``, ``breakpoints``).

        Returns
        -------
        PeriodicSystem
            With :attr:`order` 1 and :attr:`states` ``n``: the Floquet multipliers are the
            ``n`` eigenvalues of the monodromy of ``x``, responses and simulations give
            ``x`` (as ``q``) and ``x'`` (as ``qdot``).

        Examples
        --------
        ``x' = (cos t) x`` has the monodromy ``exp(integral of cos t over 2 pi) = 1``:

        >>> import numpy as np
        >>> from enginemount import floquet
        >>> s = PeriodicSystem.first_order(lambda t: np.cos(t), period=2 * np.pi)
        >>> round(float(floquet(s).multipliers[0].real), 12), s.backend
        (1.0, 'casadi')
        """
        if period is None:
            raise TypeError("`period` is required: first_order(A, f=None, period=T)")
        self = cls.__new__(cls)
        self._setup({"A": A, "F": f}, period, system_options("first_order", options), 1)
        check_coefficients(self, {"D": "A", **({"F": "f"} if f is not None else {})})
        return self

    # ------------------------------------------------------------------ build
    def _setup(self, raw: dict, period, options: dict, order: int) -> None:
        """Build the coefficients from the user's ``raw`` ones (module docstring)."""
        self.period = period_of(period)
        self.name = options["name"]
        self.order = order
        self.breakpoints = check_breakpoints(times_of(options["breakpoints"], "breakpoints"),
                                             self.period)
        given = [v for k, v in raw.items() if k != "F"]
        n_params = n_parameters(given, options["parameters"], options["parameter_values"])
        self._n_params = n_params
        self.parameter_names = parameter_names(options["parameters"], n_params)
        pv = options["parameter_values"]
        pv = np.zeros(n_params) if pv is None else np.asarray(pv, dtype=float).reshape(-1)
        if pv.size != n_params:
            raise ValueError(f"`parameter_values` has {pv.size} entries, the parameters "
                             f"have {n_params}")
        self.parameter_values = pv
        context = {"time": options["time"], "parameters": options["parameters"],
                   "n_params": n_params, "parameter_values": pv, "period": self.period}
        funs = {k: to_function("f" if (k == "F" and order == 1) else k, v, context)
                for k, v in raw.items() if v is not None}
        if order == 1:
            n = self._size({"A": funs["A"]}, pv)
            funs["D"] = negated("A", funs.pop("A"))
            funs["M"] = to_function("M", np.eye(n), context)
            funs["K"] = to_function("K", np.zeros((n, n)), context)
        self.forced = raw.get("F") is not None
        self.n = self._size({k: funs[k] for k in ("M", "D", "K")}, pv)
        self._funs = funs
        if all(isinstance(f, ca.Function) for f in funs.values()):
            self.backend = "casadi"
            self._build_casadi(funs)
        else:
            self.backend = "numpy"
        self._check_shapes()

    @staticmethod
    def _size(funs: dict, p0) -> int:
        """``n``: the largest first dimension of the matrix coefficients (a 1 x 1 one is a
        multiple of the identity)."""
        sizes = {k: size_of(f, p0) for k, f in funs.items()}
        return max([1] + [int(sh[0]) for sh in sizes.values() if len(sh) >= 1])

    def _build_casadi(self, funs):
        t = ca.MX.sym("t")
        p = ca.MX.sym("p", self._n_params)
        n = self.n
        out = [funs[k](t, p) for k in ("M", "D", "K")]
        out = [o * ca.MX.eye(n) if o.shape == (1, 1) and n > 1 else o for o in out]
        if "F" in funs:
            Fx = funs["F"](t, p)
            if Fx.numel() != n or min(Fx.shape) != 1:
                name = "f" if self.order == 1 else "F"
                raise ValueError(f"`{name}` must be of shape ({n},), got {Fx.shape}")
            out.append(ca.reshape(Fx, n, 1))
        else:
            out.append(ca.MX.zeros(n, 1))
        for k, o in zip(("M", "D", "K"), out, strict=False):
            if o.shape != (n, n):
                raise ValueError(f"`{self._user_name(k)}` must be of shape ({n}, {n}), got "
                                 f"{o.shape}")
        fun = ca.Function("coefficients", [t, p], out, ["t", "p"], ["M", "D", "K", "F"])
        try:
            fun = fun.expand()
        except RuntimeError:
            pass
        self.coefficients = fun

    def _user_name(self, key: str) -> str:
        if self.order == 1:
            return {"D": "A", "F": "f"}.get(key, key)
        return key

    @classmethod
    def from_function(cls, coefficients: ca.Function, period: float, parameter_values,
                      name: str = "system", breakpoints=None,
                      order: int = 2) -> PeriodicSystem:
        """Wrap a Function ``(t, p) -> (M, D, K, F)`` without rebuilding it.

        Many systems that differ only in ``p`` (a sweep) share one Function, so they
        share its sampler and the Floquet engine builds their step map once. ``order``
        1: a first-order system, ``M = I``, ``D = -A``, ``K = 0``, ``F = f``. Not
        checked (a model checks its own systems).
        """
        self = cls.__new__(cls)
        self.period, self.name, self.order = period_of(period), name, int(order)
        self.breakpoints = check_breakpoints(times_of(breakpoints, "breakpoints"),
                                             self.period)
        self.backend, self.coefficients = "casadi", coefficients
        self.parameter_values = np.asarray(parameter_values, dtype=float).reshape(-1)
        self._n_params = self.parameter_values.size
        self.parameter_names = parameter_names(None, self._n_params)
        self.n = coefficients.size1_out(0)
        self._funs = None
        self._check_shapes()
        return self

    def with_parameters(self, parameter_values, period=None) -> PeriodicSystem:
        """This system at other parameter values (and ``period``, s, if given), sharing
        its coefficients (their Function, sampler and compiled twin: a family of systems
        in one batch of :func:`~enginemount.monodromy.driver.floquet_many`). Not checked
        again."""
        pv = np.asarray(parameter_values, dtype=float).reshape(-1)
        if pv.size != self._n_params:
            raise ValueError(f"`parameter_values` has {pv.size} entries, the parameters "
                             f"have {self._n_params}")
        other = copy.copy(self)
        other.parameter_values = pv
        other.__dict__.pop("_constants", None)
        if period is not None:
            other.period = period_of(period)
            other.breakpoints = check_breakpoints(self.breakpoints, other.period)
        return other

    def _check_shapes(self):
        n = self.n
        for i, key in enumerate(_KEYS):
            if self.backend == "casadi":
                shape = tuple(self.coefficients.size_out(i))
            elif key == "F" and "F" not in self._funs:
                shape = (n,)
            else:
                shape = np.shape(self._eval_one(key, 0.0))
            want = (n,) if key == "F" else (n, n)
            ok = (shape == want or (key == "F" and shape in ((n, 1), (1, n)))
                  or (self.backend == "numpy" and int(np.prod(shape)) == 1
                      and (n == 1 or key != "F")))
            if not ok:
                raise ValueError(f"`{self._user_name(key)}` must be of shape {want}, got "
                                 f"{shape}")

    @property
    def states(self) -> int:
        """Entries of the state: ``2 n`` (``[q; q']``), or ``n`` for a first-order
        system."""
        return self.n if self.order == 1 else 2 * self.n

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
        return evaluate_one(self._funs[key], key, t, self.parameter_values, self.n)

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
        n = self.n
        if self.backend == "casadi":
            sampler = self.sampler
            return split_flat(sampler.sample_flat(t, self.parameter_values,
                                                  self.constant_row()), n, t)
        return Coefficients(t, *sample_python(self._funs, t, self.parameter_values, n))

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
        """First-order form ``X' = P(t) X``: ``X = [q; q']``, or ``x`` for a first-order
        system.

        Returns
        -------
        ndarray, shape (m, states, states)
            ``P = [[0, I], [-M^-1 K, -M^-1 D]]`` at each time, or ``A`` (first order).
        """
        c = self.evaluate(t)
        check_mass(c)
        return state_matrices(c, self.order)

    def __repr__(self) -> str:
        kind = "" if self.order == 2 else ", order=1"
        return (f"PeriodicSystem(name={self.name!r}, n={self.n}{kind}, "
                f"period={self.period:.6g} s, backend={self.backend!r})")
