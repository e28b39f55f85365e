"""Time histories of a periodic system from initial conditions, with or without forcing.

:func:`simulate` integrates ``M q'' + D q' + K q = F`` (or ``x' = A x + f``) over a time
span with Gauss-Legendre steps of order 16 on the system's step grid (equal steps between
its breakpoints, period after period). Each step is an affine map
``x_{k+1} = Phi_k x_k + psi_k`` (:func:`~enginemount.monodromy.integrators.gauss_affine.
affine_steps`); the maps of one period are computed once, the forcing's part per period
where the forcing is not periodic. Output times between grid points are reached by a
step of their own from the grid point before, so that every output has the method's
order. The steps per period are those with which :func:`~enginemount.monodromy.driver.
floquet` reaches ``accuracy`` on the multipliers; the solution is computed on that grid
and on the grid of half steps, and their largest difference (relative to the largest
state) is the reported ``error_estimate`` of the finer one, which is returned.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from enginemount.monodromy.driver import floquet
from enginemount.monodromy.integrators.gauss_affine import affine_steps
from enginemount.monodromy.integrators.gauss_tableau import gauss_tableau
from enginemount.periodic.building import real_array, times_of
from enginemount.periodic.coefficients import forcing_terms, state_matrices
from enginemount.periodic.grid import StepRun
from enginemount.periodic.system import PeriodicSystem, check_system

__all__ = ["SimulationResult", "simulate", "STAGES", "SAMPLES"]

#: Stages of the simulation's Gauss-Legendre steps (order 16, as the Floquet engine).
STAGES = 8

#: Default output times per period.
SAMPLES = 32


@dataclass(frozen=True)
class SimulationResult:
    """A time history of a periodic system.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Output times, s.
    q, qdot : ndarray, shape (n, m)
        Displacements and velocities; for a first-order system the states ``x`` and
        their derivatives ``x'``.
    error_estimate : float
        Largest difference to the solution with twice the step, relative to the largest
        entry of ``[q; q']`` (of ``[x; x']``).
    steps : int
        Steps per period of the reported solution.
    period : float
        s.
    order : int
        2 (``M q'' + D q' + K q = F``) or 1 (``x' = A x + f``).
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    error_estimate: float
    steps: int
    period: float
    order: int = 2

    @property
    def x(self) -> np.ndarray:
        """The states ``[q; q']`` (``x`` for a first-order system), shape (states, m)."""
        return self.q if self.order == 1 else np.vstack([self.q, self.qdot])

    def plot(self, which=None, ax=None, title: str | None = None):
        """``q`` (or ``x``) against time (:func:`enginemount.report.systems.plot_states`);
        ``which``: indices of the entries drawn (default all, at most 6)."""
        from enginemount.report.systems import plot_states  # matplotlib on demand

        return plot_states(self, which=which, ax=ax,
                           title=title or "Simulation")

    def __repr__(self) -> str:
        return (f"SimulationResult(n={self.q.shape[0]}, order={self.order}, "
                f"t={self.t[0]:.6g}..{self.t[-1]:.6g} s, {self.t.size} samples, "
                f"steps={self.steps} per period, error_estimate={self.error_estimate:.2g})")


def _state(system: PeriodicSystem, x0) -> np.ndarray:
    x0 = real_array("x0", x0).reshape(-1)
    if x0.size != system.states:
        what = "x" if system.order == 1 else "[q; q']"
        raise ValueError(f"`x0` must have {system.states} entries (the state {what}), got "
                         f"{x0.size}")
    if not np.isfinite(x0).all():
        raise ValueError("`x0` must be finite")
    return x0


def _span(t_span) -> tuple[float, float]:
    span = times_of(t_span, "t_span")
    if span is None or span.size != 2:
        raise ValueError("`t_span` must be (t0, t1), two times in s")
    t0, t1 = float(span[0]), float(span[1])
    if not (np.isfinite(t0) and np.isfinite(t1) and t1 > t0):
        raise ValueError(f"`t_span` must be finite with t1 > t0, got ({t0:g}, {t1:g}) s")
    return t0, t1


def _forcing(system: PeriodicSystem, forcing):
    """``None``: the system's own forcing (or none); ``False``: none; a callable ``f(t)``
    returning ``n`` values: that forcing instead."""
    if forcing is None:
        return "own" if system.forced else None
    if forcing is False:
        return None
    if callable(forcing):
        return forcing
    raise TypeError(f"`forcing` must be None (the system's own), False (none) or a "
                    f"callable of t, got {type(forcing).__name__}")


