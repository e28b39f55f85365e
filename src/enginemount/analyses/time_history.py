"""``kind: time_history``: the homogeneous response from initial conditions, by the
RK4 step map of one period applied period after period."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, check_mass_at, header
from enginemount.errors import ProblemError
from enginemount.monodromy.driver import floquet
from enginemount.monodromy.integrators.rk4 import period_step_matrices
from enginemount.monodromy.ladder import initial_steps
from enginemount.monodromy.result import FloquetResult
from enginemount.problem.build import Problem
from enginemount.quantities import value_of
from enginemount.report.tables import Table

__all__ = ["TimeHistoryKind", "TimeHistoryResult", "TimeHistoryAnalysis", "time_history",
           "initial_state", "estimated_samples", "check", "run"]


@dataclass(frozen=True)
class TimeHistoryResult:
    """Homogeneous response ``q(t)`` from initial conditions, by the RK4 step map.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Time, in ``time_unit``.
    q, qdot : ndarray, shape (n, m)
    dof_names, dof_units : tuple of str
    time_unit : str
    speed_hz : float or None
    floquet : FloquetResult
        Multipliers at the same speed and steps (``q(kT) = X(T)^k q(0)``).
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    dof_names: tuple
    dof_units: tuple
    time_unit: str
    speed_hz: float | None
    floquet: FloquetResult

    def __repr__(self) -> str:
        return (f"TimeHistoryResult({len(self.dof_names)} DOFs, t={self.t[0]:.6g}.."
                f"{self.t[-1]:.6g} {self.time_unit}, {self.t.size} samples, "
                f"j={self.floquet.instability_factor:.6g})")

    def plot(self, dofs=None, ax=None, title: str | None = None):
        """Chosen DOFs (indices; default the last) over time
        (:func:`~enginemount.report.plotting.plot_time_history`)."""
        from enginemount.report.plotting import plot_time_history  # matplotlib on demand

        return plot_time_history(self, dofs=dofs, ax=ax, title=title)


def initial_state(model, q0=None, qdot0=None) -> np.ndarray:
    """The state ``[q; q']`` at t = 0 (zeros where not given); :class:`ProblemError` at
    ``analysis.initial.q`` / ``.qdot`` when a vector has the wrong length."""
    n = len(model.dof_names)
    x0 = np.zeros(2 * n)
    for name, vec, off in (("q", q0, 0), ("qdot", qdot0, n)):
        if vec is not None:
            vec = np.asarray(vec, dtype=float).reshape(-1)
            if vec.size != n:
                raise ProblemError(f"analysis.initial.{name}",
                                   f"must have {n} entries ({', '.join(model.dof_names)}), "
                                   f"got {vec.size}")
            x0[off:off + n] = vec
    return x0


def time_history(model, speed_hz: float | None, q0=None, qdot0=None,
                 duration: float | None = None, periods: int | None = None,
                 accuracy: float = 1e-8, steps: int | None = None) -> TimeHistoryResult:
    """Homogeneous response from ``q(0) = q0``, ``q'(0) = qdot0``.

    The RK4 step matrices of one period (step count from :func:`floquet` at
    ``accuracy``) are applied period after period. ``duration`` is in the model's
    time unit; default 20 periods.
    """
    if speed_hz is not None:
        speed_hz = value_of(speed_hz, "Hz", "speed", "speed_hz")
    if duration is not None:
        duration = value_of(duration, "s", "time", "duration")
    overrides = {} if speed_hz is None else {"speed_hz": speed_hz}
    system = model.system(model.values(overrides))
    n = system.n
    x0 = initial_state(model, q0, qdot0)
    fl = floquet(system, accuracy=accuracy, steps=steps, method="rk4")
    Phi, _ = period_step_matrices(system, fl.steps)
    h = system.period / fl.steps
    total = int(np.ceil(duration / h - 1e-9)) if duration is not None else \
        fl.steps * (periods if periods is not None else 20)
    X = np.empty((total + 1, 2 * n))
    X[0] = x0
    x = x0
    for k in range(total):
        x = Phi[k % fl.steps] @ x
        X[k + 1] = x
    t = h * np.arange(total + 1)
    return TimeHistoryResult(t, X[:, :n].T.copy(), X[:, n:].T.copy(), tuple(model.dof_names),
                             tuple(model.dof_units), model.time_unit, speed_hz, fl)


