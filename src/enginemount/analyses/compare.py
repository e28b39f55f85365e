"""``kind: compare``: the time-varying model against the constant one (time-averaged
M, D, K) on the same forcing, at one or more speeds."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, header
from enginemount.analyses.forced import (
    axes_names,
    force_table,
    gas_fields,
    gas_lines,
    orders_by_speed_table,
    response_fields,
    response_options,
)
from enginemount.preparation.model import check_mass_at
from enginemount.problem.build import Problem
from enginemount.report.tables import Table
from enginemount.response.forced import CompareResult, compare

__all__ = ["CompareKind", "CompareAnalysis", "check", "run"]


@dataclass(frozen=True)
class CompareAnalysis(AnalysisResult):
    """Result of ``kind: compare``."""

    compare: CompareResult
    dof_names: tuple
    gas: dict = field(default_factory=dict)

    @property
    def worst(self) -> int:
        """Index of the speed with the largest total-force difference."""
        return int(np.argmax(self.compare.total_force_difference))

    def summary(self) -> dict:
        res = self.compare
        per_speed = [{
            "speed_hz": f,
            "dof_difference": res.dof_difference[i],
            "mount_force_difference": res.mount_difference[i],
            "total_force_difference": res.total_force_difference[i],
            "total_moment_difference": res.total_moment_difference[i],
            "time_varying": response_fields(res.varying[i]),
            "constant": response_fields(res.constant[i]),
        } for i, f in enumerate(res.speeds_hz)]
        return self.head | self.gas | {
            "speeds_hz": res.speeds_hz,
            "max_total_force_difference": float(res.total_force_difference.max()),
            "max_mount_force_difference": float(res.mount_difference.max()),
            "instability_factor_time_varying": [r.floquet.instability_factor
                                                for r in res.varying],
            "instability_factor_constant": [r.floquet.instability_factor for r in res.constant],
            "per_speed": per_speed,
            "units": {"differences": "RMS(varying - constant) / RMS(varying) of the "
                                     "dynamic parts (orders > 0), dimensionless",
                      "rms_and_peak": "of the dynamic part, orders > 0 (the signal minus "
                                      "its mean)",
                      "mean": "the static part, order 0: the mean over the period",
                      "forces": "N", "moments": "N m"},
        }

    def tables(self) -> dict[str, Table]:
        res = self.compare
        nm = res.mount_difference.shape[1]
        cols = (["speed_hz"] + [f"{n}_difference_dimless" for n in self.dof_names]
                + [f"mount{m + 1}_force_difference_dimless" for m in range(nm)]
                + ["total_force_difference_dimless", "total_moment_difference_dimless",
                   "j_time_varying_dimless", "j_constant_dimless"]
                + axes_names("total_force_rms_time_varying", "N")
                + axes_names("total_force_rms_constant", "N"))
        rows = []
        for i, f in enumerate(res.speeds_hz):
            rows.append(tuple([f, *res.dof_difference[i], *res.mount_difference[i],
                               res.total_force_difference[i], res.total_moment_difference[i],
                               res.varying[i].floquet.instability_factor,
                               res.constant[i].floquet.instability_factor,
                               *res.varying[i].forces.rms_total()[0],
                               *res.constant[i].forces.rms_total()[0]]))
        return {"compare": Table(tuple(cols), rows),
                "forces": force_table(res.varying[self.worst]),
                "orders_by_speed": orders_by_speed_table(res.speeds_hz, res.varying,
                                                         res.constant)}

    def figures(self) -> dict:
        from enginemount.report.plotting import (  # matplotlib on demand
            plot_compare_speed,
            plot_forces,
            plot_orders,
            plot_orders_by_speed,
        )

        res, w = self.compare, self.worst
        at = float(res.speeds_hz[w])
        pair = {"time-varying": res.varying[w], "constant": res.constant[w]}
        figures = {"forces": plot_forces(pair, title=self.title("transmitted forces", at)),
                   "orders": plot_orders(pair, title=self.title("force and moment by order",
                                                                at))}
        if res.speeds_hz.size > 1:
            figures["difference"] = plot_compare_speed(
                res, title=self.title("time-varying against constant model"))
            figures["orders_by_speed"] = plot_orders_by_speed(
                res.speeds_hz, res.varying, res.constant,
                title=self.title("mount force by engine order over speed"))
            figures["orders_by_speed_db"] = plot_orders_by_speed(
                res.speeds_hz, res.varying, res.constant, db=True,
                title=self.title("mount force by engine order over speed, dB re 1 N"))
        return figures

    def lines(self) -> list[str]:
        res, w = self.compare, self.worst
        out = [f"time-varying vs constant model at {res.speeds_hz.size} speed(s), "
               f"{res.speeds_hz.min():g} to {res.speeds_hz.max():g} Hz",
               f"  largest relative difference (dynamic parts, orders > 0): total force "
               f"{res.total_force_difference.max():.3e} at {res.speeds_hz[w]:g} Hz, "
               f"mount force {res.mount_difference.max():.3e}"] + gas_lines(self.gas)
        return out

    def forced_responses(self) -> tuple:
        return tuple(self.compare.varying)

    def result_warnings(self) -> list[str]:
        res = self.compare
        return [f"{f:g} Hz: {warning}" for i, f in enumerate(res.speeds_hz)
                for warning in res.varying[i].response.warnings]


def check(problem: Problem, model) -> list[str]:
    """The mass matrix at the lowest and highest speed."""
    check_mass_at(model, problem.analysis.speed_bounds())
    return []


def run(problem: Problem, model, context: RunContext) -> CompareAnalysis:
    """Both models at every speed of ``analysis.speeds_hz`` (or ``speed_hz``)."""
    spec = problem.analysis
    res = compare(model, spec.speeds(), spec.method, spec.orders, spec.accuracy,
                  problem.revolutions, **response_options(spec))
    return CompareAnalysis(header(problem, model), res, tuple(model.dof_names),
                           gas_fields(model))


class CompareKind(Kind):
    """``kind: compare``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
