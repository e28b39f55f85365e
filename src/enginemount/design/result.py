"""What a mount optimisation returns: :class:`OptimizationResult` and the typed records it
holds (the first round's search, the LTI pre-solve, the designs known to be lower, the
NLP's evaluation counts; its verification: :mod:`enginemount.design.verification`), each
a frozen dataclass with typed fields.

Each record's :meth:`summary` is its part of ``kind: optimize``'s ``summary.json``, with
the keys that file has always had (users' scripts read them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.design.verification import Verification

__all__ = ["LocalOptimum", "SubspaceRecord", "SearchRecord", "LTIPresolve", "KnownDesign",
           "Evaluations", "OptimizationResult"]


@dataclass(frozen=True)
class LocalOptimum:
    """A distinct local optimum of the first round: the design (SI, clipped to the
    bounds), its NLP objective and the solve's Ipopt status."""

    design: np.ndarray
    objective: float
    solver_status: str

    def summary(self, names) -> dict:
        return {"design": dict(zip(names, map(float, self.design), strict=True)),
                "objective": float(self.objective), "solver_status": self.solver_status}


@dataclass(frozen=True)
class SubspaceRecord:
    """How the tied sub-space was searched (:func:`~enginemount.design.search.
    tied_space`): its ``variables``, the ``sample`` screened (``feasible_in_sample``
    of it feasible), the local solves ``polished``, its ``design`` (the tied variables'
    names), ``wall_time_s`` and its ``local_optima``, best first."""

    variables: int
    sample: int
    feasible_in_sample: int
    polished: int
    design: tuple
    wall_time_s: float
    local_optima: tuple

    def summary(self) -> dict:
        return {"variables": self.variables, "sample": self.sample,
                "feasible_in_sample": self.feasible_in_sample, "polished": self.polished,
                "design": list(self.design), "wall_time_s": self.wall_time_s,
                "local_optima": [o.summary(self.design) for o in self.local_optima]}


@dataclass(frozen=True)
class SearchRecord:
    """How the first round searched (``starts`` other than 1): ``starts`` (``N`` or
    ``"auto"``), ``local_solves``; with ``auto`` also ``variables``, ``sample``,
    ``feasible_in_sample``, ``polished``, ``wall_time_s`` and ``subspace`` (None where
    the design is not per mount)."""

    starts: int | str
    local_solves: int
    variables: int | None = None
    sample: int | None = None
    feasible_in_sample: int | None = None
    polished: int | None = None
    wall_time_s: float | None = None
    subspace: SubspaceRecord | None = None

    def summary(self) -> dict:
        """The summary's ``search`` (its keys, in its order)."""
        if self.starts != "auto":
            return {"starts": self.starts, "local_solves": self.local_solves}
        return {"starts": "auto",
                "subspace": None if self.subspace is None else self.subspace.summary(),
                "variables": self.variables, "sample": self.sample,
                "feasible_in_sample": self.feasible_in_sample, "polished": self.polished,
                "wall_time_s": self.wall_time_s, "local_solves": self.local_solves}


@dataclass(frozen=True)
class LTIPresolve:
    """The LTI pre-solve (``lti_presolve``): the LTI optimum ``design`` (SI), its
    ``solver_status`` and ``iterations``, ``objective_lti`` (under the LTI model),
    ``objective`` (under the time-varying model), ``j_nlp`` (per design speed,
    time-varying, the NLP's discretisation) and, when verified,
    ``max_instability_factor`` on the verification speeds."""

    design: np.ndarray
    solver_status: str
    iterations: int
    objective_lti: float
    objective: float
    j_nlp: np.ndarray
    max_instability_factor: float | None = None

    def summary(self, names) -> dict:
        """The summary's ``lti_presolve``."""
        out = {"design": dict(zip(names, map(float, self.design), strict=True)),
               "solver_status": self.solver_status, "iterations": self.iterations,
               "objective_lti_model": float(self.objective_lti),
               "objective_time_varying_model": float(self.objective),
               "instability_factor_time_varying_nlp": self.j_nlp}
        if self.max_instability_factor is not None:
            out["max_instability_factor_time_varying_verified"] = self.max_instability_factor
        return out


@dataclass(frozen=True)
class KnownDesign:
    """A design the run knows with a lower NLP objective than the final one, and why it
    is not the result (``reason``)."""

    source: str
    objective: float
    reason: str

    def summary(self) -> dict:
        return {"source": self.source, "objective": self.objective, "reason": self.reason}


@dataclass(frozen=True)
class Evaluations:
    """Per-speed value and gradient evaluations of the NLP terms."""

    values: int = 0
    gradients: int = 0

    @classmethod
    def of(cls, counts: dict) -> Evaluations:
        """From an NLP's live counts (``DesignNLP.evaluations``)."""
        return cls(int(counts["values"]), int(counts["gradients"]))

    def __add__(self, other: Evaluations) -> Evaluations:
        return Evaluations(self.values + other.values, self.gradients + other.gradients)

    @property
    def total(self) -> int:
        return self.values + self.gradients

    def summary(self) -> dict:
        return {"values": self.values, "gradients": self.gradients}