@dataclass(frozen=True)
class TimeHistoryAnalysis(AnalysisResult):
    """Result of ``kind: time_history``."""

    history: TimeHistoryResult
    dofs: tuple | None = None

    @property
    def plotted_dofs(self) -> list[int]:
        """Indices of the DOFs drawn (``analysis.dofs``, default the last one)."""
        names = self.history.dof_names
        return [names.index(d) for d in self.dofs] if self.dofs else [len(names) - 1]

    @property
    def plotted(self) -> int:
        """Index of the first DOF drawn."""
        return self.plotted_dofs[0]

    def summary(self) -> dict:
        res, fl = self.history, self.history.floquet
        return self.head | {
            "speed_hz": res.speed_hz, "duration": float(res.t[-1]), "time_unit": res.time_unit,
            "samples": int(res.t.size), "steps_per_period": fl.steps,
            "instability_factor": fl.instability_factor, "stability": fl.stability,
            "max_abs": {n: float(np.abs(res.q[i]).max()) for i, n in enumerate(res.dof_names)},
            "plotted_dof": res.dof_names[self.plotted],
            "plotted_dofs": [res.dof_names[k] for k in self.plotted_dofs],
        }

    def tables(self) -> dict[str, Table]:
        res = self.history
        tu = res.time_unit
        cols = [f"t_{tu}"]
        cols += [f"{n}_{u}" for n, u in zip(res.dof_names, res.dof_units, strict=True)]
        cols += [f"{n}dot_{u}_per_{tu}" for n, u in zip(res.dof_names, res.dof_units,
                                                       strict=True)]
        rows = np.column_stack([res.t, res.q.T, res.qdot.T]).tolist()
        return {"time_history": Table(tuple(cols), rows)}

    def figures(self) -> dict:
        j = self.history.floquet.instability_factor
        return {"time_history": self.history.plot(
            self.plotted_dofs, title=self.title(f"homogeneous response, j = {j:.5f}",
                                                self.history.speed_hz))}

    def lines(self) -> list[str]:
        res, fl, k = self.history, self.history.floquet, self.plotted
        return [f"time history over {res.t[-1]:.6g} {res.time_unit} ({res.t.size} samples), "
                f"j = {fl.instability_factor:.5f} ({fl.stability}); max |{res.dof_names[k]}| = "
                f"{np.abs(res.q[k]).max():.4g} {res.dof_units[k]}"]


def _speed(problem: Problem):
    return None if problem.sdof is not None else problem.analysis.speed_hz


def estimated_samples(model, spec, speed_hz) -> int:
    """Samples a time history will have, from the first guess of the RK4 steps per
    period (the step ladder may add more); nothing is integrated."""
    system = model.system(model.values({} if speed_hz is None else {"speed_hz": speed_hz}))
    steps = spec.steps or initial_steps(system, spec.accuracy, method="rk4")
    if spec.duration_s is not None:
        return int(math.ceil(spec.duration_s / (system.period / steps))) + 1
    return steps * (spec.periods if spec.periods is not None else 20) + 1


def check(problem: Problem, model) -> list[str]:
    """The initial vectors' lengths; the mass matrix at the speed; the number of
    samples against ``limits.max_time_history_samples``."""
    spec = problem.analysis
    if spec.duration_s is not None and spec.periods is not None:
        raise ProblemError("analysis.periods", "give duration_s or periods, not both")
    initial_state(model, spec.initial.q, spec.initial.qdot)
    for i, name in enumerate(spec.dofs or []):
        if name not in model.dof_names:
            raise ProblemError(f"analysis.dofs[{i}]", f"unknown DOF {name!r}; expected one "
                                                      f"of {', '.join(model.dof_names)}")
    check_mass_at(model, [_speed(problem)])
    n = estimated_samples(model, spec, _speed(problem))
    cap = problem.limits.max_time_history_samples
    if n > cap:
        key = "analysis.duration_s" if spec.duration_s is not None else "analysis.periods"
        mb = n * 2 * len(model.dof_names) * 8 / 1e6
        raise ProblemError(key, f"asks for about {n:.4g} time steps (about {mb:.3g} MB), over "
                                f"the limit of {cap:.4g} (limits.max_time_history_samples); "
                                f"shorten it, or raise the limit")
    return []


def run(problem: Problem, model, context: RunContext) -> TimeHistoryAnalysis:
    """The time history from ``analysis.initial``."""
    spec = problem.analysis
    res = time_history(model, _speed(problem), spec.initial.q, spec.initial.qdot,
                       spec.duration_s, spec.periods, spec.accuracy, spec.steps)
    return TimeHistoryAnalysis(header(problem, model), res,
                               None if spec.dofs is None else tuple(spec.dofs))


class TimeHistoryKind(Kind):
    """``kind: time_history``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
