"""``kind: balance``: the engine's free forces and moments on rigid supports by engine
order, at ``speed_hz`` or over ``speeds_hz`` (the physics and the accuracy are in
:mod:`enginemount.preparation.free_forces`; the keys in ``docs/problem-format.md``).

The summary gives, per order (``orders``, > 0) and axis (x, y, z): ``free_force_N``,
``free_moment_N_m`` (about the frame's origin A, the coordinates' origin) and
``free_moment_cm_N_m`` (about the centre of mass), each with its ``_phase_deg`` twin, as
``[order][axis]`` at one speed and ``[speed][order][axis]`` over a grid. Amplitudes below
the round-off floor are reported as 0 with phase 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, header
from enginemount.preparation.free_forces import FreeForces, free_forces
from enginemount.preparation.model import check_mass_at
from enginemount.problem.build import Problem
from enginemount.problem.units import shown
from enginemount.report.tables import Table

__all__ = ["BalanceKind", "BalanceAnalysis", "check", "run", "QUANTITIES"]

#: Summary key stem -> (FreeForces field, unit, what).
QUANTITIES = {"free_force": ("force", "N", "free force"),
              "free_moment": ("moment", "N_m", "free moment about the origin"),
              "free_moment_cm": ("moment_cm", "N_m", "free moment about the centre of mass")}


def _cleaned(A: np.ndarray, floor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Amplitudes and phases (deg) of ``A`` (s, k, 3), 0 where below ``floor`` (s,)."""
    amp = np.abs(A)
    keep = amp > floor[:, None, None]
    return np.where(keep, amp, 0.0), np.where(keep, np.degrees(np.angle(A)), 0.0)