@dataclass(frozen=True)
class OptimizationResult:
    """Outcome of :func:`~enginemount.design.optimizer.optimize_mounts`, with its
    independent verification.

    Attributes
    ----------
    success : bool
        Ipopt converged and the verification passed.
    message, solver_status : str
    iterations : int
    wall_time_s : float
        Of the Ipopt solves alone.
    names : tuple of str
        Design parameters.
    start, optimum : ndarray, shape (n_d,)
        Design values (SI), the optimum clipped to the bounds.
    objective_initial, objective_final : float
        N^2 or N (see :class:`~enginemount.design.problem.DesignProblem`): verified, what
        ``kind: response`` gives on the start and on the final design (the weighted sum
        of ``objective_by_speed_*``); without verification, the NLP's values.
    history : tuple of float
        Objective per Ipopt iteration, of every solve one after another.
    j_initial, j_final : ndarray, shape (s,)
        Largest multiplier modulus per design speed in the NLP's discretisation.
    verification : Verification or None
        None without verification.
    objective_evaluations : int
        NLP term evaluations (values and gradients).
    j_initial_verified : ndarray, shape (n_dense,) or None
        ``verification.instability_factor_initial_design``.
    total_force_rms_initial, total_force_rms_final : ndarray, shape (s, 3) or None
        RMS of the total transmitted force along x, y, z per design speed, N, by the
        response of ``kind: response`` (harmonic balance for hysteretic mounts, else
        collocation), for the start and the final design.
    accuracy : float
        Requested accuracy of the verification multipliers.
    rounds : int
        NLP solves of the outer loop.
    added_speeds_hz : tuple of float
        Constraint-only speeds the outer loop added, in the order added.
    steps : int
        Monodromy steps per revolution inside the NLP.
    integrator : str
    evaluations : Evaluations
    lti : LTIPresolve or None
        With ``lti_presolve``.
    local_optima : tuple of LocalOptimum
        With ``starts > 1`` or ``auto``: every distinct local optimum of the first round
        (designs equal to 1e-4 relative in the scaled box are one), feasible first, best
        first.
    history_solves : tuple of (str, int)
        The solves ``history`` holds, in order: a label (``start k`` of a multi-start,
        ``round r`` of the outer loop, ``round r, from the start`` for its retry) and
        its number of entries.
    objective_by_speed_initial, objective_by_speed_final : ndarray, shape (s,) or None
        The objective of each design speed (unweighted) by those responses.
    harmonics : int or None
        Harmonics of the NLP's harmonic balance (hysteretic mounts); None: collocation.
    response_warnings : tuple of str
        The warnings of the final design's responses (a harmonic balance's truncation
        above the accuracy, frequencies outside a dynamic table), each once, with the
        speed.
    search : SearchRecord or None
        With ``starts > 1`` or ``auto``.
    better_known : tuple of KnownDesign
        Designs of this space the run knows with an objective lower than the final one
        by more than 1e-3 relative (infeasible on the design speeds, unstable between
        them, not checked). Empty: the final design is the best the run knows.
    """

    success: bool
    message: str
    solver_status: str
    iterations: int
    wall_time_s: float
    names: tuple[str, ...]
    start: np.ndarray
    optimum: np.ndarray
    objective_initial: float
    objective_final: float
    history: tuple[float, ...]
    j_initial: np.ndarray
    j_final: np.ndarray
    verification: Verification | None = None
    objective_evaluations: int = 0
    j_initial_verified: np.ndarray | None = None
    total_force_rms_initial: np.ndarray | None = None
    total_force_rms_final: np.ndarray | None = None
    accuracy: float = 1e-9
    rounds: int = 1
    added_speeds_hz: tuple[float, ...] = ()
    steps: int = 0
    integrator: str = "gauss"
    evaluations: Evaluations = Evaluations()
    lti: LTIPresolve | None = None
    local_optima: tuple[LocalOptimum, ...] = ()
    history_solves: tuple[tuple[str, int], ...] = ()
    objective_by_speed_initial: np.ndarray | None = None
    objective_by_speed_final: np.ndarray | None = None
    harmonics: int | None = None
    response_warnings: tuple[str, ...] = ()
    search: SearchRecord | None = None
    better_known: tuple[KnownDesign, ...] = ()

    @property
    def verdict(self) -> str:
        """``success`` (verified, the best design the run knows), ``not_best_known``
        (verified, but a design with a lower objective is known: :attr:`better_known`)
        or ``failed``."""
        if not self.success:
            return "failed"
        return "not_best_known" if self.better_known else "success"
