"""The NLP's constraint families: each a small class that adds its own rows, bounds and
labels (rockit's transcription objects: the problem stays plain data, each family
writes itself into the NLP).

Two kinds:

* a :class:`SpeedFamily` gives the same rows at every speed of the NLP, scalars of the
  scaled design ``x`` and the speed ``f`` (a symbol: one Function serves every speed):
  :class:`StabilityMargin`, the stability aggregate ``(KS(log|b|) - log rho_max) /
  |log rho_max| <= 0`` of the NLP's monodromy;
* a :class:`ConstraintFamily` gives speed-independent rows, written at the lowest
  design speed: :class:`StaticDeflections` (static limits per load case, mount and
  axis), :class:`Ratios` (parameter ratios), :class:`NaturalFrequencies` (of the
  time-averaged system), :class:`ModeWindows` (identified modes: the energy-weighted
  blend of :mod:`enginemount.design.modal`) and :class:`WindowCandidates` (every mode
  that could be a window's, :mod:`enginemount.design.windows`).

:func:`speed_families` and :func:`static_families` are the families a
:class:`~enginemount.design.problem.DesignProblem` asks for, in the NLP's row order; a new
family is a class here and a line there. Each static row is divided by its largest
finite bound when the NLP is assembled (:func:`~enginemount.design.terms.
static_functions`), so Ipopt sees O(1) rows (millimetres and rad^2/s^2 alike).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from enginemount.design.aggregate import StabilityAggregate
from enginemount.design.averaged import averaged_matrices
from enginemount.design.modal import ModeCallback
from enginemount.design.problem import DesignProblem, static_limits
from enginemount.design.symbolic import GeneralizedEigenvalues
from enginemount.design.windows import WindowCallback
from enginemount.plant.mounts import CASADI, mount_element
from enginemount.response.static import STANDARD_GRAVITY

__all__ = ["Rows", "SpeedPoint", "StaticPoint", "SpeedFamily", "ConstraintFamily",
           "StabilityMargin", "StaticDeflections", "Ratios", "NaturalFrequencies",
           "ModeWindows", "WindowCandidates", "speed_families", "static_families"]


@dataclass
class Rows:
    """Rows being assembled: each an expression ``g`` with ``lower <= g <= upper`` and a
    label; ``callbacks`` the CasADi Callbacks inside them (they must outlive the
    Functions built from the rows)."""

    g: list = field(default_factory=list)
    lower: list = field(default_factory=list)
    upper: list = field(default_factory=list)
    labels: list = field(default_factory=list)
    callbacks: list = field(default_factory=list)

    def add(self, g, lower: float, upper: float, label: str) -> None:
        self.g.append(g)
        self.lower.append(lower)
        self.upper.append(upper)
        self.labels.append(label)

    def hold(self, callback):
        """Keep ``callback`` alive with the rows; returns it."""
        self.callbacks.append(callback)
        return callback


@dataclass(frozen=True)
class SpeedPoint:
    """Where the per-speed rows are written: the model, the problem, the parameters
    ``p(x, f)``, the speed ``f`` and the NLP's monodromy ``X`` there (MX symbols)."""

    model: object
    problem: DesignProblem
    p: ca.MX
    f: ca.MX
    monodromy: ca.MX


@dataclass(frozen=True)
class StaticPoint:
    """Where the speed-independent rows are written: the model, the parameters ``p(x)``
    at the lowest design speed ``f_low`` and the time-averaged ``M_bar`` and ``K_bar``
    there (None where no family needs them)."""

    model: object
    p: ca.MX
    f_low: float
    M_bar: ca.MX | None = None
    K_bar: ca.MX | None = None

    @classmethod
    def at(cls, model, p, f_low: float, families) -> StaticPoint:
        """The point, with the averaged matrices built once if a family needs them."""
        if not any(fam.needs_mean for fam in families):
            return cls(model, p, f_low)
        M_bar, _, K_bar = averaged_matrices(model.coefficients, p, f_low)
        return cls(model, p, f_low, M_bar, K_bar)


