"""Sweeps and charts of a user's family of periodic systems (issue 27, item 3):
:func:`sweep` over one parameter, :func:`chart` over two.

A family (:mod:`.family_inputs`) is a callable of named parameters returning a
:class:`~enginemount.periodic.system.PeriodicSystem`, or a system with free parameters.
Its grid goes to the run's executor as the engine's sweeps do
(:func:`~enginemount.execution.points.run_points`: chunks of
:func:`~enginemount.monodromy.driver.floquet_many`, local processes by default, this
process alone with ``workers=1``), and the unstable intervals are refined by the
engine's own tongue-by-tongue refinement (:class:`~.refine.SeriesRefinement`, every
round of every row one batch on the same executor):

* the branches are the frequencies of the averaged system at each value
  (:func:`~.rounds.branch_frequencies`), and each resonance ``nu_p + nu_q = k / T`` is
  followed by its own growth, so a stable value between two close tongues stays stable;
* the coordinate searched along is the swept parameter itself, the frequency of the
  coefficients ``1 / T`` at each value (``frequency=`` of the refinement) may depend on
  it;
* for a second-order family the signs of the frequencies come from the Krein quantities
  of the monodromy with ``M`` and ``D`` at ``t = 0`` (:func:`~.branches.krein_signatures`);
  a first-order family takes each multiplier's nearest branch.

A chart is a sweep along ``x`` at every ``y``: each row is one series of the refinement,
all rows advanced together, and the refined edges of the rows are points of the
transition curves (the Ince-Strutt diagram of Mathieu's equation in
docs/general-systems.md, checked against ``scipy.special.mathieu_a`` / ``mathieu_b``).

Families have no rigid-body modes and no engine speed, so a few choices differ from the
engine's sweeps (documented in docs/general-systems.md): a tongue between grid values
is kept from a peak growth ``j - 1`` of :data:`MIN_GROWTH` (undamped textbook families
have tongues of every order, the narrow ones weak), orders ``k`` up to :data:`MAX_ORDER`,
and a system with no oscillating branch (a scalar first-order system, say) has the runs
of unstable grid values as its intervals, unrefined.
"""

from __future__ import annotations

import pickle
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from enginemount.execution.chunks import model_ref
from enginemount.execution.context import RunContext
from enginemount.execution.evaluate import evaluate_points
from enginemount.execution.points import LocalExecutor, Task, executor_for, run_points
from enginemount.monodromy.driver import check_accuracy
from enginemount.stability.branches import krein_signatures
from enginemount.stability.family_inputs import axis_values, family_model
from enginemount.stability.family_results import FamilyChart, FamilySweep
from enginemount.stability.refine import RefineOptions, SeriesRefinement, refine_all
from enginemount.stability.rounds import branch_frequencies

__all__ = ["sweep", "chart", "FamilySweep", "FamilyChart", "MIN_GROWTH", "MAX_ORDER"]

#: Peak growth ``j - 1`` from which a tongue found between grid values is kept.
MIN_GROWTH = 1e-6
#: Highest order ``k`` of the resonances searched between grid values.
MAX_ORDER = 10
#: Extra Floquet points the refinement of one row may take.
BUDGET = 2000
#: Values at which the averaged system's frequencies are computed (interpolated between).
NODES = 41


@dataclass(frozen=True)
class _Scan:
    """What a sweep (one row) or a chart (``ny`` rows) computed."""

    j: np.ndarray
    err: np.ndarray
    mult: np.ndarray
    conv: np.ndarray
    refined: tuple


def _row(model, s_values: dict, xname: str):
    """``values_at(x)``, ``system_at(x)`` and ``frequency(x)`` of one row."""
    def values_at(x):
        return model.at(**s_values, **{xname: x})

    def system_at(x):
        return model.system(values_at(x))

    return values_at, system_at, lambda x: 1.0 / system_at(x).period


def _spectrum(system_at):
    """The Krein quantities of results' monodromies, with ``M`` and ``D`` at t = 0 of each
    value's system (:func:`~.branches.krein_signatures`)."""
    def at(xs, results):
        if not len(results):
            return []
        c = [system_at(x).evaluate(np.zeros(1)) for x in xs]
        M0, D0 = np.stack([ci.M[0] for ci in c]), np.stack([ci.D[0] for ci in c])
        w, kappa = krein_signatures(np.stack([r.monodromy for r in results]), M0, D0)
        return list(zip(w, kappa, strict=True))

    return at


