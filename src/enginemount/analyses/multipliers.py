"""``kind: multipliers``: the Floquet multipliers at one speed, in one or more
formulations side by side."""

from __future__ import annotations

from dataclasses import dataclass

from enginemount.analyses.base import (
    AnalysisResult,
    Kind,
    RunContext,
    check_mass_at,
    formulations_of,
    header,
    model_for,
)
from enginemount.analyses.fields import floquet_fields, integrator_label, multipliers_table
from enginemount.monodromy.driver import floquet
from enginemount.monodromy.integrators import DEFAULT_METHOD
from enginemount.monodromy.result import FloquetResult
from enginemount.problem.build import Problem
from enginemount.quantities import value_of
from enginemount.report.tables import Table

__all__ = ["MultipliersKind", "MultipliersResult", "MultipliersAnalysis", "multipliers_at", "check",
           "run"]


@dataclass(frozen=True)
class MultipliersResult:
    """Multipliers at one operating point.

    Attributes
    ----------
    speed_hz : float or None
        Engine speed, Hz (None for the dimensionless SDOF system).
    floquet : FloquetResult
    """

    speed_hz: float | None
    floquet: FloquetResult

    def plot(self, ax=None, title: str | None = None):
        """Multipliers on the unit circle
        (:func:`~enginemount.report.plotting.plot_multipliers`)."""
        from enginemount.report.plotting import plot_multipliers  # matplotlib on demand

        return plot_multipliers(self.floquet, ax=ax, title=title)


def multipliers_at(model, speed_hz: float | None, accuracy: float = 1e-8,
                   steps: int | None = None, method: str = DEFAULT_METHOD) -> MultipliersResult:
    """Floquet multipliers at one speed (Hz, or ``"1800 rpm"``; ``None`` for the SDOF
    system)."""
    if speed_hz is not None:
        speed_hz = value_of(speed_hz, "Hz", "speed", "speed_hz")
    overrides = {} if speed_hz is None else {"speed_hz": speed_hz}
    r = floquet(model.system(model.values(overrides)), accuracy=accuracy, steps=steps,
                method=method)
    return MultipliersResult(speed_hz, r)


@dataclass(frozen=True)
class MultipliersAnalysis(AnalysisResult):
    """Result of ``kind: multipliers``: one :class:`MultipliersResult` per formulation."""

    results: dict
    time_unit: str = "s"

    @property
    def first(self) -> MultipliersResult:
        return next(iter(self.results.values()))

    def summary(self) -> dict:
        names = list(self.results)
        first = self.first
        out = self.head | {"formulation": names[0], "speed_hz": first.speed_hz}
        out |= floquet_fields(first.floquet)
        out["units"] = {"speed_hz": "Hz", "period_s": "s",
                        "multipliers": "dimensionless [re, im]",
                        "error_estimate": "dimensionless (absolute error of the multipliers)"}
        if len(names) > 1:
            out["comparison"] = [{"formulation": n} | floquet_fields(self.results[n].floquet)
                                 for n in names]
        return out

    def tables(self) -> dict[str, Table]:
        names = list(self.results)
        r = self.first.floquet
        tables = {"multipliers": multipliers_table(r, self.time_unit)}
        if len(names) > 1:
            cols = ["index"] + [f"{n}_{c}" for n in names
                                for c in ("re_dimless", "im_dimless", "abs_dimless")]
            rows = []
            for i in range(len(r.multipliers)):
                row = [i + 1]
                for n in names:
                    b = self.results[n].floquet.multipliers[i]
                    row += [b.real, b.imag, abs(b)]
                rows.append(tuple(row))
            tables["multipliers_compare"] = Table(tuple(cols), rows)
        return tables

    def figures(self) -> dict:
        speed = self.first.speed_hz
        if len(self.results) == 1:
            j = self.first.floquet.instability_factor
            return {"multipliers": self.first.plot(
                title=self.title(f"Floquet multipliers, j = {j:.7f}", speed))}
        from enginemount.report.plotting import plot_multipliers_compare  # matplotlib on demand

        return {"multipliers": plot_multipliers_compare(
            {n: r.floquet for n, r in self.results.items()},
            title=self.title("Floquet multipliers", speed, " vs ".join(self.results)))}

    def lines(self) -> list[str]:
        tu = self.time_unit
        speed = self.first.speed_hz
        where = f" at {speed:g} Hz" if speed else ""
        out = []
        for name, res in self.results.items():
            fr = res.floquet
            out += [f"multipliers{where}, formulation {name} (T = {fr.period:.6g} {tu}): "
                    f"j = {fr.instability_factor:.7f}, {fr.stability}",
                    f"  {fr.steps} {integrator_label(fr.method)} steps per period, "
                    f"error estimate {fr.error_estimate:.2e}, "
                    f"Liouville residual {fr.liouville_residual:.2e}"]
            out += [f"  {b.real:+.7f} {b.imag:+.7f}i   |b| = {abs(b):.7f}"
                    for b in fr.multipliers]
        return out


def _speed(problem: Problem):
    return None if problem.sdof is not None else problem.analysis.speed_hz


def check(problem: Problem, model) -> list[str]:
    """The mass matrix over a period at the analysis speed."""
    check_mass_at(model, [_speed(problem)])
    return []


def run(problem: Problem, model, context: RunContext) -> MultipliersAnalysis:
    """Multipliers at ``analysis.speed_hz`` in each formulation asked for."""
    spec = problem.analysis
    results = {}
    for name in formulations_of(problem):
        m = model if name == problem.formulation else model_for(problem, name)
        results[name] = multipliers_at(m, _speed(problem), spec.accuracy, spec.steps,
                                       spec.integrator)
    return MultipliersAnalysis(header(problem, model), results, model.time_unit)


class MultipliersKind(Kind):
    """``kind: multipliers``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