@dataclass(frozen=True)
class BalanceAnalysis(AnalysisResult):
    """Result of ``kind: balance``."""

    free: FreeForces
    single: bool
    sources: tuple

    def _quantity(self, stem: str):
        field, unit, _ = QUANTITIES[stem]
        floor = self.free.floor_force_N if field == "force" else self.free.floor_moment_N_m
        return _cleaned(getattr(self.free, field), floor)

    def summary(self) -> dict:
        fr = self.free
        at = (lambda x: x[0]) if self.single else (lambda x: x)
        out = self.head | ({"speed_hz": float(fr.speeds_hz[0])} if self.single
                           else {"speeds_hz": fr.speeds_hz})
        out["orders"] = fr.orders
        for stem, (_, unit, _) in QUANTITIES.items():
            amp, phase = self._quantity(stem)
            out[f"{stem}_{unit}"] = at(amp)
            out[f"{stem}_phase_deg"] = at(phase)
        tau_amp, tau_phase = _cleaned(fr.inertia_torque[:, :, None], fr.floor_moment_N_m)
        out["inertia_torque_N_m"] = at(tau_amp[:, :, 0])
        out["inertia_torque_phase_deg"] = at(tau_phase[:, :, 0])
        floor = np.c_[fr.floor_force_N, fr.floor_moment_N_m]
        mean_f = np.where(np.abs(fr.mean_force) > floor[:, :1], fr.mean_force, 0.0)
        mean_m = np.where(np.abs(fr.mean_moment) > floor[:, 1:], fr.mean_moment, 0.0)
        return out | {
            "mean_force_N": at(mean_f), "mean_moment_N_m": at(mean_m),
            "centre_of_mass_m": fr.centre_of_mass_m,
            "error_estimate": fr.error_estimate,
            "round_off_floor_N": at(fr.floor_force_N),
            "round_off_floor_N_m": at(fr.floor_moment_N_m),
            "sources": list(self.sources),
            "units": {"free_force_N": "N, the force the engine exerts on rigid supports "
                                      "(their reaction is its negative), [order][axis]",
                      "free_moment_N_m": "N m, about the frame's origin (the coordinates' "
                                         "origin), frame axes",
                      "free_moment_cm_N_m": "N m, about centre_of_mass_m (averaged over a "
                                            "revolution)",
                      "phase_deg": "the component is amplitude cos(order gamma + phase), "
                                   "gamma the crank angle (as in loads:)",
                      "mean": "order 0: with gas forces the reaction of the mean gas torque "
                              "about e1",
                      "inertia_torque_N_m": "N m about e1, [order]: the reaction of the "
                                            "reciprocating masses' inertia torque that the "
                                            "frame would receive if the load kept the crank "
                                            "speed constant; not in free_moment_N_m, as the "
                                            "model keeps the crank speed constant inside the "
                                            "engine (docs/formulations.md)",
                      "error_estimate": "relative: the FFT on half the samples against all"},
        }

    def tables(self) -> dict[str, Table]:
        fr = self.free
        cols = ["speed_hz", "order"]
        parts = []
        for stem, (_, unit, _) in QUANTITIES.items():
            cols += [f"{stem}_{a}_{unit}" for a in "xyz"]
            cols += [f"{stem}_{a}_phase_deg" for a in "xyz"]
            parts.append(self._quantity(stem))
        cols += ["inertia_torque_N_m", "inertia_torque_phase_deg"]
        tau_amp, tau_phase = _cleaned(fr.inertia_torque[:, :, None], fr.floor_moment_N_m)
        rows = []
        for s, f in enumerate(fr.speeds_hz):
            for k, order in enumerate(fr.orders):
                row = [float(f), float(order)]
                for amp, phase in parts:
                    row += [*amp[s, k], *phase[s, k]]
                rows.append(tuple(row + [tau_amp[s, k, 0], tau_phase[s, k, 0]]))
        return {"balance": Table(tuple(cols), rows)}

    def figures(self) -> dict:
        from enginemount.report.balance_plots import plot_balance, plot_balance_by_speed

        fr = self.free
        s = int(np.argmax(fr.speeds_hz))
        force, _ = self._quantity("free_force")
        moment, _ = self._quantity("free_moment_cm")
        figs = {"balance": plot_balance(fr.orders, force[s], moment[s],
                                        title=self.title("free forces and moments",
                                                         fr.speeds_hz[s]))}
        if not self.single:
            for stem, db in (("balance_by_speed", False), ("balance_by_speed_db", True)):
                figs[stem] = plot_balance_by_speed(
                    fr.speeds_hz, fr.orders, force, moment, db=db,
                    title=self.title("free forces and moments by speed"
                                     + (" (dB)" if db else "")))
        return figs

    def _largest(self, stem: str, s: int) -> str:
        amp, _ = self._quantity(stem)
        a = amp[s]
        if not a.max() > 0:
            return "none (0 within round-off)"
        k, axis = np.unravel_index(int(np.argmax(a)), a.shape)
        unit = QUANTITIES[stem][1].replace("_", " ")
        return (f"{a[k, axis]:.4g} {unit} (order {self.free.orders[k]:g}, "
                f"{'along' if stem == 'free_force' else 'about'} {'xyz'[axis]})")

    def lines(self) -> list[str]:
        fr = self.free
        unit = self.head.get("speed_unit")
        s = int(np.argmax(fr.speeds_hz))
        at = shown(float(fr.speeds_hz[s]), unit, "Hz")
        where = f"at {at}" if self.single else (
            f"at {at}, the highest of {shown(float(fr.speeds_hz.min()), unit, 'Hz')} to {at}")
        out = [f"free forces on rigid supports {where}: largest {self._largest('free_force', s)}"
               f"; free moments about the centre of mass: largest "
               f"{self._largest('free_moment_cm', s)}"]
        out.append(f"  largest free moment about the origin: {self._largest('free_moment', s)}")
        c = 1e3 * fr.centre_of_mass_m
        c = np.where(np.abs(c) <= 1e-9 * np.abs(c).max(), 0.0, c)      # round-off: 0
        out.append(f"  centre of mass (mean over a revolution) ({c[0]:.4g}, {c[1]:.4g}, "
                   f"{c[2]:.4g}) mm")
        m = fr.mean_moment[s]
        if abs(m[0]) > fr.floor_moment_N_m[s]:
            out.append(f"  order 0: moment {m[0]:.6g} N m about e1 (the reaction of the mean "
                       f"gas torque)")
        out.append(f"  included: {', '.join(self.sources)}")
        return out


def _sources(plant) -> tuple:
    e = plant.engine
    parts = ["pistons and con-rods"]
    if any(getattr(c, "counterweight", None) is not None for c in e.cylinders):
        parts.append("counterweights")
    parts.append("crankshaft")
    if e.rotors:
        parts.append(f"{len(e.rotors)} rotor{'s' if len(e.rotors) > 1 else ''}")
    out = ["inertia of the moving parts (" + ", ".join(parts) + ")"]
    if any(c.gas is not None for c in e.cylinders):
        out.append("gas forces (no net force: the reaction of the gas torque about e1)")
    if plant.loads:
        out.append(f"the problem's loads ({len(plant.loads)})")
    return tuple(out)


def check(problem: Problem, model) -> list[str]:
    """The mass matrix at the lowest and highest speed (for the centre of mass)."""
    check_mass_at(model, problem.analysis.speed_bounds())
    return []


def run(problem: Problem, model, context: RunContext) -> BalanceAnalysis:
    """Free forces and moments at every speed of the spec."""
    spec = problem.analysis
    balanced = (getattr(model, "operating_point", None) or {}).get("balanced_drive_torque_Nm",
                                                                   0.0)
    free = free_forces(model, spec.speeds(), spec.orders, spec.samples, problem.revolutions,
                       float(balanced))
    plant = model.parameters.describe(model.values())
    return BalanceAnalysis(header(problem, model), free, spec.speeds_hz is None,
                           _sources(plant))


class BalanceKind(Kind):
    """``kind: balance``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
