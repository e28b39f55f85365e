"""``kind: response``: the forced periodic steady state at one speed, the forces each
mount transmits, and the static deflection under gravity."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from enginemount.analyses.base import AnalysisResult, RunContext, check_mass_at, header
from enginemount.analyses.forced import (
    force_table,
    gas_fields,
    gas_lines,
    orders_table,
    response_fields,
    response_options,
    response_table,
)
from enginemount.problem.build import Problem
from enginemount.report.tables import Table
from enginemount.response.forced import ResponseResult, response_at

__all__ = ["ResponseAnalysis", "check", "run"]


@dataclass(frozen=True)
class ResponseAnalysis(AnalysisResult):
    """Result of ``kind: response``."""

    response: ResponseResult
    dof_names: tuple
    dof_units: tuple
    gas: dict = field(default_factory=dict)

    def summary(self) -> dict:
        out = self.head | response_fields(self.response) | self.gas
        # the run's warnings (plausibility, the mounts' stand-in) and the solver's
        out["warnings"] = self.warnings + list(self.response.response.warnings)
        out["units"] = {"forces": "N", "moments": "N m", "static_mount_deflection_m": "m",
                        "error_estimate": "relative to max |x| (mesh refinement, step "
                                          "doubling, or harmonics N against 2N)",
                        "q": "m, m, m, rad, rad, rad"}
        return out

    def tables(self) -> dict[str, Table]:
        r = self.response
        return {"response": response_table(r, self), "forces": force_table(r),
                "orders": orders_table(r)}

    def figures(self) -> dict:
        from enginemount.report.plotting import plot_forces, plot_orders  # matplotlib

        r = self.response
        return {"forces": plot_forces({"time-varying": r}, title=self.title(
                    "transmitted forces over one period", r.speed_hz)),
                "orders": plot_orders({"time-varying": r}, title=self.title(
                    "transmitted force and moment by engine order", r.speed_hz))}

    def lines(self) -> list[str]:
        r = self.response
        rf, rm = r.forces.rms_total()
        out = [f"periodic response at {r.speed_hz:g} Hz by {r.response.method} "
               f"({r.response.resolution}), error estimate {r.response.error_estimate:.2e}",
               f"  total force RMS [x, y, z] = {np.array2string(rf, precision=4)} N, "
               f"moment RMS = {np.array2string(rm, precision=4)} N m",
               f"  homogeneous j = {r.floquet.instability_factor:.6f} "
               f"({'stable' if r.response.stable else 'UNSTABLE'})"] + gas_lines(self.gas)
        return out + [f"  warning: {w}" for w in r.response.warnings]


def check(problem: Problem, model) -> list[str]:
    """The mass matrix at the speed."""
    check_mass_at(model, [problem.analysis.speed_hz])
    return []


def run(problem: Problem, model, context: RunContext) -> ResponseAnalysis:
    """The periodic response at ``analysis.speed_hz``."""
    spec = problem.analysis
    r = response_at(model, spec.speed_hz, spec.method, spec.orders, spec.accuracy,
                    problem.revolutions, **response_options(spec))
    return ResponseAnalysis(header(problem, model), r, tuple(model.dof_names),
                            tuple(model.dof_units), gas_fields(model))
