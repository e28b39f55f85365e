"""What a mount design optimises: variables, objective, constraints (frozen data only).

A :class:`DesignVariable` sets one or several model parameters: ``parameters[i] =
factors[i] * value``. One variable for a group of mounts ties their values; a factor
of -1 mirrors a position (e.g. ``mounts[0].position.y`` and ``mounts[1].position.y``
with factors ``[1, -1]``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from enginemount.response.static import LoadCase

__all__ = ["OBJECTIVES", "objective_unit", "INTEGRATORS", "NLP_INTEGRATORS", "MODE_DOFS",
           "DesignVariable", "StaticLimit", "RatioBound", "ModeWindow", "DesignProblem",
           "speed_weights", "static_limits"]

#: ``total_mean_square``: mean |F_total|^2 + mean |M_total|^2 / L^2 (N^2);
#: ``mount_rms_sum``: sum over mounts and axes of the force RMS (N);
#: ``order_mean_square``: the mean square of the total force and moment / L at the
#: chosen engine orders only (N^2).
#: Each of the dynamic part (orders > 0: the forces minus their means over the period),
#: unless ``DesignProblem.include_static`` adds the static part (order 0).
OBJECTIVES = ("total_mean_square", "mount_rms_sum", "order_mean_square")


def objective_unit(objective: str) -> str:
    """The unit of an :data:`OBJECTIVES` value: ``N`` or ``N^2``."""
    return "N" if objective == "mount_rms_sum" else "N^2"


#: Monodromy inside the NLP: ``rk4`` (the reference) or ``gauss`` (Gauss-Legendre).
INTEGRATORS = ("gauss", "rk4")
#: The integrator of :mod:`enginemount.monodromy.integrators` each of :data:`INTEGRATORS`
#: names: its object sets the NLP's step graph (:mod:`enginemount.design.monodromy_block`)
#: and, through the Floquet engine, its default step count.
NLP_INTEGRATORS = {"gauss": "gauss16", "rk4": "rk4"}

#: Mode names of the rigid-body modes, by the DOF that dominates their kinetic energy.
MODE_DOFS = {"fore_aft": 0, "lateral": 1, "bounce": 2, "roll": 3, "pitch": 4, "yaw": 5}


@dataclass(frozen=True)
class DesignVariable:
    """One design variable within ``[lower, upper]``, starting at ``start``.

    ``parameter`` names one model parameter, or a tuple of them set together
    (``parameters[i] = factors[i] * value``; ``factors`` default to 1).
    """

    parameter: str | tuple
    lower: float
    upper: float
    start: float
    factors: tuple | None = None

    @property
    def parameters(self) -> tuple:
        return (self.parameter,) if isinstance(self.parameter, str) else tuple(self.parameter)

    @property
    def weights(self) -> tuple:
        return self.factors if self.factors is not None else (1.0,) * len(self.parameters)

    @property
    def label(self) -> str:
        """What its value is, as an equation of the parameters it sets
        (``value = parameters[i] / factors[i]``): ``a``, ``a = b`` (tied),
        ``a = -b`` (mirrored), ``a = b/0.5``; a lone factor other than 1 as ``a/2``. The
        value shown beside it is the first parameter's wherever its factor is 1.
        (Until 2026-12-17 ``a+b`` and ``a-b``, which read as a sum and a difference.)"""
        terms = []
        for name, w in zip(self.parameters, self.weights, strict=True):
            sign = "-" if w < 0 else ""
            scale = "" if abs(w) == 1 else f"/{abs(w):g}"
            terms.append(f"{sign}{name}{scale}")
        return " = ".join(terms)


@dataclass(frozen=True)
class StaticLimit:
    """``|deflection| <= max_m`` per axis (None: free) of the chosen mounts (None: all)
    under a static load case (:class:`~enginemount.response.static.LoadCase`)."""

    case: object
    max_m: tuple = (None, None, None)
    mounts: tuple | None = None


@dataclass(frozen=True)
class RatioBound:
    """``lower <= value(numerator) / value(denominator) <= upper`` (None: free) for two
    model parameters, e.g. a stiffness rate ratio ``k_x / k_z``."""

    numerator: str
    denominator: str
    lower: float | None = None
    upper: float | None = None


@dataclass(frozen=True)
class ModeWindow:
    """The rigid-body mode dominated by ``dof`` (a :data:`MODE_DOFS` name) has its
    undamped frequency in ``[min_hz, max_hz]`` and, if ``min_fraction`` is set, at
    least that kinetic-energy fraction in ``dof`` (decoupling)."""

    mode: str
    min_hz: float | None = None
    max_hz: float | None = None
    min_fraction: float | None = None

    @property
    def dof(self) -> int:
        return MODE_DOFS[self.mode]

    @property
    def framed(self) -> bool:
        """Whether it bounds the frequency (min_hz or max_hz)."""
        return self.min_hz is not None or self.max_hz is not None

    @property
    def eigenvalue_bounds(self) -> tuple[float, float]:
        """``(lambda_min, lambda_max)`` = ``(2 pi min_hz)^2, (2 pi max_hz)^2`` in
        rad^2/s^2, 0 and inf where not given."""
        return (0.0 if self.min_hz is None else (2 * np.pi * self.min_hz) ** 2,
                np.inf if self.max_hz is None else (2 * np.pi * self.max_hz) ** 2)


@dataclass(frozen=True)
class DesignProblem:
    """What to optimise.

    Attributes
    ----------
    design : tuple of DesignVariable
    speeds_hz : tuple of float
        Operating speeds of the objective (and of the stability constraint).
    weights : tuple of float or None
        Relative weight of each speed in the objective, normalised to sum to 1
        (:func:`speed_weights`; default: equal).
    objective : str
        One of :data:`OBJECTIVES`.
    orders : tuple of int
        Engine orders of ``order_mean_square``.
    include_static : bool
        Whether the objective includes the static part of the forces (order 0, their
        means over the period: the mounts' share of the mean gas torque, which no mount
        design changes in the total). Default False: the dynamic part, orders > 0.
    moment_length : float
        ``L`` (m) weighting the moment against the force.
    rho_max : float
        Bound on every multiplier modulus at every speed.
    max_static_deflection : float or None
        Bound on every mount's static deflection under gravity, every axis, m.
    static_limits : tuple of StaticLimit
    ratios : tuple of RatioBound
    mode_windows : tuple of ModeWindow
    natural_frequency_bounds_hz : (float or None, float or None) or None
        Bounds on every undamped natural frequency of the time-averaged system, Hz.
    intervals, degree : int
        Collocation mesh inside the NLP (viscous mounts).
    harmonics : int or None
        With hysteretic mounts (loss factor, dynamic tables) the NLP's forced response is
        the harmonic balance of ``kind: response`` (:mod:`enginemount.design.hill`) with
        ``2 harmonics`` harmonics, as that kind's ``harmonics``; default: the truncation
        its adaptive harmonic balance reaches at the start design.
    integrator : {"gauss", "rk4"}
        Monodromy inside the NLP.
    steps : tuple of int or None
        Steps per revolution inside the NLP, per speed (default: from the adaptive
        Floquet engine at the start design, see :mod:`enginemount.design.nlp`).
    max_iter : int
        Ipopt iterations per round.
    rounds : int
        Most NLP solves of the outer loop (1: no speed is added).
    sharpness : float or None
        ``r`` of the stability aggregate (default: from ``rho_max``, see
        :func:`~enginemount.design.nlp.default_sharpness`).
    revolutions : int
        Crank revolutions of the forced period (2 for a four-stroke cycle): the
        objective's response and mean squares cover them; the stability constraint stays
        on the one-revolution monodromy (the period of M, D, K).
    starts : int or "auto"
        The first round (:mod:`enginemount.design.rounds`): 1, a local solve from the
        start; ``N``, local solves from the given start and ``N - 1`` points of a Latin
        hypercube in the scaled box (seeded, so reproducible); ``"auto"``, the global
        search (:mod:`enginemount.design.search`: the tied sub-space, a screened
        space-filling sample, the best polished). The best feasible design goes on
        (outer loop, verification), and every distinct local optimum is reported.
        Default 1 here (a local solve); the problem file's default is ``auto``.
    window_candidates : bool
        Frequency windows on every mode that could be the window's
        (:mod:`enginemount.design.windows`: conservative) instead of the energy-weighted
        blend of :mod:`enginemount.design.modal`. The optimiser switches to them for a
        round when the blend's optimum breaks a window (:func:`optimize_mounts`).
    lti_presolve : bool
        First solve the NLP of the LTI model (M, D, K averaged over a revolution, the
        forcing periodic) and start the time-varying solve from its optimum; its design
        and its verified stability under the time-varying model are reported.
    """

    design: tuple
    speeds_hz: tuple
    weights: tuple | None = None
    objective: str = "total_mean_square"
    orders: tuple = ()
    include_static: bool = False
    moment_length: float = 1.0
    rho_max: float = 0.999
    max_static_deflection: float | None = None
    static_limits: tuple = ()
    ratios: tuple = ()
    mode_windows: tuple = ()
    natural_frequency_bounds_hz: tuple | None = None
    intervals: int = 24
    degree: int = 4
    harmonics: int | None = None
    integrator: str = "gauss"
    steps: tuple | None = None
    max_iter: int = 100
    rounds: int = 4
    sharpness: float | None = None
    lti_presolve: bool = False
    starts: int | str = 1
    revolutions: int = 1
    window_candidates: bool = False
    extra_speeds_hz: tuple = field(default=())

    def all_speeds(self) -> np.ndarray:
        """The objective's speeds followed by the constraint-only speeds, Hz."""
        return np.r_[np.asarray(self.speeds_hz, float), np.asarray(self.extra_speeds_hz, float)]


def speed_weights(problem: DesignProblem) -> np.ndarray:
    """Weight of each objective speed, summing to 1 (default: equal): the objective is
    a weighted mean over the speeds, in the unit of one speed's, whatever the scale of
    the weights given (``[1, 2, 1]`` is ``[0.25, 0.5, 0.25]``)."""
    if problem.weights is None:
        return np.full(len(problem.speeds_hz), 1.0 / len(problem.speeds_hz))
    w = np.asarray(problem.weights, dtype=float)
    return w / w.sum()


def static_limits(problem: DesignProblem) -> tuple:
    """The problem's static limits, ``max_static_deflection`` first (every mount and
    axis under gravity), as the NLP (:class:`~enginemount.design.constraints.
    StaticDeflections`) and the verification (:func:`~enginemount.design.verify.
    static_limit_check`) pose them."""
    limits = list(problem.static_limits)
    if problem.max_static_deflection is not None:
        dm = problem.max_static_deflection
        limits.insert(0, StaticLimit(LoadCase("gravity"), (dm, dm, dm)))
    return tuple(limits)
