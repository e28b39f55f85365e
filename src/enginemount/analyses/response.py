"""``kind: response``: the forced periodic steady state at one speed (``speed_hz``) or at
each speed of a sweep (``speeds_hz``), the forces each mount transmits, and the static
deflection under gravity."""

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
    orders_table,
    response_fields,
    response_options,
    response_table,
)
from enginemount.preparation.model import check_mass_at
from enginemount.problem.build import Problem
from enginemount.report.roundoff import round_off_zeroed
from enginemount.report.tables import Table
from enginemount.response.forced import ResponseResult, response_at

__all__ = ["ResponseKind", "ResponseAnalysis", "check", "run"]


@dataclass(frozen=True)
class ResponseAnalysis(AnalysisResult):
    """Result of ``kind: response``.

    ``response`` is the response at ``speed_hz``; for a sweep (``speeds_hz``), ``sweep``
    holds the response at every speed and ``response`` is the one among them with the
    largest total force RMS (of the dynamic part, orders > 0: the speed whose time
    histories are written).
    """

    response: ResponseResult
    dof_names: tuple
    dof_units: tuple
    gas: dict = field(default_factory=dict)
    sweep: tuple = ()

    def result_warnings(self) -> list[str]:
        """The solver's warnings (each once, over a sweep's speeds)."""
        rs = self.sweep or (self.response,)
        return list(dict.fromkeys(w for r in rs for w in r.response.warnings))

    def forced_responses(self) -> tuple:
        return self.sweep or (self.response,)

    def _all_warnings(self) -> list[str]:
        # the run's (plausibility, the mounts' stand-in; the runner adds the solver's),
        # and the solver's where the result was made without the runner
        return self.warnings + [w for w in self.result_warnings() if w not in self.warnings]

    def summary(self) -> dict:
        units = {"forces": "N", "moments": "N m", "static_mount_deflection_m": "m",
                 "rms_and_peak": "of the dynamic part, orders > 0 (the signal minus its "
                                 "mean)",
                 "mean": "the static part, order 0: the mean over the period (gravity "
                         "is not in it: static_mount_deflection_m)",
                 "error_estimate": "relative to max |x| (mesh refinement, step doubling, or "
                                   "harmonics N against 2N)",
                 "q": "m, m, m, rad, rad, rad"}
        if not self.sweep:
            out = self.head | response_fields(self.response) | self.gas
            # the run's warnings (plausibility, the mounts' stand-in) and the solver's
            out["warnings"] = self._all_warnings()
            return out | {"units": units}
        speeds = [r.speed_hz for r in self.sweep]
        return self.head | self.gas | {
            "speeds_hz": speeds,
            "detail_speed_hz": self.response.speed_hz,
            "error_estimate": max(r.response.error_estimate for r in self.sweep),
            "instability_factor": [r.floquet.instability_factor for r in self.sweep],
            "unstable_speeds_hz": [r.speed_hz for r in self.sweep if not r.response.stable],
            "max_total_force_rms_N": np.max([r.forces.rms_total()[0] for r in self.sweep],
                                            axis=0),
            "per_speed": [response_fields(r) for r in self.sweep],
            "warnings": self._all_warnings(),
            "units": units | {"detail_speed_hz": "Hz: the speed of the largest total force "
                                                 "RMS, written in forces/orders/response.csv"},
        }

    def tables(self) -> dict[str, Table]:
        r = self.response
        out = {"response": response_table(r, self), "forces": force_table(r),
               "orders": orders_table(r)}
        if self.sweep:
            speeds = [x.speed_hz for x in self.sweep]
            out["orders_by_speed"] = orders_by_speed_table(speeds, self.sweep)
            out["response_by_speed"] = _by_speed_table(self.sweep)
        return out

    def figures(self) -> dict:
        from enginemount.report.plotting import (  # matplotlib on demand
            plot_forces,
            plot_orders,
            plot_orders_by_speed,
        )

        r = self.response
        out = {"forces": plot_forces({"time-varying": r}, title=self.title(
                   "transmitted forces over one period", r.speed_hz)),
               "orders": plot_orders({"time-varying": r}, title=self.title(
                   "transmitted force and moment by engine order", r.speed_hz))}
        if self.sweep:
            speeds = [x.speed_hz for x in self.sweep]
            out["orders_by_speed"] = plot_orders_by_speed(
                speeds, self.sweep, title=self.title("mount force by engine order over speed"))
            out["orders_by_speed_db"] = plot_orders_by_speed(
                speeds, self.sweep, db=True,
                title=self.title("mount force by engine order over speed, dB re 1 N"))
        return out

    def lines(self) -> list[str]:
        if self.sweep:
            return self._sweep_lines()
        r = self.response
        rf, rm = r.forces.rms_total()
        out = [f"periodic response at {self.speed_text(r.speed_hz)} by {r.response.method} "
               f"({_resolution_text(r.response.resolution)}), error estimate "
               f"{r.response.error_estimate:.2e}",
               f"  dynamic part (orders > 0): total force RMS [x, y, z] = "
               f"{np.array2string(rf, precision=4)} N, moment RMS = "
               f"{np.array2string(rm, precision=4)} N m",
               _static_line(r),
               f"  homogeneous j = {r.floquet.instability_factor:.6f} "
               f"({'stable' if r.response.stable else 'UNSTABLE'})"] + gas_lines(self.gas)
        return out

    def _sweep_lines(self) -> list[str]:
        sw, r = self.sweep, self.response
        rf = np.linalg.norm(r.forces.rms_total()[0])
        unstable = [x.speed_hz for x in sw if not x.response.stable]
        out = [f"periodic response at {len(sw)} speeds, {self.speed_text(sw[0].speed_hz)} to "
               f"{self.speed_text(sw[-1].speed_hz)}, by {r.response.method}, largest error "
               f"estimate "
               f"{max(x.response.error_estimate for x in sw):.2e}",
               f"  largest total force RMS |[x, y, z]| (dynamic part, orders > 0) = "
               f"{rf:.4g} N at {self.speed_text(r.speed_hz)} (its time histories in forces.csv)",
               _static_line(r),
               f"  homogeneous j from {min(x.floquet.instability_factor for x in sw):.6f} to "
               f"{max(x.floquet.instability_factor for x in sw):.6f}; unstable at "
               + (", ".join(self.speed_text(f) for f in unstable) if unstable else "none")]
        return out