def simulate(system: PeriodicSystem, x0, t_span, forcing=None, *, t_eval=None,
             accuracy: float = 1e-8, steps: int | None = None) -> SimulationResult:
    """The response of ``system`` from the state ``x0`` at ``t_span[0]`` to ``t_span[1]``.

    Parameters
    ----------
    system : PeriodicSystem
    x0 : array_like, shape (states,)
        ``[q(t0); q'(t0)]``, or ``x(t0)`` for a first-order system.
    t_span : (float, float)
        ``(t0, t1)``, s (strings and pint quantities with units accepted).
    forcing : None, False or callable
        None: the system's own forcing ``F`` (none if it has none); False: none (the free
        response); a callable ``f(t)`` returning ``n`` values (``F`` of a second-order
        system, ``f`` of a first-order one), used instead, need not be periodic.
    t_eval : array_like, optional
        Output times in ``[t0, t1]``, s. Default: equally spaced, :data:`SAMPLES` per
        period and at least 101.
    accuracy : float
        Sets the steps per period (those of :func:`floquet` at this accuracy).
    steps : int, optional
        Steps per period instead.

    Returns
    -------
    SimulationResult

    Examples
    --------
    ``q'' + q = 0`` from ``q = 1``: ``q = cos t``.

    >>> import numpy as np
    >>> from enginemount import PeriodicSystem
    >>> r = simulate(PeriodicSystem(M=1.0, D=0.0, K=1.0, period=1.0), [1.0, 0.0], (0.0, 10.0))
    >>> bool(np.abs(r.q[0] - np.cos(r.t)).max() < 1e-10)
    True
    """
    check_system(system)
    x0, (t0, t1) = _state(system, x0), _span(t_span)
    mode = _forcing(system, forcing)
    if steps is None:
        steps = floquet(system, accuracy=accuracy).steps
    steps = int(steps)
    if steps < 1:
        raise ValueError(f"`steps` must be >= 1, got {steps}")
    coarse = system.runs(steps)
    fine = [StepRun(r.start, r.h / 2, 2 * r.count) for r in coarse]
    if t_eval is None:
        count = max(101, math.ceil(SAMPLES * (t1 - t0) / system.period) + 1)
        t_out = np.linspace(t0, t1, count)
    else:
        t_out = np.sort(np.atleast_1d(times_of(t_eval, "t_eval")))
        if t_out.size == 0 or t_out[0] < t0 - 1e-12 * abs(t0) or t_out[-1] > t1 + 1e-12 * \
                abs(t1) + 1e-300:
            raise ValueError(f"`t_eval` must lie in `t_span` = ({t0:g}, {t1:g}) s")
    x_fine = _solve(system, x0, (t0, t1), t_out, mode, fine)
    x_coarse = _solve(system, x0, (t0, t1), t_out, mode, coarse)
    qd = _derivatives(system, t_out, x_fine, mode)
    scale = max(float(np.abs(np.vstack([x_fine, qd]) if system.order == 1 else x_fine).max()),
                1e-300)
    err = float(np.abs(x_fine - x_coarse).max() / scale)
    n = system.n
    q = x_fine[:n] if system.order == 2 else x_fine
    return SimulationResult(t_out, q.copy(), qd, err, 2 * steps, system.period, system.order)


def _grid(runs, period: float) -> np.ndarray:
    """The grid points of one period, ``0 .. period``."""
    return np.concatenate([r.start + np.arange(r.count) * r.h for r in runs] + [[period]])


def _derivatives(system, t, x, mode) -> np.ndarray:
    """``q'`` (second order: part of the state) or ``x' = A x + f`` at the outputs."""
    if system.order == 2:
        return x[system.n:].copy()
    c = system.evaluate(t)
    xdot = np.einsum("kij,jk->ik", state_matrices(c, 1), x)
    if mode == "own":
        xdot += forcing_terms(c, 1).T
    elif mode is not None:
        xdot += np.stack([_forced(mode, ti, system.n) for ti in t], axis=1)
    return xdot


def _forced(fun, t: float, n: int) -> np.ndarray:
    value = real_array("forcing", fun(t)).reshape(-1)
    if value.size != n:
        raise ValueError(f"`forcing` must return {n} values, got {value.size} at t = {t:g} s")
    return value