class SpeedFamily:
    """Rows the NLP holds at every speed: :meth:`rows` gives their expressions (scalars
    of ``x`` and ``f``), ``lower`` and ``upper`` their bounds, ``names`` their names in
    the speed Function, :meth:`labels` what they are at a speed."""

    lower: tuple = ()
    upper: tuple = ()
    names: tuple = ()

    def rows(self, at: SpeedPoint, keep: list) -> list:
        """The rows' expressions; CasADi Callbacks inside them appended to ``keep``."""
        raise NotImplementedError

    def labels(self, speed_hz: float) -> list[str]:
        return [f"{name} at {speed_hz:g} Hz" for name in self.names]


class StabilityMargin(SpeedFamily):
    """``(KS(log|b|) - log rho_max) / |log rho_max| <= 0`` (one row): the stability
    aggregate (:class:`~enginemount.design.aggregate.StabilityAggregate`) of the NLP's
    monodromy, in units of the margin, so that it holds where every multiplier modulus
    is at most ``rho_max``."""

    lower, upper, names = (-np.inf,), (0.0,), ("stab",)

    def __init__(self, rho_max: float, sharpness: float):
        self.rho_max, self.sharpness = float(rho_max), float(sharpness)

    def rows(self, at: SpeedPoint, keep: list) -> list:
        agg = StabilityAggregate("stability", 2 * len(at.model.dof_names), self.sharpness)
        keep.append(agg)
        margin = abs(np.log(self.rho_max))
        return [(agg(ca.vec(at.monodromy)) - np.log(self.rho_max)) / margin]

    def labels(self, speed_hz: float) -> list[str]:
        return [f"stability aggregate at {speed_hz:g} Hz (in units of |log rho_max|)"]


class ConstraintFamily:
    """Speed-independent rows: :meth:`add` writes them into :class:`Rows`;
    ``needs_mean`` whether they use the time-averaged ``M_bar``, ``K_bar``."""

    needs_mean = False

    def add(self, rows: Rows, at: StaticPoint) -> None:
        raise NotImplementedError


class StaticDeflections(ConstraintFamily):
    """``|T_k q_s| <= max`` per bounded mount ``k`` and axis of each
    :class:`~enginemount.design.problem.StaticLimit`: ``K_mounts q_s = Q`` with the load of
    :mod:`enginemount.response.static` (gravity ``F_static``, the drive torque about e1,
    ``-M_bar [a; 0]`` of a g-load)."""

    needs_mean = True

    def __init__(self, limits):
        self.limits = tuple(limits)

    def add(self, rows, at):
        model, p = at.model, at.p
        pv = model.parameters
        mounts = pv.symbolic.mount_list()
        for lim in self.limits:
            case = lim.case
            Q = model.functions["F_static"](p) if case.gravity else ca.DM.zeros(6)
            Q = Q - ca.DM(np.r_[0, 0, 0, case.drive_torque_Nm, 0, 0])
            a = STANDARD_GRAVITY * np.asarray(case.acceleration_g, dtype=float)
            if np.any(a):
                Q = Q - ca.mtimes(at.M_bar, ca.DM(np.r_[a, 0.0, 0.0, 0.0]))
            qs = ca.solve(model.functions["K_mounts"](p), Q)
            chosen = range(len(mounts)) if lim.mounts is None else lim.mounts
            for k in chosen:
                T = ca.Function(f"T{k}", [pv.symbols], [mount_element(mounts[k]).T(CASADI)])
                d = ca.mtimes(T(p), qs)
                for ax, dmax in enumerate(lim.max_m):
                    if dmax is not None:
                        rows.add(d[ax], -dmax, dmax,
                                 f"static {case.name}: mount {k + 1} {'xyz'[ax]} (m)")


class Ratios(ConstraintFamily):
    """``lower <= p_numerator / p_denominator <= upper`` per
    :class:`~enginemount.design.problem.RatioBound`."""

    def __init__(self, ratios):
        self.ratios = tuple(ratios)

    def add(self, rows, at):
        pv = at.model.parameters
        for r in self.ratios:
            rows.add(at.p[pv.index(r.numerator)] / at.p[pv.index(r.denominator)],
                     -np.inf if r.lower is None else r.lower,
                     np.inf if r.upper is None else r.upper,
                     f"ratio {r.numerator} / {r.denominator}")