def _scan(model, xname, xs, rows: list[dict], task: Task, tolerance, ex, context) -> _Scan:
    """The grid ``rows x xs`` on ``ex``, then every row's refinement in batched rounds."""
    funs = [_row(model, r, xname) for r in rows]
    first = funs[0][1](float(xs[0]))           # the family's own errors, here, at once
    second = first.order == 2
    task = Task(task.accuracy, task.steps, task.method, keep_monodromy=second)
    values = [vat(x) for vat, _, _ in funs for x in xs]
    res = evaluate_points(model, values, task, context, desc="family")
    shape = (len(rows), xs.size)
    mult = np.stack([r.multipliers for r in res]).reshape(*shape, -1)
    err = np.array([r.error_estimate for r in res]).reshape(shape)
    conv = np.array([r.converged for r in res]).reshape(shape)
    options = RefineOptions(edge_tolerance_hz=tolerance, budget=BUDGET, min_growth=MIN_GROWTH,
                            max_order=MAX_ORDER)
    series = []
    for s, (_, system_at, frequency) in enumerate(funs):
        modes, predicted = branch_frequencies(system_at, xs, None, NODES)
        grid = res[s * xs.size:(s + 1) * xs.size]
        series.append(SeriesRefinement(
            xs, grid if second else [r.multipliers for r in grid], err[s],
            np.sort(modes), predicted=predicted[:, np.argsort(modes)],
            spectrum=_spectrum(system_at) if second else None, options=options,
            frequency=frequency))

    def evaluate(asks):
        return run_points(model, [funs[s][0](x) for s, x in asks], task, executor=ex)

    refined = tuple(refine_all(series, evaluate))
    return _Scan(np.abs(mult).max(axis=-1), err, mult, conv, refined)


def _tolerance(tolerance, xs: np.ndarray) -> float:
    """The edge tolerance: given (> 0), or 1e-6 of the span of ``xs``."""
    if tolerance is None:
        span = float(xs[-1] - xs[0]) if xs.size > 1 else max(abs(float(xs[0])), 1.0)
        return 1e-6 * span
    if isinstance(tolerance, bool) or not isinstance(tolerance, int | float) \
            or not tolerance > 0:
        raise ValueError(f"`tolerance` must be a number > 0, got {tolerance!r}")
    return float(tolerance)


def _check_pickles(model) -> None:
    """A family sent to another executor's workers must pickle (its pickle is made once,
    here, and kept for the chunks: :func:`~enginemount.execution.chunks.model_ref`)."""
    try:
        model_ref(model, payload=True)
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        raise TypeError(f"`executor`: the family must pickle to reach its workers (a "
                        f"module-level function, not a lambda or a local function): "
                        f"{exc}") from None


def _run(model, xname, xs, rows, accuracy, tolerance: float, executor, workers) -> _Scan:
    check_accuracy(accuracy)
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"`workers` must be a whole number >= 1, got {workers!r}")
    if executor is not None and not isinstance(executor, Executor):
        raise TypeError(f"`executor` must be a concurrent.futures.Executor, got "
                        f"{type(executor).__name__}")
    if executor is not None and not isinstance(executor, LocalExecutor):
        _check_pickles(model)
    ex = executor_for(workers) if executor is None else executor
    context = RunContext(executor=ex, progress=False)
    try:
        return _scan(model, xname, xs, rows, Task(float(accuracy)), tolerance, ex, context)
    except (pickle.PicklingError, AttributeError) as exc:
        if "pickle" not in str(exc):
            raise
        # a LocalExecutor already running when the family was made: its workers need
        # the family's pickle too
        raise TypeError(f"`executor`: the family must pickle to reach its workers (a "
                        f"module-level function, not a lambda or a local function): "
                        f"{exc}") from None
    finally:
        if executor is None:
            ex.shutdown()
        model.forget()


