"""The scalar outputs of a Monte Carlo, named: one :class:`Scalar` per number a sample
gives (j at each speed and its maximum over the speeds, each mode's frequency and
decoupling, each mount's static deflection per load case and axis, the force and moment
RMS at each response speed), with the values of every sample."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Scalar", "Layout", "scalars", "ranked"]


@dataclass(frozen=True)
class Scalar:
    """One named output of a sample.

    Attributes
    ----------
    output : str
        ``instability_factor``, ``max_instability_factor``, ``mode_frequency``,
        ``mode_energy_fraction``, ``static_deflection``, ``force_rms``, ``moment_rms``.
    unit : str
    where : dict
        What it is of: ``speed_hz``; ``mode``; ``load_case``, ``mount`` (from 1),
        ``axis``.
    """

    output: str
    unit: str
    where: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        """``max_instability_factor``, ``mode_frequency[bounce]``,
        ``static_deflection[gravity, mount 2, z]``, ``force_rms[30 Hz]``."""
        w = self.where
        if "speed_hz" in w:
            return f"{self.output}[{w['speed_hz']:g} Hz]"
        if "mode" in w:
            return f"{self.output}[{w['mode']}]"
        if "load_case" in w and "mount" not in w:
            return f"{self.output}[{w['load_case']}]"
        if "load_case" in w:
            return f"{self.output}[{w['load_case']}, mount {w['mount']}, {w['axis']}]"
        return self.output


@dataclass(frozen=True)
class Layout:
    """What the arrays of a run hold: the speeds, the modes' names, the load cases'
    names, the number of mounts, the response speeds."""

    speeds_hz: tuple = ()
    modes: tuple = ()
    cases: tuple = ()
    mounts: int = 0
    response_speeds_hz: tuple = ()


def scalars(arrays: dict, layout: Layout, per_speed: bool = True) -> list[tuple[Scalar,
                                                                               np.ndarray]]:
    """Every :class:`Scalar` the ``arrays`` (of :func:`~enginemount.uncertainty.outputs.
    compute_samples`, rows stacked) hold, with its values (rows,); ``per_speed=False``
    leaves out j at each speed (its maximum stays)."""
    out = []
    if "j" in arrays:
        j = arrays["j"]
        out.append((Scalar("max_instability_factor", "1"), j.max(axis=1)))
        if per_speed:
            out += [(Scalar("instability_factor", "1", {"speed_hz": float(f)}), j[:, i])
                    for i, f in enumerate(layout.speeds_hz)]
    if "mode_hz" in arrays:
        for i, name in enumerate(layout.modes):
            out.append((Scalar("mode_frequency", "Hz", {"mode": name}), arrays["mode_hz"][:, i]))
        for i, name in enumerate(layout.modes):
            out.append((Scalar("mode_energy_fraction", "1", {"mode": name}),
                        arrays["mode_fraction"][:, i]))
    if "static_m" in arrays:
        for c, case in enumerate(layout.cases):
            for m in range(layout.mounts):
                for a, axis in enumerate("xyz"):
                    out.append((Scalar("static_deflection", "m", {"load_case": case,
                                                                   "mount": m + 1,
                                                                   "axis": axis}),
                                arrays["static_m"][:, c, m, a]))
    if "force_rms_N" in arrays:
        for key, name, unit in (("force_rms_N", "force_rms", "N"),
                                ("moment_rms_Nm", "moment_rms", "N m")):
            out += [(Scalar(name, unit, {"speed_hz": float(f)}), arrays[key][:, i])
                    for i, f in enumerate(layout.response_speeds_hz)]
    return out


def ranked(arrays: dict, layout: Layout) -> list[tuple[Scalar, np.ndarray]]:
    """The outputs the Sobol' indices rank the inputs for: j's maximum over the speeds,
    every mode's frequency and decoupling, each load case's largest mount deflection
    (any mount and axis, m) and the force RMS at each response speed."""
    out = [s for s in scalars(arrays, layout, per_speed=False)
           if s[0].output not in ("static_deflection", "moment_rms")]
    if "static_m" in arrays:
        for c, case in enumerate(layout.cases):
            d = np.abs(arrays["static_m"][:, c]).reshape(len(arrays["static_m"]), -1)
            out.append((Scalar("largest_static_deflection", "m", {"load_case": case}),
                        d.max(axis=1)))
    return out