def _nodes(system, starts, lengths):
    """The coefficients ``M, D, K, F`` (B, s, n, ...) at the Gauss nodes of steps from
    ``starts`` of ``lengths`` (s), and the node times (B, s)."""
    c_nodes = gauss_tableau(STAGES)[2]
    times = starts[:, None] + c_nodes[None, :] * lengths[:, None]
    coef = system.evaluate(times.ravel())
    B, s, n = len(starts), STAGES, system.n
    M, D, K = (a.reshape(B, s, n, n) for a in (coef.M, coef.D, coef.K))
    return M, D, K, coef.F.reshape(B, s, n, 1), times


def _steps_at(system, starts, lengths, mode):
    """Affine maps ``(Phi, psi or None)`` of steps from ``starts`` of ``lengths`` (s), the
    forcing by ``mode``."""
    M, D, K, Fown, times = _nodes(system, starts, lengths)
    F = None
    if mode == "own":
        F = Fown
    elif mode is not None:
        F = np.stack([_forced(mode, ti, system.n) for ti in times.ravel()]).reshape(
            Fown.shape)
    return affine_steps(M, D, K, F, lengths, STAGES, system.order)


def _solve(system, x0, span, t_out, mode, runs) -> np.ndarray:
    """The states (states, m) at ``t_out`` on the grid of ``runs`` (module docstring)."""
    t0, t1 = span
    T = system.period
    g = _grid(runs, T)
    h = np.diff(g)
    p0, p1 = math.floor(t0 / T), math.ceil(t1 / T)
    periods = np.arange(p0, max(p1, p0 + 1))
    starts = (periods[:, None] * T + g[None, :-1]).ravel()
    ends = (periods[:, None] * T + g[None, 1:]).ravel()
    j = np.tile(np.arange(h.size), periods.size)
    pidx = np.repeat(np.arange(periods.size), h.size)
    tol = 1e-12 * T
    keep = (ends > t0 + tol) & (starts < t1 - tol)
    starts, ends, j, pidx = starts[keep], ends[keep], j[keep], pidx[keep]
    a, b = np.maximum(starts, t0), np.minimum(ends, t1)
    full = (a == starts) & (b == ends)
    # the full steps: one factorisation per step of the period (the coefficients repeat),
    # the forcing of each period as a column of its own where it does not repeat
    M, D, K, Fown, times = _nodes(system, g[:-1], h)
    F = Fown if mode == "own" else None
    if callable(mode) and full.any():
        F = np.zeros((h.size, STAGES, system.n, periods.size))
        for k in np.flatnonzero(full):
            for i in range(STAGES):
                F[j[k], i, :, pidx[k]] = _forced(mode, periods[pidx[k]] * T + times[j[k], i],
                                                 system.n)
    Phi_j, psi_j = affine_steps(M, D, K, F, h, STAGES, system.order)
    Phi = Phi_j[j]
    psi = None
    if mode is not None:
        psi = np.zeros((len(a), Phi.shape[1]))
        if psi_j is not None:
            psi[full] = psi_j[j[full], :, 0 if mode == "own" else pidx[full]]
    partial = ~full
    if partial.any():
        ph, ps = _steps_at(system, a[partial], b[partial] - a[partial], mode)
        Phi[partial] = ph
        if psi is not None:
            psi[partial] = ps[:, :, 0]
    xs = np.empty((len(a) + 1, x0.size))
    xs[0] = x0
    x = x0
    for k in range(len(a)):
        x = Phi[k] @ x + (psi[k] if psi is not None else 0.0)
        xs[k + 1] = x
    return _outputs(system, xs, a, b, t_out, mode)


def _outputs(system, xs, a, b, t_out, mode) -> np.ndarray:
    """The states at ``t_out`` from those at the step ends ``a[k]`` (``xs[k]``), by a step
    of its own from the step's start where a time is inside a step."""
    edges = np.append(a, b[-1])
    k = np.clip(np.searchsorted(edges, t_out, side="right") - 1, 0, len(a) - 1)
    out = np.empty((xs.shape[1], t_out.size))
    tol = 1e-13 * max(1.0, float(np.abs(edges).max()))
    at_start = np.abs(t_out - a[k]) <= tol
    at_end = np.abs(t_out - b[k]) <= tol
    out[:, at_start] = xs[k[at_start]].T
    out[:, at_end & ~at_start] = xs[k[at_end & ~at_start] + 1].T
    inner = ~(at_start | at_end)
    if inner.any():
        ki = k[inner]
        ph, ps = _steps_at(system, a[ki], t_out[inner] - a[ki], mode)
        y = np.einsum("kij,kj->ki", ph, xs[ki])
        if ps is not None:
            y += ps[:, :, 0]
        out[:, inner] = y.T
    return out