class NaturalFrequencies(ConstraintFamily):
    """``(2 pi min_hz)^2 <= lambda_i <= (2 pi max_hz)^2`` for every eigenvalue of
    ``K_bar phi = lambda M_bar phi`` (:class:`~enginemount.design.symbolic.
    GeneralizedEigenvalues`)."""

    needs_mean = True

    def __init__(self, bounds_hz):
        self.bounds_hz = tuple(bounds_hz)

    def add(self, rows, at):
        n = len(at.model.dof_names)
        geig = rows.hold(GeneralizedEigenvalues("natural", n))
        lam = geig(ca.vec(at.K_bar), ca.vec(at.M_bar))
        lo_hz, hi_hz = self.bounds_hz
        for i in range(n):
            rows.add(lam[i], 0.0 if lo_hz is None else (2 * np.pi * lo_hz) ** 2,
                     np.inf if hi_hz is None else (2 * np.pi * hi_hz) ** 2,
                     f"natural frequency {i + 1} (rad^2/s^2)")


class ModeWindows(ConstraintFamily):
    """Per :class:`~enginemount.design.problem.ModeWindow`: the blended mode's eigenvalue
    ``lambda*`` in the window (unless ``candidates``: :class:`WindowCandidates` bounds
    it) and its energy fraction ``e* >= min_fraction``
    (:class:`~enginemount.design.modal.ModeCallback`)."""

    needs_mean = True

    def __init__(self, windows, candidates: bool = False):
        self.windows, self.candidates = tuple(windows), bool(candidates)

    def add(self, rows, at):
        n = len(at.model.dof_names)
        cb = rows.hold(ModeCallback("modes", n, [w.dof for w in self.windows]))
        lam, e = cb(ca.vec(at.K_bar), ca.vec(at.M_bar))
        for i, w in enumerate(self.windows):
            if w.framed and not self.candidates:
                low, high = w.eigenvalue_bounds
                rows.add(lam[i], low, high, f"{w.mode} mode frequency (rad^2/s^2)")
            if w.min_fraction is not None:
                rows.add(e[i], w.min_fraction, 1.0 + 1e-12, f"{w.mode} mode energy fraction")


class WindowCandidates(ConstraintFamily):
    """Every mode that could be a framed window's, one row each:
    ``lambda_min <= h_ik lambda_i + (1 - h_ik) c <= lambda_max``
    (:class:`~enginemount.design.windows.WindowCallback`, the module docstring of
    :mod:`enginemount.design.windows`)."""

    needs_mean = True

    def __init__(self, windows):
        self.windows = tuple(w for w in windows if w.framed)

    def add(self, rows, at):
        n = len(at.model.dof_names)
        cb = rows.hold(WindowCallback("mode_candidates", n, [w.dof for w in self.windows]))
        lam, H = cb(ca.vec(at.K_bar), ca.vec(at.M_bar))
        for r, w in enumerate(self.windows):
            low, high = w.eigenvalue_bounds
            inside = 2 * low if w.max_hz is None else 0.5 * (low + high)
            for i in range(n):
                rows.add(H[r, i] * lam[i] + (1 - H[r, i]) * inside, low, high,
                         f"{w.mode} mode frequency (rad^2/s^2), mode {i + 1} if a "
                         "candidate")


def speed_families(problem: DesignProblem, sharpness: float) -> tuple:
    """The per-speed families of ``problem``, in the order of their rows at a speed."""
    return (StabilityMargin(problem.rho_max, sharpness),)


def static_families(problem: DesignProblem) -> tuple:
    """The speed-independent families of ``problem``, in the order of their rows."""
    out = []
    limits = static_limits(problem)
    if limits:
        out.append(StaticDeflections(limits))
    if problem.ratios:
        out.append(Ratios(problem.ratios))
    if problem.natural_frequency_bounds_hz is not None:
        out.append(NaturalFrequencies(problem.natural_frequency_bounds_hz))
    if problem.mode_windows:
        out.append(ModeWindows(problem.mode_windows, problem.window_candidates))
    if problem.window_candidates and any(w.framed for w in problem.mode_windows):
        out.append(WindowCandidates(problem.mode_windows))
    return tuple(out)