def _static_line(r) -> str:
    """The printed static part (order 0) of a response's total force and moment."""
    mf, mm = r.forces.mean_total()
    # round-off of the total's own scale (its largest sample) shown as 0, as in the tables
    mf = round_off_zeroed(mf, scale=np.abs(r.forces.total_force).max()) + 0.0
    mm = round_off_zeroed(mm, scale=np.abs(r.forces.total_moment).max()) + 0.0
    return (f"  static part (order 0, not in the RMS): total force mean "
            f"{np.array2string(mf, precision=4)} N, moment mean "
            f"{np.array2string(mm, precision=4)} N m")


def _by_speed_table(sweep) -> Table:
    """One row per speed: multipliers' j, error estimate, total force and moment RMS
    (dynamic part, orders > 0) and their means (static part, order 0)."""
    cols = (["speed_hz", "instability_factor_dimless", "error_estimate_dimless"]
            + axes_names("total_force_rms", "N") + axes_names("total_moment_rms", "N_m")
            + axes_names("total_force_mean", "N") + axes_names("total_moment_mean", "N_m"))
    rows = [tuple([r.speed_hz, r.floquet.instability_factor, r.response.error_estimate,
                   *r.forces.rms_total()[0], *r.forces.rms_total()[1],
                   *r.forces.mean_total()[0], *r.forces.mean_total()[1]]) for r in sweep]
    return Table(tuple(cols), rows)


def check(problem: Problem, model) -> list[str]:
    """The mass matrix at the speed (at the lowest and highest speed of a sweep)."""
    spec = problem.analysis
    check_mass_at(model, [spec.speed_hz] if spec.speeds_hz is None else spec.speed_bounds())
    return []


def run(problem: Problem, model, context: RunContext) -> ResponseAnalysis:
    """The periodic response at ``analysis.speed_hz``, or at each of ``speeds_hz``."""
    spec = problem.analysis

    def at(speed_hz: float) -> ResponseResult:
        return response_at(model, speed_hz, spec.method, spec.orders, spec.accuracy,
                           problem.revolutions, **response_options(spec))

    names, units = tuple(model.dof_names), tuple(model.dof_units)
    gas = gas_fields(model)
    if spec.speeds_hz is None:
        return ResponseAnalysis(header(problem, model), at(spec.speed_hz), names, units, gas)
    sweep = tuple(at(float(f)) for f in spec.speeds())
    detail = int(np.argmax([np.linalg.norm(r.forces.rms_total()[0]) for r in sweep]))
    return ResponseAnalysis(header(problem, model), sweep[detail], names, units, gas, sweep)


def _resolution_text(resolution) -> str:
    """``{"intervals": 16, "degree": 4}`` as ``intervals 16, degree 4``."""
    if isinstance(resolution, dict):
        return ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in resolution.items())
    return str(resolution)


class ResponseKind(Kind):
    """``kind: response``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
