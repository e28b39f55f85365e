"""Mount design by Ipopt: least transmitted force, free of parametric instability.

The design variables are named model parameters (mount stiffness, damping, positions)
with bounds; :mod:`enginemount.design.nlp` builds the NLP from its blocks and
constraint families (the periodic response and its mount forces, the monodromy and its
stability aggregate per speed of the grid, the speed-independent rows:
:mod:`enginemount.design.terms`, docs/optimisation.md's table). Ipopt gets exact first
derivatives by automatic differentiation (limited-memory Hessian).
The first round is a local solve, ``N`` of them, or the global search of ``starts:
auto`` (:mod:`enginemount.design.search`); the outer loop runs from its best designs
(:mod:`enginemount.design.rounds`). Every optimum is then verified without the
optimiser's discretisation (:mod:`enginemount.design.verdict`): the multipliers of the
start and of the final design on a speed grid four times denser by the adaptive Floquet
engine (its own step count, at ``accuracy``), the objective by shooting, and the RMS of
the total transmitted force per design speed before and after. Ctrl-C during the solve
raises ``KeyboardInterrupt`` (:mod:`enginemount.design.interrupt`), never a result.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from enginemount.design.ipopt import solve_round
from enginemount.design.nlp import DesignNLP
from enginemount.design.problem import DesignProblem
from enginemount.design.result import Evaluations, LTIPresolve, OptimizationResult
from enginemount.design.rounds import Run, Settled, first_round, settle
from enginemount.design.search import SerialStarts
from enginemount.design.stability_test import StabilityTest
from enginemount.design.verdict import better_known, verify_optimum

__all__ = ["optimize_mounts", "start", "lti_presolve", "assemble"]


def optimize_mounts(model, problem: DesignProblem, verify: bool = True,
                    accuracy: float = 1e-9, stability: StabilityTest | None = None,
                    solve_starts: SerialStarts | None = None,
                    threads: int = 1) -> OptimizationResult:
    """Solve the mount design problem with Ipopt and verify the optimum.

    The pipeline: :func:`start` (the NLP, the start design's objective and
    multipliers), :func:`lti_presolve` (with ``lti_presolve``), the first round
    (:func:`~enginemount.design.rounds.first_round`), the outer loop from its best
    designs (:func:`~enginemount.design.rounds.settle`), :func:`assemble` (the result in
    the NLP's terms), then the verification
    (:func:`~enginemount.design.verdict.verify_optimum`) and the designs known to be
    lower (:func:`~enginemount.design.verdict.better_known`).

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
        ``verification`` is None and the ``*_verified`` / ``total_force_rms_*`` fields
        are None.
    accuracy : float
        Requested accuracy of the adaptive Floquet engine in the verification (the
        multipliers of the start and of the final design on the dense grid). The NLP's
        own step count is ``problem.steps`` (default: from the Floquet engine at
        1e-9, times 1.5). Default 1e-9.
    stability : StabilityTest, optional
        The outer loop's and the verification's stability test of parameter values
        (:class:`~enginemount.design.stability_test.StabilityTest`); default
        ``StabilityTest(model, problem, accuracy, refine=False)``, the adaptive Floquet
        engine on the 4x denser grid (``kind: optimize`` refines between its speeds).
    solve_starts : SerialStarts, optional
        How the first round's local solves and screening run (``problem.starts`` > 1 or
        ``auto``): default :class:`~enginemount.design.search.SerialStarts`, in this
        process; :func:`enginemount.design.starts.parallel_starts(executor, model)
        <enginemount.design.starts.parallel_starts>` on an executor, with the same
        result.
    threads : int
        The NLP's speeds evaluated on this many threads (:class:`DesignNLP`); the
        result does not depend on it.

    Returns
    -------
    OptimizationResult

    Raises
    ------
    KeyboardInterrupt
        If SIGINT (Ctrl-C) arrives during the Ipopt solve; Ipopt is stopped at its next
        iteration and no result is returned.
    """
    if stability is None:
        stability = StabilityTest(model, problem, accuracy, refine=False)
    run = start(model, problem, threads=threads, stability=stability, verify=verify,
                starts=solve_starts)
    lti, x_first = lti_presolve(run) if problem.lti_presolve else (None, run.x0)
    candidates, local_optima, search = first_round(run, x_first)
    best, settled = settle(run, candidates)
    result = assemble(run, best, accuracy, lti, local_optima, search)
    if not verify:
        return result
    result = verify_optimum(model, problem, result, run.nlp, stability, best.check)
    return better_known(result, problem, run.nlp, candidates, settled, run.x0)


def start(model, problem: DesignProblem, **options) -> Run:
    """The run's context (:class:`~enginemount.design.rounds.Run`): the NLP of the
    problem, on ``options["threads"]`` threads, with the start design's objective and
    multipliers. ``options``: ``threads``, ``stability``, ``verify`` and ``starts`` of
    the Run."""
    return Run(model, problem, DesignNLP(model, problem, threads=options.get("threads", 1)),
               **options)


def lti_presolve(run: Run):
    """The LTI model's optimum (``lti_presolve``): its
    :class:`~enginemount.design.result.LTIPresolve`, and the first round's start (the
    optimum if its solve succeeded, else the start design)."""
    model, problem, nlp = run.model, run.problem, run.nlp
    dm = nlp.dmap
    speeds, weights = nlp.grid()
    t0 = time.perf_counter()
    lti_nlp = DesignNLP(model, problem, constant=True, threads=run.threads)
    xl, st_l, status_l = solve_round(lti_nlp, speeds, weights, run.x0, run.f0,
                                     problem.max_iter)
    run.wall += time.perf_counter() - t0
    dl = np.clip(dm.to_d(xl), dm.lower, dm.upper)
    lti = LTIPresolve(dl, status_l, int(st_l.get("iter_count", 0)),
                      lti_nlp.evaluate(dm.to_x(dl), speeds, weights)[0],
                      nlp.evaluate(dm.to_x(dl), speeds, weights)[0],
                      nlp.instability_factors(dm.to_x(dl), problem.speeds_hz))
    if run.verify:
        lti = replace(lti, max_instability_factor=float(
            np.max(run.stability(dm.values(dl)).instability_factor)))
    return lti, (dm.to_x(dl) if st_l.get("success", False) else run.x0)


def assemble(run: Run, best: Settled, accuracy: float, lti, local_optima,
             search) -> OptimizationResult:
    """The result of the best design after the outer loop, in the NLP's terms (its
    objective, its multipliers per design speed), before the verification."""
    problem, nlp = run.problem, run.nlp
    dm = nlp.dmap
    speeds, weights = nlp.grid()
    xopt = np.clip(dm.to_d(best.x), dm.lower, dm.upper)
    fopt = nlp.evaluate(dm.to_x(xopt), speeds, weights)[0]
    j1 = nlp.instability_factors(dm.to_x(xopt), problem.speeds_hz)
    evaluations = Evaluations.of(nlp.evaluations)
    return OptimizationResult(
        best.ok, "Ipopt: " + best.status + best.note, best.status, run.iterations, run.wall,
        dm.names, dm.start, xopt, run.f0, fopt, tuple(run.history), run.j0, j1,
        None, evaluations.total, accuracy=accuracy, rounds=best.rounds,
        added_speeds_hz=best.extra, steps=nlp.steps, integrator=problem.integrator,
        harmonics=nlp.harmonics, evaluations=evaluations, lti=lti,
        local_optima=local_optima, history_solves=tuple(run.solves), search=search)
