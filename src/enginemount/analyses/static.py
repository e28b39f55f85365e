"""``kind: static``: static deflection and force of every mount under named load cases
(gravity, drive torque, vehicle accelerations); the loads are assembled by
:mod:`enginemount.response.static`. A load case holds what it names: without
``drive_torque_Nm`` it has no drive torque; ``drive_torque_Nm: mean_gas`` asks for the
mean gas (indicated) torque of the engine's gas forces."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, header
from enginemount.analyses.forced import gas_fields, gas_lines
from enginemount.models.averaged import mean_matrices
from enginemount.preparation.model import check_mass_at
from enginemount.problem.build import Problem
from enginemount.report.roundoff import round_off_zeroed
from enginemount.report.tables import Table
from enginemount.response.static import LoadCase, load_case, static_equilibrium

__all__ = ["StaticKind", "StaticAnalysis", "load_case", "load_cases", "check", "run"]


_COLUMNS = ("load_case", "mount", "deflection_x_m", "deflection_y_m", "deflection_z_m",
            "force_x_N", "force_y_N", "force_z_N")


@dataclass(frozen=True)
class StaticAnalysis(AnalysisResult):
    """Result of ``kind: static``: one equilibrium per load case."""

    equilibria: tuple
    dof_names: tuple
    gas: dict = field(default_factory=dict)

    def _case(self, e) -> dict:
        out = {"name": e.case.name, "q": e.q}
        if self.gas:        # the torque may be mean_gas: say which was used
            out["drive_torque_Nm"] = e.case.drive_torque_Nm
        if e.case.gear_ratio != 1:
            out |= {"drive_torque_Nm": e.case.drive_torque_Nm, "gear_ratio": e.case.gear_ratio,
                    "output_torque_Nm": e.case.reaction_torque_Nm}
        out["mounts"] = [{"deflection_m": d, "force_N": f}
                         for d, f in zip(e.deflection, e.force, strict=True)]
        return out

    def summary(self) -> dict:
        return self.head | self.gas | {
            "load_cases": [self._case(e) for e in self.equilibria],
            "units": {"q": "m, m, m, rad, rad, rad", "deflection_m": "m",
                      "force_N": "N, transmitted to the support"},
        }

    def tables(self) -> dict[str, Table]:
        """``static``: per load case and mount, the deflection and force, round-off shown
        as 0 (:mod:`enginemount.report.roundoff`: among all deflections, among all
        forces of the table)."""
        if not self.equilibria:
            return {"static": Table(_COLUMNS, [])}
        d = round_off_zeroed(np.array([e.deflection for e in self.equilibria], dtype=float))
        f = round_off_zeroed(np.array([e.force for e in self.equilibria], dtype=float))
        rows = [(e.case.name, m + 1, *d[c, m].tolist(), *f[c, m].tolist())
                for c, e in enumerate(self.equilibria) for m in range(d.shape[1])]
        return {"static": Table(_COLUMNS, rows)}

    def figures(self) -> dict:
        from enginemount.report.plotting import plot_static  # matplotlib on demand

        return {"static": plot_static(self.equilibria,
                                      title=f"{self.head['name']}: static mount deflection")}

    def lines(self) -> list[str]:
        out = []
        for e in self.equilibria:
            worst = np.abs(e.deflection).max()
            out.append(f"load case {e.case.name!r}: largest mount deflection "
                       f"{1e3 * worst:.3g} mm, largest mount force "
                       f"{np.abs(e.force).max():.4g} N"
                       + (f", drive torque {e.case.drive_torque_Nm:.6g} N m" if self.gas else "")
                       + (f", output torque {e.case.reaction_torque_Nm:.6g} N m (gear ratio "
                          f"{e.case.gear_ratio:g})" if e.case.gear_ratio != 1 else ""))
        return out + gas_lines(self.gas)      # the first line is the verdict


def load_cases(spec, mean_gas_torque_Nm: float = 0.0, problem_cases=()) -> tuple[LoadCase, ...]:
    """The :class:`LoadCase` objects of a ``static`` spec: its own ``load_cases``, or
    the problem-level ones when it has none (:func:`load_case`)."""
    cases = spec.load_cases if spec.load_cases is not None else problem_cases
    return tuple(load_case(c, mean_gas_torque_Nm) for c in cases)


def check(problem: Problem, model) -> list[str]:
    """The mass matrix over a revolution."""
    check_mass_at(model, [None])
    return []


def run(problem: Problem, model, context: RunContext) -> StaticAnalysis:
    """Every load case's equilibrium on the mounts."""
    values = model.values()
    M_bar, _ = mean_matrices(model, values)
    K = np.array(model.functions["K_mounts"](values), dtype=float)
    F_s = np.array(model.functions["F_static"](values), dtype=float).ravel()
    mounts = model.parameters.describe(values).mount_list()
    gas = gas_fields(model)
    cases = load_cases(problem.analysis, gas.get("mean_gas_torque_Nm", 0.0), problem.load_cases)
    eq = tuple(static_equilibrium(c, K, F_s, M_bar, mounts) for c in cases)
    return StaticAnalysis(header(problem, model), eq, tuple(model.dof_names), gas)


class StaticKind(Kind):
    """``kind: static``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
