"""Mount design by Ipopt: least transmitted force, free of parametric instability.

The design variables are named model parameters (mount stiffness, damping, positions)
with bounds; :mod:`enginemount.design.nlp` builds the NLP (collocated periodic response
and mount forces, RK4 monodromy and its multiplier moduli per speed of the grid). Ipopt
gets exact first derivatives by automatic differentiation (limited-memory Hessian).
The first round is a local solve, ``N`` of them, or the global search of ``starts:
auto`` (:mod:`enginemount.design.search`); the outer loop runs from its best designs
(:mod:`enginemount.design.rounds`). Every optimum is then verified without the
optimiser's discretisation (:mod:`enginemount.design.verify`): the multipliers of the
start and of the final design on a speed grid four times denser by the adaptive Floquet
engine (its own step count, at ``accuracy``), the objective by shooting, and the RMS of
the total transmitted force per design speed before and after. Ctrl-C during the solve
raises ``KeyboardInterrupt`` (:mod:`enginemount.design.interrupt`), never a result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from enginemount.design.ipopt import solve_round, solve_starts_serially
from enginemount.design.nlp import DesignNLP, design_functions
from enginemount.design.problem import OBJECTIVES, DesignProblem, DesignVariable
from enginemount.design.rounds import Run, first_round, latin_hypercube, settle
from enginemount.design.search import screen_serially
from enginemount.design.verdict import better_known, verify_optimum
from enginemount.design.verify import dense_stability_check, objective_value

__all__ = ["DesignVariable", "DesignProblem", "OptimizationResult", "optimize_mounts",
           "objective_value", "design_functions", "OBJECTIVES", "solve_round",
           "solve_starts_serially", "latin_hypercube"]


@dataclass(frozen=True)
class OptimizationResult:
    """Outcome of :func:`optimize_mounts`, with its independent verification.

    Attributes
    ----------
    success : bool
        Ipopt converged and the verification passed.
    message, solver_status : str
    iterations : int
    wall_time_s : float
        Of the Ipopt solve alone.
    names : tuple of str
        Design parameters.
    start, optimum : ndarray, shape (n_d,)
        Design values (SI), the optimum clipped to the bounds.
    objective_initial, objective_final : float
        N^2 or N (see :class:`DesignProblem`): verified, what ``kind: response`` gives on
        the start and on the final design (the weighted sum of
        ``objective_by_speed_*``); without verification, the NLP's values.
    history : tuple of float
        Objective per Ipopt iteration, of every solve one after another.
    history_solves : tuple of (str, int)
        The solves ``history`` holds, in order: a label (``start k`` of a multi-start,
        ``round r`` of the outer loop, ``round r, from the start`` for its retry) and
        its number of entries.
    j_initial, j_final : ndarray, shape (s,)
        Largest multiplier modulus per design speed in the NLP's discretisation.
    verification : dict
        ``speeds_hz`` (the 4x denser grid), ``instability_factor`` and
        ``error_estimate`` (final design), ``max_instability_factor``,
        ``rho_max_satisfied``, ``natural_frequencies_hz``, ``objective_optimizer`` and
        ``objective_optimizer_initial`` (the NLP's objective of the final and the start
        design), ``objective_method`` (of ``kind: response``), ``objective_by_shooting``
        (viscous mounts; None with hysteretic ones), ``objective_reference`` (shooting's,
        or the response's harmonic balance), ``objective_relative_difference`` (of the
        optimiser's from it) and ``instability_factor_initial_design`` (start design,
        same grid); empty without verification.
    objective_evaluations : int
    j_initial_verified : ndarray, shape (n_dense,) or None
        ``verification["instability_factor_initial_design"]``.
    total_force_rms_initial, total_force_rms_final : ndarray, shape (s, 3) or None
        RMS of the total transmitted force along x, y, z per design speed, N, by the
        response of ``kind: response`` (harmonic balance for hysteretic mounts, else
        collocation), for the start and the final design.
    objective_by_speed_initial, objective_by_speed_final : ndarray, shape (s,) or None
        The objective of each design speed (unweighted) by those responses.
    response_warnings : tuple of str
        The warnings of the final design's responses (a harmonic balance's truncation
        above the accuracy, frequencies outside a dynamic table), each once, with the
        speed.
    accuracy : float
        Requested accuracy of the verification multipliers.
    rounds : int
        NLP solves of the outer loop.
    added_speeds_hz : tuple of float
        Constraint-only speeds the outer loop added, in the order added.
    steps : int
        Monodromy steps per revolution inside the NLP.
    harmonics : int or None
        Harmonics of the NLP's harmonic balance (hysteretic mounts); None: collocation.
    integrator : str
    evaluations : dict
        Per-speed value and gradient evaluations of the NLP terms.
    local_optima : tuple of (design, objective, solver_status)
        With ``starts > 1`` or ``auto``: every distinct local optimum of the first round
        (designs equal to 1e-4 relative in the scaled box are one), feasible first, best
        first.
    search : dict or None
        With ``starts > 1`` or ``auto``: how the first round searched
        (:mod:`enginemount.design.rounds`): ``starts``, ``local_solves``; with ``auto``
        also ``variables``, ``sample``, ``feasible_in_sample``, ``polished``,
        ``wall_time_s`` and ``subspace`` (the same of the tied sub-space, with its
        ``design`` and ``local_optima``; None where the design is not per mount).
    better_known : tuple of dict
        Designs of this space the run knows with an objective lower than the final one
        by more than 1e-3 relative (``source``, ``objective``, ``reason`` why it is not
        the result: infeasible on the design speeds, unstable between them, not
        checked). Empty: the final design is the best the run knows.
    lti : dict or None
        With ``lti_presolve``: the LTI optimum ``design``, its ``solver_status``,
        ``objective_lti`` (its objective under the LTI model), ``objective`` (under the
        time-varying model), ``j_nlp`` (per design speed, time-varying, the NLP's
        discretisation) and, when verified, ``max_instability_factor`` on the
        verification speeds.
    """

    success: bool
    message: str
    solver_status: str
    iterations: int
    wall_time_s: float
    names: tuple
    start: np.ndarray
    optimum: np.ndarray
    objective_initial: float
    objective_final: float
    history: tuple
    j_initial: np.ndarray          # per speed, at the start design (NLP discretisation)
    j_final: np.ndarray
    verification: dict = field(default_factory=dict)
    objective_evaluations: int = 0
    j_initial_verified: np.ndarray | None = None
    total_force_rms_initial: np.ndarray | None = None
    total_force_rms_final: np.ndarray | None = None
    accuracy: float = 1e-9
    rounds: int = 1
    added_speeds_hz: tuple = ()
    steps: int = 0
    integrator: str = "gauss"
    evaluations: dict = field(default_factory=dict)
    lti: dict | None = None
    local_optima: tuple = ()
    history_solves: tuple = ()
    objective_by_speed_initial: np.ndarray | None = None
    objective_by_speed_final: np.ndarray | None = None
    harmonics: int | None = None
    response_warnings: tuple = ()
    search: dict | None = None
    better_known: tuple = ()

    @property
    def verdict(self) -> str:
        """``success`` (verified, the best design the run knows), ``not_best_known``
        (verified, but a design with a lower objective is known: :attr:`better_known`)
        or ``failed``."""
        if not self.success:
            return "failed"
        return "not_best_known" if self.better_known else "success"




def optimize_mounts(model, problem: DesignProblem, verify: bool = True,
                    accuracy: float = 1e-9, stability_check=None,
                    solve_starts=None, threads: int = 1) -> OptimizationResult:
    """Solve the mount design problem with Ipopt and verify the optimum.

    Parameters
    ----------
    model : EngineModel
    problem : DesignProblem
        ``problem.starts``: 1 (a local solve from the start), ``N`` (``N`` local solves)
        or ``"auto"`` (the global search, :mod:`enginemount.design.search`); then the
        outer loop (:mod:`enginemount.design.rounds`).
    verify : bool
        Run the outer loop and the independent verification (module docstring) and the
        force RMS per speed before and after; without it only the first round is solved,
        ``verification`` is empty and the ``*_verified`` / ``total_force_rms_*`` fields
        are None.
    accuracy : float
        Requested accuracy of the adaptive Floquet engine in the verification (the
        multipliers of the start and of the final design on the dense grid). The NLP's
        own step count is ``problem.steps`` (default: from the Floquet engine at
        1e-9, times 1.5). Default 1e-9.
    stability_check : callable, optional
        ``stability_check(values) -> (speeds_hz, j, error_estimate)``: the outer loop's
        and the verification's stability test of parameter values (default: the
        adaptive Floquet engine on the 4x denser grid).
    threads : int
        The NLP's speeds evaluated on this many threads (:class:`DesignNLP`); the
        result does not depend on it.
    solve_starts : callable, optional
        ``solve_starts(nlp, speeds, weights, points, f0) -> [(x, stats, status), ...]``
        (one per row of ``points``, in order): how the first round's local solves run
        (``problem.starts`` > 1 or ``auto``). Default :func:`solve_starts_serially`;
        ``enginemount.analyses.starts.parallel_starts(executor, model)`` runs them on an
        executor, with the same result. If it has a method ``screen(nlp, speeds,
        weights, points) -> [(f, g), ...]``, that screens the sample of ``auto``
        (default :func:`~enginemount.design.search.screen_serially`).

    Returns
    -------
    OptimizationResult

    Raises
    ------
    KeyboardInterrupt
        If SIGINT (Ctrl-C) arrives during the Ipopt solve; Ipopt is stopped at its next
        iteration and no result is returned.
    """
    nlp = DesignNLP(model, problem, threads=threads)
    dm = nlp.dmap
    if stability_check is None:
        stability_check = dense_stability_check(model, problem, accuracy)
    speeds, weights = nlp.grid()
    x0 = dm.to_x(dm.start)
    f0 = nlp.evaluate(x0, speeds, weights)[0]
    if not np.isfinite(f0) or f0 <= 0:
        f0 = 1.0
    j0 = nlp.instability_factors(x0, problem.speeds_hz)
    run = Run(model, problem, nlp, f0, threads, stability_check, verify)
    lti, x_first = None, x0
    if problem.lti_presolve:
        lti, x_first = _lti_presolve(run, x0)
    solve_starts = solve_starts or solve_starts_serially
    candidates, local_optima, search = first_round(
        run, x_first, solve_starts, getattr(solve_starts, "screen", screen_serially))
    best, settled = settle(run, candidates)
    nlp = run.nlp
    xopt = np.clip(dm.to_d(best.x), dm.lower, dm.upper)
    fopt = nlp.evaluate(dm.to_x(xopt), speeds, weights)[0]
    j1 = nlp.instability_factors(dm.to_x(xopt), problem.speeds_hz)
    result = OptimizationResult(best.ok, "Ipopt: " + best.status + best.note, best.status,
                                run.iterations, run.wall, dm.names, dm.start, xopt, f0, fopt,
                                tuple(run.history), j0, j1, {},
                                int(nlp.evaluations["values"] + nlp.evaluations["gradients"]),
                                accuracy=accuracy, rounds=best.rounds,
                                added_speeds_hz=best.extra, steps=nlp.steps,
                                integrator=problem.integrator, harmonics=nlp.harmonics,
                                evaluations=dict(nlp.evaluations), lti=lti,
                                local_optima=local_optima, history_solves=tuple(run.solves),
                                search=search)
    if not verify:
        return result
    result = verify_optimum(model, problem, result, nlp, stability_check, best.check)
    return better_known(result, problem, nlp, candidates, settled, x0)


def _lti_presolve(run: Run, x0):
    """The LTI model's optimum (``lti_presolve``): the summary's record of it, and the
    first round's start (the optimum if its solve succeeded, else ``x0``)."""
    model, problem, nlp = run.model, run.problem, run.nlp
    dm = nlp.dmap
    speeds, weights = nlp.grid()
    t0 = time.perf_counter()
    lti_nlp = DesignNLP(model, problem, constant=True, threads=run.threads)
    xl, st_l, status_l = solve_round(lti_nlp, speeds, weights, x0, run.f0, problem.max_iter)
    run.wall += time.perf_counter() - t0
    dl = np.clip(dm.to_d(xl), dm.lower, dm.upper)
    lti = {"design": dl, "solver_status": status_l,
           "iterations": int(st_l.get("iter_count", 0)),
           "objective_lti": lti_nlp.evaluate(dm.to_x(dl), speeds, weights)[0],
           "objective": nlp.evaluate(dm.to_x(dl), speeds, weights)[0],
           "j_nlp": nlp.instability_factors(dm.to_x(dl), problem.speeds_hz)}
    if run.verify:
        lti["max_instability_factor"] = float(np.max(run.stability_check(dm.values(dl))[1]))
    return lti, (dm.to_x(dl) if st_l.get("success", False) else x0)
