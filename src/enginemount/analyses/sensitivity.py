"""``kind: sensitivity``: exact derivatives of the outputs at the nominal design with
respect to every parameter of the problem (or ``analysis.parameters``), as derivatives
and elasticities ``(p / y) dy/dp``, with a tornado figure.

The derivatives are :mod:`enginemount.uncertainty.derivatives`' (j by eigenvalue
perturbation through the Gauss-Legendre monodromy graph; modes by the generalised
eigenvalue problem's perturbation; static deflections and forces through their graphs).
A parameter's value and the derivative per it are given in the unit the user typed at
that parameter's key (``150 N/mm``: per N/mm), in SI otherwise; each row names both
units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, header
from enginemount.models.gas import mean_gas_torque
from enginemount.preparation.model import check_mass_at
from enginemount.problem.build import Problem
from enginemount.problem.dump import parameter_unit
from enginemount.problem.tolerances import matching_some
from enginemount.report.roundoff import sensitivity_rows_shown
from enginemount.report.tables import Table
from enginemount.response.static import load_case
from enginemount.uncertainty.derivatives import (
    force_derivatives,
    instability_derivatives,
    mode_derivatives,
    static_derivatives,
)
from enginemount.uncertainty.outputs import mode_names, mode_reference

__all__ = ["SensitivityKind", "SensitivityResult", "chosen_parameters", "run"]


def chosen_parameters(problem: Problem, model) -> list[str]:
    """``analysis.parameters`` expanded (wildcards as in ``tolerances``), or every
    parameter but ``speed_hz``."""
    names = [n for n in model.parameters.names if n != "speed_hz"]
    patterns = problem.analysis.parameters
    if patterns is None:
        return names
    out: list[str] = []
    for i, pattern in enumerate(patterns):
        hits = matching_some(pattern, names, f"{problem.where}.parameters[{i}]",
                             " (speed_hz is the grid)")
        out += [h for h in hits if h not in out]
    return out


@dataclass(frozen=True)
class SensitivityResult(AnalysisResult):
    """Result of ``kind: sensitivity``.

    Attributes
    ----------
    derivatives : tuple of Derivative
        Every output with its gradient (SI) over all parameters.
    parameters : tuple of str
        The parameters reported.
    index : ndarray of int
        Their positions in the parameter vector.
    values : ndarray
        Their nominal values (SI).
    units : tuple of (str, float)
        Per parameter, the unit its rows use and the factor from SI to it.
    """

    derivatives: tuple
    parameters: tuple
    index: np.ndarray
    values: np.ndarray
    units: tuple

    def rows(self) -> list[dict]:
        """One row per parameter, output and speed (or mode, or mount and axis)."""
        out = []
        for d in self.derivatives:
            for name, i, p, (unit, c) in zip(self.parameters, self.index, self.values,
                                             self.units, strict=True):
                g = float(d.gradient[i])
                defined = np.isfinite(g)
                el = float(p * g / d.value) if defined and d.value != 0 and p != 0 else None
                out.append({"parameter": name, "output": d.output,
                            "speed_hz": d.where.get("speed_hz"), **{
                                k: v for k, v in d.where.items() if k != "speed_hz"},
                            "value": d.value, "output_unit": d.unit,
                            "parameter_value": float(p * c), "parameter_unit": unit,
                            "derivative": g / c if defined else None,
                            "elasticity": el, "note": d.note})
        return out

    def summary(self) -> dict:
        return self.head | {
            "parameters": list(self.parameters),
            "sensitivities": self.rows(),
            "undefined": sorted({d.note for d in self.derivatives if d.note}),
            "units": {"value": "output_unit", "parameter_value": "parameter_unit",
                      "derivative": "output_unit per parameter_unit",
                      "elasticity": "dimensionless: (p / y) dy/dp"}}

    def tables(self) -> dict[str, Table]:
        cols = ("parameter", "output", "speed_hz", "of", "value", "output_unit",
                "parameter_value", "parameter_unit", "derivative", "elasticity", "note")
        rows = []
        for r in sensitivity_rows_shown(self.rows()):       # round-off shown as 0
            of = ", ".join(str(r[k]) for k in ("mode", "load_case", "mount", "axis") if k in r)
            rows.append(tuple("" if r.get(c) is None and c not in ("of",) else
                              (of if c == "of" else r[c]) for c in cols))
        return {"sensitivity": Table(cols, rows)}


    def figures(self) -> dict:
        from enginemount.report.plot_robust import plot_tornado  # matplotlib on demand

        rows = sensitivity_rows_shown(self.rows())      # round-off as 0, as the tables
        panels = []
        j = [d for d in self.derivatives if d.output == "instability_factor"]
        if j:
            worst = max(j, key=lambda d: d.value).where["speed_hz"]
            panels.append((f"j at {self.speed_text(worst)} (its largest)", [
                r for r in rows if r["output"] == "instability_factor"
                and r["speed_hz"] == worst]))
        for d in self.derivatives:
            if d.output in ("mode_frequency", "force_rms"):
                key = d.where.get("mode", d.where.get("speed_hz"))
                at = self.speed_text(key) if d.output == "force_rms" else key
                panels.append((f"{d.output} [{at}] ({d.unit})", [
                    r for r in rows if r["output"] == d.output
                    and r.get("mode", r.get("speed_hz")) == key]))
        return {"tornado": plot_tornado(panels[:9], self.title("elasticities"))}

    def lines(self) -> list[str]:
        out = [f"derivatives of {len(self.derivatives)} outputs with respect to "
               f"{len(self.parameters)} parameters"]
        for d in self.derivatives:
            if d.output == "instability_factor" and d.note:
                out.append(f"  at {self.speed_text(d.where['speed_hz'])}: {d.note}")
        return out


def run(problem: Problem, model, context: RunContext) -> SensitivityResult:
    """Every output's derivative at the nominal design."""
    spec = problem.analysis
    outputs = spec.chosen_outputs(bool(problem.load_cases))
    names = chosen_parameters(problem, model)
    values = model.values()
    found = []
    if "instability_factor" in outputs:
        found += instability_derivatives(model, values, spec.speeds(), spec.accuracy)
    if "modes" in outputs:
        found += mode_derivatives(model, values, _mode_names(model, values))
    if "static_deflection" in outputs:
        torque = mean_gas_torque(problem.plant)
        cases = [load_case(c, torque) for c in problem.load_cases]
        found += static_derivatives(model, values, cases)
    if "transmitted_forces" in outputs:
        found += force_derivatives(model, values, spec.response_speeds_hz, spec.intervals,
                                   spec.degree, problem.revolutions)
    index = np.array([model.parameters.index(n) for n in names], dtype=int)
    units = tuple(parameter_unit(problem.source, n) for n in names)
    return SensitivityResult(header(problem, model), tuple(found), tuple(names), index,
                             values[index], units)


def _mode_names(model, values) -> tuple[str, ...]:
    _, _, dominant = mode_reference(model, values)
    return mode_names(model.dof_names, dominant)


class SensitivityKind(Kind):
    """``kind: sensitivity``."""

    def check(self, problem: Problem, model) -> list[str]:
        chosen_parameters(problem, model)
        check_mass_at(model, problem.analysis.speed_bounds())
        return []

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