def sweep(family, parameter: str, values, fixed=None, *, accuracy: float = 1e-8,
          tolerance: float | None = None, executor: Executor | None = None,
          workers: int | None = None) -> FamilySweep:
    """The instability factor of ``family`` over ``values`` of ``parameter``, and its
    unstable intervals refined tongue by tongue.

    Parameters
    ----------
    family : callable or PeriodicSystem
        A callable of named parameters returning a
        :class:`~enginemount.periodic.system.PeriodicSystem` (``def mathieu(a, q):
        ...``), or a system with parameters (named ``"p[0]"``, ``"p[1]"``, ...).
    parameter : str
        The parameter swept.
    values : array_like
        Its values (sorted; repeats dropped).
    fixed : mapping, optional
        Values of the other parameters (those without a default must be given).
    accuracy : float
        Requested accuracy of the multipliers at every point
        (:func:`~enginemount.monodromy.driver.floquet_many`).
    tolerance : float, optional
        Edge tolerance of the unstable intervals, in the parameter's unit (default 1e-6
        of the span of ``values``).
    executor : concurrent.futures.Executor, optional
        Where the points run (a process pool, Dask's ``client.get_executor()``); the
        family must then pickle (a module-level function). Default: local processes.
    workers : int, optional
        Local processes when no executor is given (default all cores; 1: this process).

    Returns
    -------
    FamilySweep

    Examples
    --------
    >>> import numpy as np
    >>> from enginemount import PeriodicSystem
    >>> def mathieu(a, q):
    ...     return PeriodicSystem(1.0, 0.0, lambda t: a - 2 * q * np.cos(2 * t), period=np.pi)
    >>> s = sweep(mathieu, "a", np.linspace(0.5, 1.5, 6), {"q": 0.3}, workers=1)
    >>> [(round(lo, 5), round(hi, 5)) for lo, hi, _ in s.intervals]
    [(0.68917, 1.28832)]

    (edges to 1e-6 of the span: scipy's ``mathieu_b(1, 0.3)`` = 0.6891659,
    ``mathieu_a(1, 0.3)`` = 1.2883236.)
    """
    if not isinstance(parameter, str):
        raise TypeError(f"`parameter` must be a parameter name (a string), got "
                        f"{type(parameter).__name__}")
    model = family_model(family, {parameter: "parameter"}, fixed)
    xs = axis_values(values, "values", parameter)
    tol = _tolerance(tolerance, xs)
    scan = _run(model, parameter, xs, [{}], accuracy, tol, executor, workers)
    r = scan.refined[0]
    return FamilySweep(parameter, xs, dict(fixed or {}), scan.j[0], scan.err[0], scan.mult[0],
                       scan.conv[0], scan.j[0] > 1 + np.maximum(scan.err[0], 1e-10),
                       r.intervals, r, tol)


def _axis(arg, argument: str):
    if not (isinstance(arg, tuple | list) and len(arg) == 2):
        raise TypeError(f"`{argument}` must be a pair (name, values), got "
                        f"{type(arg).__name__}")
    name, values = arg
    if not isinstance(name, str):
        raise TypeError(f"`{argument}`: the parameter must be named by a string, got "
                        f"{type(name).__name__}")
    return name, axis_values(values, argument, name)


def chart(family, x, y, fixed=None, *, accuracy: float = 1e-8,
          tolerance: float | None = None, executor: Executor | None = None,
          workers: int | None = None) -> FamilyChart:
    """The instability factor of ``family`` over the plane ``x = (name, values)`` by
    ``y = (name, values)``; at every ``y``, the unstable intervals in ``x`` refined
    tongue by tongue, as :func:`sweep` does (all rows in one batch per round).

    Parameters are those of :func:`sweep`; ``tolerance`` is in the unit of ``x`` (default
    1e-6 of its span). Returns a :class:`FamilyChart`, whose ``edges()`` are points of
    the transition curves.
    """
    (xname, xs), (yname, ys) = _axis(x, "x"), _axis(y, "y")
    if xname == yname:
        raise ValueError(f"`y`: the parameter must differ from x's ({xname!r})")
    model = family_model(family, {xname: "x", yname: "y"}, fixed)
    tol = _tolerance(tolerance, xs)
    scan = _run(model, xname, xs, [{yname: float(v)} for v in ys], accuracy, tol,
                executor, workers)
    return FamilyChart(xname, xs, yname, ys, dict(fixed or {}), scan.j, scan.err, scan.mult,
                       scan.conv, scan.j > 1 + np.maximum(scan.err, 1e-10),
                       tuple(r.intervals for r in scan.refined), scan.refined, tol)
