"""Floquet multipliers of a :class:`~enginemount.periodic.system.PeriodicSystem`.

The monodromy matrix ``X(T)`` is integrated by the integrator named by ``method``
(:mod:`enginemount.monodromy.integrators`): ``"gauss<order>"``, Gauss-Legendre
collocation (``"gauss16"`` is the default), ``"rk4"``, classical RK4 (the paper's
method), or ``"hill"``, Hill's method (a cross-check). The number of steps is chosen
for a requested accuracy on the multipliers by the step ladder of
:mod:`enginemount.monodromy.ladder`; every level of every system is asked of the
integrator, so :func:`floquet` and :func:`floquet_many` are one loop for all of them.

Every result also carries the Liouville residual
``|det X(T) - exp(integral of tr P over [0, T])|``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from enginemount.errors import ModelError
from enginemount.monodromy.integrators import DEFAULT_METHOD, MAX_STEPS, integrator_for
from enginemount.monodromy.ladder import (
    LevelChanges,
    initial_steps,
    initial_steps_many,
    step_ladder,
)
from enginemount.monodromy.result import FloquetResult, multiplier_orders, sort_multipliers
from enginemount.monodromy.smoothness import find_breaks
from enginemount.monodromy.spectra import conditioning_error, match_multipliers
from enginemount.periodic.system import PeriodicSystem, check_system

__all__ = ["floquet", "floquet_many"]


def check_accuracy(accuracy: float) -> None:
    """TypeError unless ``accuracy`` is a number, ValueError unless it is finite and > 0."""
    try:
        value = float(accuracy)
    except (TypeError, ValueError):
        raise TypeError(f"`accuracy` must be a number, got {accuracy!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"`accuracy` must be > 0, got {accuracy}")


def floquet(system: PeriodicSystem, accuracy: float = 1e-8, steps: int | None = None,
            kernel: str = "numpy", max_steps: int = MAX_STEPS,
            extrapolate: bool = False, method=DEFAULT_METHOD) -> FloquetResult:
    """Floquet multipliers of ``system`` from its monodromy matrix.

    Parameters
    ----------
    system : PeriodicSystem
    accuracy : float
        Requested absolute accuracy of the multipliers (ignored if ``steps`` given).
    steps : int, optional
        Fix the steps per period (harmonics for ``"hill"``). The error is still
        estimated, from a second integration with ``2 * steps``.
    kernel : {"numpy", "casadi"}
        RK4 step-matrix kernel, see
        :func:`~enginemount.monodromy.integrators.rk4.monodromy_rk4` (method ``"rk4"``
        only).
    max_steps : int
        Limit of the automatic selection.
    method : str or integrator
        ``"rk4"``: classical RK4 (the paper's method).
        ``"gauss<2s>"``: ``s``-stage Gauss-Legendre of order ``2s``, A-stable and
        symplectic (undamped Lagrangian systems keep their multipliers on the circle),
        see :mod:`enginemount.monodromy.integrators.gauss`; ``"gauss16"`` needs about
        300 times fewer steps than RK4 at 1e-8 on the engine at low speed. Successive
        step counts grow by ``min(2, 10^(3/order))`` for high orders.
        ``"hill"``: Hill's method (:mod:`enginemount.monodromy.integrators.hill`), a
        cross-check without a monodromy matrix. Or an integrator instance, e.g.
        ``GaussLegendre(16, split_dofs=False)``.
    extrapolate : bool
        Report the multipliers of the Richardson-extrapolated monodromy
        ``(16 X_2N - X_N) / 15`` (error O(h^5) instead of O(h^4); 2 to 4 times fewer
        steps at 1e-8 on the engine model). The error estimate is then the full difference
        between two successive extrapolations (no division), and ``monodromy`` is the
        extrapolated matrix. Automatic step selection and RK4 only.

    Returns
    -------
    FloquetResult

    Examples
    --------
    Undamped oscillator ``q'' + q = 0`` over ``T = 1``: multipliers ``exp(+-i)``.

    >>> import numpy as np
    >>> from enginemount import PeriodicSystem, floquet
    >>> r = floquet(PeriodicSystem(M=1.0, D=0.0, K=1.0, period=1.0))
    >>> np.allclose(sorted(r.multipliers, key=np.imag), [np.exp(-1j), np.exp(1j)])
    True
    >>> r.stability
    'marginally stable'
    """
    check_system(system)
    check_accuracy(accuracy)
    integrator = integrator_for(method)
    if extrapolate and not integrator.richardson:
        raise ValueError("`extrapolate` applies to method 'rk4' only")
    integrator = integrator.with_kernel(kernel)

    if steps is not None:
        steps = int(steps)
        if steps < 1:
            raise ValueError(f"`steps` must be >= 1, got {steps}")
        lv, check = integrator.levels([system, system],
                                      [steps, integrator.check_steps(steps)], [True, False])
        b = lv.multipliers
        err = integrator.fixed_error(float(np.abs(match_multipliers(b, check.multipliers)
                                                  - b).max()))
        tr = integrator.trace_integrals([system], [lv.trace])[0]
        err = max(err, lv.floor)
        return _assemble(system, _Computed(lv.X, tr, b, lv.steps, err, True), None,
                         integrator.name)

    if extrapolate:
        return _extrapolated(system, accuracy, integrator, max_steps)
    return _run([system], accuracy, integrator, max_steps)[0]


def floquet_many(systems, accuracy: float = 1e-8, method=DEFAULT_METHOD,
                 max_steps: int = MAX_STEPS,
                 keep_monodromy: bool = True) -> list[FloquetResult]:
    """:func:`floquet` (automatic steps) for many systems at once.

    Every point runs its own step ladder
    (:func:`~enginemount.monodromy.ladder.step_ladder`), and the levels that all points
    need next are computed together by the integrator
    (:meth:`~enginemount.monodromy.integrators.base.Integrator.levels`: for
    Gauss-Legendre one batched
    :func:`~enginemount.monodromy.integrators.gauss.monodromy_gauss_many` call and one
    batched eigenvalue call): the per-call overhead that dominates a fast point is paid
    once per round instead of once per point. Each point's result does not depend on the
    other points (tested), and ``floquet(s)`` is ``floquet_many([s])[0]``. Systems of
    different sizes or orders may be mixed: each kind is one batch.
    ``keep_monodromy=False``: the results' ``monodromy`` is None (everything else the
    same). When a point fails (a singular mass matrix, say), the points are rerun one by
    one so that the first failing point raises its own message.
    """
    systems = [check_system(sy, f"systems[{g}]") for g, sy in enumerate(_listed(systems))]
    check_accuracy(accuracy)
    integrator = integrator_for(method)
    shapes: dict[tuple, list[int]] = {}
    for g, sy in enumerate(systems):
        shapes.setdefault((sy.n, sy.order), []).append(g)
    out: list = [None] * len(systems)
    for members in shapes.values():        # one batch per size and order
        part = [systems[g] for g in members]
        for g, r in zip(members, _run_or_name(part, accuracy, integrator, max_steps,
                                              keep_monodromy), strict=True):
            out[g] = r
    return out


def _listed(systems) -> list:
    if isinstance(systems, PeriodicSystem) or not hasattr(systems, "__iter__"):
        raise TypeError(f"`systems` must be a sequence of PeriodicSystem, got "
                        f"{type(systems).__name__} (for one system, call floquet)")
    return list(systems)


def _run_or_name(systems, accuracy, integrator, max_steps, keep_monodromy):
    """:func:`_run`; when a point fails, the points one by one, so that the first failing
    point raises its own message."""
    if len(systems) > 1:
        try:
            return _run(systems, accuracy, integrator, max_steps, keep_monodromy)
        except ModelError:
            pass       # find the failing point and raise its own message, below
        return [_run([sy], accuracy, integrator, max_steps, keep_monodromy)[0]
                for sy in systems]
    return _run(systems, accuracy, integrator, max_steps, keep_monodromy)


def _ladders(systems, accuracy, integrator, max_steps) -> list:
    """The step ladders of ``systems``, level by level, all levels of one round computed
    by one :meth:`~enginemount.monodromy.integrators.base.Integrator.levels` call:
    one :class:`~enginemount.monodromy.ladder.Outcome` per system."""
    fine = initial_steps_many(systems, accuracy, method=integrator)
    top = integrator.max_level(max_steps)
    changes = LevelChanges()
    ladders = [step_ladder(accuracy, integrator, top, int(f), changes) for f in fine]
    done: list = [None] * len(systems)
    pending = {g: next(lad) for g, lad in enumerate(ladders)}
    last: dict = {}
    first = True
    while pending:
        idx = list(pending)
        levels = integrator.levels([systems[g] for g in idx],
                                   [pending[g][0] for g in idx],
                                   [pending[g][1] for g in idx], check=first)
        first = False
        known = [k for k, g in enumerate(idx) if g in last]
        changes.record([last[idx[k]] for k in known], [levels[k] for k in known])
        for g, level in zip(idx, levels, strict=True):
            last[g] = level
            try:
                pending[g] = ladders[g].send(level)
            except StopIteration as stop:
                done[g] = stop.value
                del pending[g]
    return done


#: Rounds of the search for undeclared breakpoints (each may add several).
BREAK_ROUNDS = 3


def _run(systems, accuracy, integrator, max_steps, keep_monodromy=True):
    """The ladders of ``systems``; a system whose coefficients turn out rough on the
    step grid has its breaks located (:func:`~enginemount.monodromy.smoothness.
    find_breaks`) and its ladder run again with the steps aligned to them, at most
    :data:`BREAK_ROUNDS` times."""
    if not systems:
        return []
    systems = list(systems)
    found: list[tuple] = [() for _ in systems]
    outcomes = _ladders(systems, accuracy, integrator, max_steps)
    for _ in range(BREAK_ROUNDS):
        rough = [g for g, o in enumerate(outcomes) if o.status == "rough"]
        retry = []
        for g in rough:
            new = find_breaks(systems[g], outcomes[g].level.steps, integrator.nodes)
            if new:
                systems[g] = systems[g].with_breakpoints(new)
                found[g] = found[g] + new
                retry.append(g)
        if not retry:
            break
        again = _ladders([systems[g] for g in retry], accuracy, integrator, max_steps)
        for g, o in zip(retry, again, strict=True):
            outcomes[g] = o
    traces = [o.level.trace for o in outcomes]
    integrals = integrator.trace_integrals(systems, traces)
    # the canonical order and det X of all points at once (one size here: see floquet_many)
    b = np.array([o.level.multipliers for o in outcomes])
    b = np.take_along_axis(b, multiplier_orders(b), axis=1)
    dets = _determinants([o.level for o in outcomes], b)
    asked = _Asked(accuracy, integrator.name, keep_monodromy, max_steps)
    return [_result(sy, o, asked, tr, f, (bg, d))
            for sy, o, tr, f, bg, d in zip(systems, outcomes, integrals, found, b, dets,
                                           strict=True)]


def _determinants(levels, b: np.ndarray) -> np.ndarray:
    """``det X(T)`` of each level: batched, or the product of the multipliers where
    there is no monodromy (Hill's method)."""
    out = np.prod(b, axis=1).real
    have = [g for g, lv in enumerate(levels) if lv.X is not None]
    if have:
        with np.errstate(over="ignore", invalid="ignore"):
            out[have] = np.linalg.det(np.array([levels[g].X for g in have]))
    return out


def _extrapolated(system, accuracy, integrator, max_steps) -> FloquetResult:
    """Richardson extrapolation of successive RK4 monodromy matrices (see ``floquet``)."""
    N = max(4, initial_steps(system, accuracy ** 0.8) // 4)
    X_c, _, _ = integrator.single(system, N)
    X_m, _, _ = integrator.single(system, 2 * N)
    E_prev = (16 * X_m - X_c) / 15
    b_prev = np.linalg.eigvals(E_prev)
    N *= 2
    while True:
        X_f, tr_f, _ = integrator.single(system, 2 * N)
        E = (16 * X_f - X_m) / 15
        b = np.linalg.eigvals(E)
        err = float(np.abs(match_multipliers(b_prev, b) - b_prev).max())
        N *= 2
        if err <= accuracy or 2 * N > max_steps:
            converged = err <= accuracy
            err = max(err, conditioning_error(E, N))
            return _assemble(system, _Computed(E, tr_f, b, N, err, converged), accuracy,
                             integrator.name)
        X_m, b_prev = X_f, b


def _message(outcome, accuracy, err, max_steps, found) -> str:
    """What the caller should know about how the result was reached."""
    parts = []
    if found:
        times = ", ".join(f"{t:.6g}" for t in found)
        parts.append(f"the coefficients jump or kink at t = {times} s: the steps were "
                     f"aligned to these breakpoints (declare `breakpoints` to skip the "
                     f"search)")
    status = outcome.status
    if status == "floor" and err > accuracy:
        parts.append(f"round-off floor: the multipliers are resolved to {err:.2g}, not "
                     f"to the accuracy {accuracy:.2g}; more steps cannot help (a double "
                     f"multiplier, or a solution that grows inside the period)")
    elif status == "limit":
        parts.append(f"not converged: the next step count would pass the limit of "
                     f"{max_steps} steps (`max_steps`) before the error estimate "
                     f"{err:.2g} reached the accuracy {accuracy:.2g}")
    elif status == "rough":
        parts.append("not converged: the coefficients are not smooth on the step grid "
                     "(they converge at less than half the method's order) and no jump or "
                     "kink could be located: declare `breakpoints`")
    return "; ".join(parts)


@dataclass(frozen=True)
class _Asked:
    """What a call asked for: accuracy, the integrator's name, whether to keep the
    monodromy, the step limit."""

    accuracy: float
    method: str
    keep_monodromy: bool = True
    max_steps: int = MAX_STEPS


def _result(system, outcome, asked: _Asked, tr, found=(), ordered=None) -> FloquetResult:
    """The :class:`FloquetResult` of a ladder's :class:`~enginemount.monodromy.ladder.
    Outcome`; ``found``: breakpoints located on the way; ``ordered``: its multipliers in
    canonical order and ``det X``, if known."""
    accuracy, max_steps = asked.accuracy, asked.max_steps
    level = outcome.level
    floor = float(level.floor)
    err = max(float(outcome.error), floor if floor == floor else 0.0)   # NaN: not asked
    computed = _Computed(level.X, tr, level.multipliers, level.steps, err,
                         outcome.converged, _message(outcome, accuracy, err, max_steps, found))
    return _assemble(system, computed, accuracy, asked.method, asked.keep_monodromy, ordered)


@dataclass(frozen=True)
class _Computed:
    """What a result is made of."""

    X: np.ndarray | None
    trace: float
    multipliers: np.ndarray
    steps: int
    error: float
    converged: bool
    message: str = ""


def _assemble(system, c: _Computed, accuracy, method, keep_monodromy=True,
              ordered=None) -> FloquetResult:
    X, tr = c.X, c.trace
    if ordered is not None:
        b, det = ordered
    else:
        b = sort_multipliers(c.multipliers)
        det = _determinants([c], b[None])[0]
    liouville = abs(float(det) - math.exp(tr)) if tr < 700 else math.inf
    return FloquetResult(multipliers=b,
                         monodromy=X if keep_monodromy else None, period=system.period,
                         steps=int(c.steps), error_estimate=float(c.error),
                         liouville_residual=float(liouville), trace_integral=float(tr),
                         accuracy=accuracy, converged=bool(c.converged), method=method,
                         message=c.message, breakpoints=tuple(system.breakpoints))
