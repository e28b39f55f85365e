"""``kind: modes``: the six rigid-body modes of the engine on its mounts.

The undamped modes of ``K phi = w^2 M_bar phi`` with ``M_bar`` the mass matrix averaged
over one revolution (the mean of ``M(t)``, which depends on the crank angle only) and
``K`` the mean stiffness (the mounts, plus the inertial stiffness of the consistent
formulation), without gyroscopic terms: the linearisation about q = 0 in the documented
Cardan chart. For each mode: frequency, shape, kinetic-energy fraction per DOF
``e_k = phi_k (M_bar phi)_k / (phi^T M_bar phi)`` (they sum to 1) and the dominant DOF
(the decoupling). The torque-roll axis is the direction ``J^-1 e1`` in which the free
rigid body turns under a torque about the crank axis (``J`` the inertia about the centre
of mass: the rotational block of ``M_bar^-1``).

With ``gyroscopic: true`` the modes at ``speed_hz`` include the mean velocity matrix
without the mount damping (the gyroscopic terms of the spinning crank): complex modes of
``M_bar s^2 + G_bar s + K = 0``, reported by their frequency ``|Im s| / 2 pi``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import AnalysisResult, Kind, RunContext, header
from enginemount.errors import ModelError
from enginemount.models.averaged import mean_matrices
from enginemount.preparation.axes import (
    ElasticCentre,
    TorqueRollAxis,
    elastic_centre,
    torque_roll_line,
)
from enginemount.preparation.model import check_mass_at
from enginemount.problem.build import Problem
from enginemount.report.tables import Table

__all__ = ["ModesKind", "RigidBodyModes", "ModesAnalysis", "rigid_body_modes", "torque_roll_axis",
           "check", "run"]


@dataclass(frozen=True)
class RigidBodyModes:
    """Undamped rigid-body modes, by ascending frequency.

    Attributes
    ----------
    frequency_hz : ndarray, shape (6,)
    shapes : ndarray, shape (6, 6)
        ``shapes[i]`` is mode ``i``, scaled to a largest component of +1 (m and rad).
    energy : ndarray, shape (6, 6)
        ``energy[i, k]``: kinetic-energy fraction of DOF ``k`` in mode ``i`` (rows sum
        to 1).
    dof_names : tuple of str
    torque_roll_axis : ndarray, shape (3,)
        Unit vector ``J^-1 e1 / |J^-1 e1|`` in frame axes.
    tra_angle_deg : ndarray, shape (6,)
        Angle between each mode's rotation axis and the torque-roll axis, deg (0 to 90;
        NaN for a mode without rotation).
    gyroscopic_hz : ndarray or None
        Frequencies of the modes with gyroscopic terms at ``speed_hz`` (ascending).
    speed_hz : float or None
    """

    frequency_hz: np.ndarray
    shapes: np.ndarray
    energy: np.ndarray
    dof_names: tuple
    torque_roll_axis: np.ndarray
    tra_angle_deg: np.ndarray
    gyroscopic_hz: np.ndarray | None = None
    speed_hz: float | None = None

    def dominant(self, i: int) -> tuple[str, float]:
        """The DOF with the largest energy fraction in mode ``i``, and that fraction."""
        k = int(np.argmax(self.energy[i]))
        return self.dof_names[k], float(self.energy[i, k])


def torque_roll_axis(M: np.ndarray) -> np.ndarray:
    """Unit direction of the rigid body's rotation under a torque about e1: the
    rotational part of ``M^-1 [0, 0, 0, 1, 0, 0]``."""
    a = np.linalg.solve(M, np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0]))[3:]
    return a / np.linalg.norm(a)


def rigid_body_modes(M: np.ndarray, K: np.ndarray, dof_names=("u1", "u2", "u3", "phi1",
                                                                 "phi2", "phi3"),
                     G: np.ndarray | None = None, speed_hz: float | None = None
                     ) -> RigidBodyModes:
    """Modes of ``K phi = w^2 M phi`` (symmetric parts; ``M`` positive definite).

    Raises :class:`ModelError` when ``K`` has a negative eigenvalue (the engine is not
    held: it would tip over on its mounts).
    """
    M = 0.5 * (M + M.T)
    K = 0.5 * (K + K.T)
    L = np.linalg.cholesky(M)
    Li = np.linalg.inv(L)
    lam, Y = np.linalg.eigh(Li @ K @ Li.T)
    if lam.min() < -1e-9 * max(abs(lam).max(), 1e-300):
        raise ModelError(f"the mean stiffness matrix has a negative eigenvalue "
                         f"({lam.min():.3g} 1/s^2): the engine is not held by its mounts")
    phi = (Li.T @ Y).T                      # rows: modes, M-orthonormal
    freq = np.sqrt(np.maximum(lam, 0.0)) / (2 * np.pi)
    Mphi = phi @ M                          # (M phi_i)_k, M symmetric
    energy = phi * Mphi / np.sum(phi * Mphi, axis=1, keepdims=True)
    k = np.argmax(np.abs(phi), axis=1)
    shapes = phi / phi[np.arange(len(phi)), k][:, None]
    tra = torque_roll_axis(M)
    rot = shapes[:, 3:6]
    norm = np.linalg.norm(rot, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosang = np.abs(rot @ tra) / norm
    angle = np.where(norm > 1e-12 * np.abs(shapes).max(axis=1),
                     np.degrees(np.arccos(np.clip(cosang, 0.0, 1.0))), np.nan)
    gyro = None
    if G is not None:
        n = M.shape[0]
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(M, K), -np.linalg.solve(M, G)]])
        s = np.linalg.eigvals(A)
        gyro = np.sort(np.abs(s[s.imag > 0].imag) / (2 * np.pi))
    return RigidBodyModes(freq, shapes, energy, tuple(dof_names), tra, angle, gyro, speed_hz)


@dataclass(frozen=True)
class ModesAnalysis(AnalysisResult):
    """Result of ``kind: modes``."""

    modes: RigidBodyModes
    #: the torque-roll axis as a line and the mounts' elastic centre (preparation/axes.py)
    tra_line: TorqueRollAxis | None = None
    centre: ElasticCentre | None = None

    def rows(self) -> list[dict]:
        m = self.modes
        out = []
        for i, f in enumerate(m.frequency_hz):
            name, frac = m.dominant(i)
            angle = m.tra_angle_deg[i]
            out.append({"frequency_hz": float(f), "shape": m.shapes[i],
                        "kinetic_energy_fraction": m.energy[i],
                        "dominant_dof": {"dof": name, "fraction": frac},
                        "angle_to_torque_roll_axis_deg": None if np.isnan(angle)
                        else float(angle)})
        return out

    def summary(self) -> dict:
        m = self.modes
        out = self.head | {
            "modes": self.rows(),
            "torque_roll_axis": m.torque_roll_axis,
            "units": {"frequency_hz": "Hz", "shape": "m, m, m, rad, rad, rad (largest "
                      "component 1)", "kinetic_energy_fraction": "dimensionless, per DOF, "
                      "sums to 1", "torque_roll_axis": "unit vector in frame axes"},
        }
        if m.gyroscopic_hz is not None:
            out["gyroscopic"] = {"speed_hz": m.speed_hz,
                                 "frequency_hz": m.gyroscopic_hz}
        return out | self._axes()

    def _axes(self) -> dict:
        out = {}
        if self.tra_line is not None:
            t = self.tra_line
            out["torque_roll_axis_line"] = {"point_m": t.point_m, "direction": t.direction,
                                            "angle_to_crank_axis_deg": t.angle_to_crank_deg}
        if self.centre is not None:
            out["elastic_centre"] = {"point_m": self.centre.point_m,
                                     "residual_m": self.centre.residual_m}
        return out

    def tables(self) -> dict[str, Table]:
        m = self.modes
        cols = (["mode", "frequency_hz", "dominant_dof", "dominant_fraction_dimless",
                 "angle_to_torque_roll_axis_deg"]
                + [f"shape_{n}_{u}" for n, u in zip(m.dof_names, ("m",) * 3 + ("rad",) * 3,
                                                    strict=True)]
                + [f"energy_{n}_dimless" for n in m.dof_names])
        rows = []
        for i, d in enumerate(self.rows()):
            angle = d["angle_to_torque_roll_axis_deg"]
            rows.append((i + 1, d["frequency_hz"], d["dominant_dof"]["dof"],
                         d["dominant_dof"]["fraction"], "" if angle is None else angle,
                         *m.shapes[i], *m.energy[i]))
        return {"modes": Table(tuple(cols), rows)}

    def figures(self) -> dict:
        from enginemount.report.plotting import plot_mode_energy  # matplotlib on demand

        return {"modes": plot_mode_energy(self.modes, title=f"{self.head['name']}: "
                                                            f"rigid-body modes "
                                                            f"({self.head['formulation']})")}

    def lines(self) -> list[str]:
        m = self.modes
        f = [d["frequency_hz"] for d in self.rows()]
        span = f"{min(f):.4g} to {max(f):.4g} Hz" if f else "none"
        axis = "" if self.tra_line is None else \
            f"; torque-roll axis {self.tra_line.angle_to_crank_deg:.2f} deg from the crank axis"
        out = [f"{len(f)} rigid-body modes from {span} (mean M over a revolution, no "
               f"gyroscopic terms){axis}"]
        for i, d in enumerate(self.rows()):
            angle = d["angle_to_torque_roll_axis_deg"]
            tra = "" if angle is None else f", {angle:.1f} deg from the torque-roll axis"
            out.append(f"  mode {i + 1}: {d['frequency_hz']:.4g} Hz, "
                       f"{d['dominant_dof']['dof']} {100 * d['dominant_dof']['fraction']:.1f} % "
                       f"of the kinetic energy{tra}")
        if m.gyroscopic_hz is not None:
            out.append(f"  with gyroscopic terms at {m.speed_hz:g} Hz: "
                       + ", ".join(f"{f:.4g}" for f in m.gyroscopic_hz) + " Hz")
        if self.tra_line is not None:
            t = self.tra_line
            out.append(f"  torque-roll axis: through the centre of mass "
                       f"{_triple(1e3 * t.point_m, '.1f')} mm along "
                       f"{_triple(t.direction, '.4f')}, {t.angle_to_crank_deg:.2f} deg from "
                       f"the crank axis")
        if self.centre is not None:
            out.append(f"  elastic centre {_triple(1e3 * self.centre.point_m, '.1f')} mm "
                       f"(a force there turns the engine as if {1e3 * self.centre.residual_m:.3g}"
                       f" mm away: 0 for an exact elastic centre)")
        return out


def _triple(v, fmt: str) -> str:
    """``(x, y, z)`` with each entry in ``fmt`` (no ``-0.0``)."""
    return "(" + ", ".join(format(float(x) + 0.0, fmt).replace("-0.0", "0.0")
                           if abs(float(x)) < 5e-13 else format(float(x), fmt)
                           for x in v) + ")"


def _speed(problem: Problem) -> float | None:
    return problem.analysis.speed_hz


def check(problem: Problem, model) -> list[str]:
    """The mass matrix at the speed (its mean does not depend on it)."""
    check_mass_at(model, [_speed(problem)])
    return []


def run(problem: Problem, model, context: RunContext) -> ModesAnalysis:
    """The six modes (and, with ``gyroscopic``, the complex modes at ``speed_hz``)."""
    spec = problem.analysis
    speed = _speed(problem)
    values = model.values({} if speed is None else {"speed_hz": speed})
    M, K = mean_matrices(model, values)
    G = None
    if spec.gyroscopic:
        system = model.system(values)
        c = system.evaluate(np.arange(64) * (system.period / 64))
        G = c.D.mean(axis=0) - np.array(model.functions["C_mounts"](values), dtype=float)
    modes = rigid_body_modes(M, K, model.dof_names, G, speed if spec.gyroscopic else None)
    K_m = np.array(model.functions["K_mounts"](values), dtype=float)
    return ModesAnalysis(header(problem, model), modes, torque_roll_line(M),
                         elastic_centre(K_m))


class ModesKind(Kind):
    """``kind: modes``: :func:`check` and :func:`run` of this module."""

    def check(self, problem: Problem, model) -> list[str]:
        return check(problem, model)

    def run(self, problem: Problem, model, context: RunContext):
        return run(problem, model, context)
