"""Mount design by Ipopt: least transmitted force, free of parametric instability.

The design variables are named model parameters (mount stiffness, damping, positions)
with bounds; :mod:`enginemount.design.nlp` builds the NLP (collocated periodic response
and mount forces, RK4 monodromy and its multiplier moduli per speed of the grid). Ipopt
gets exact first derivatives by automatic differentiation (limited-memory Hessian).
Every optimum is then verified without the optimiser's discretisation
(:mod:`enginemount.design.verify`): the multipliers of the start and of the final design
on a speed grid four times denser by the adaptive Floquet engine (its own step count, at
``accuracy``), the objective by shooting, and the RMS of the total transmitted force
per design speed before and after. Ctrl-C during the solve raises ``KeyboardInterrupt``
(:mod:`enginemount.design.interrupt`), never a result.
"""

from __future__ import annotations

import time
from contextlib import nullcontext
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from enginemount.design.interrupt import SolveInterrupt
from enginemount.design.nlp import DesignNLP, NLPCallback, design_functions, lbfgs_memory
from enginemount.design.problem import OBJECTIVES, DesignProblem, DesignVariable
from enginemount.design.verdict import verify_optimum
from enginemount.design.verify import (
    added_speeds,
    dense_stability_check,
    mode_window_check,
    objective_value,
    window_breaks,
)

__all__ = ["DesignVariable", "DesignProblem", "OptimizationResult", "optimize_mounts",
           "objective_value", "design_functions", "OBJECTIVES", "solve_round",
           "solve_starts_serially"]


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
        With ``starts > 1``: every distinct local optimum of the first round (designs
        equal to 1e-4 relative in the scaled box are one), best first.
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


def solve_round(nlp: DesignNLP, speeds, weights, x0, f0, max_iter, interruptible=True):
    """One Ipopt solve of ``nlp`` on ``speeds`` from the scaled start ``x0``.

    Parameters
    ----------
    nlp : DesignNLP
    speeds, weights : array_like, shape (s,)
        Speeds, Hz, and their objective weights (0: constraint only).
    x0 : ndarray, shape (n,)
    f0 : float
        Objective scale (Ipopt minimises ``log(f / f0)``).
    max_iter : int
        Ipopt's iteration limit.
    interruptible : bool
        SIGINT stops Ipopt at its next iteration and raises ``KeyboardInterrupt``
        (:mod:`enginemount.design.interrupt`). False in a worker process, which leaves
        Ctrl-C to its parent: the signal handler is not touched.

    Returns
    -------
    x : ndarray, shape (n,)
    stats : dict
        Ipopt's statistics (``success``, ``iter_count``, ``iterations``, ...).
    status : str
    """
    cb = NLPCallback(nlp, speeds, weights, f0)
    x = ca.MX.sym("x", cb.n)
    fx, gx = cb(x)
    stop = SolveInterrupt(cb.n, cb.m)
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": max_iter,
            "ipopt.limited_memory_max_history": lbfgs_memory(cb.n),
            "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6, "iteration_callback": stop}
    solver = ca.nlpsol("mounts", "ipopt", {"x": x, "f": fx, "g": gx}, opts)
    lbg, ubg = nlp.bounds_g(len(speeds))
    dm = nlp.dmap
    with stop.installed() if interruptible else nullcontext():
        sol = solver(x0=x0, lbx=dm.to_x(dm.lower), ubx=dm.to_x(dm.upper), lbg=lbg, ubg=ubg)
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    if stop.requested or status == "User_Requested_Stop":
        raise KeyboardInterrupt(f"mount optimisation interrupted after "
                                f"{int(stats.get('iter_count', 0))} Ipopt iterations")
    return np.array(sol["x"]).ravel(), stats, status


def solve_starts_serially(nlp: DesignNLP, speeds, weights, points, f0) -> list:
    """The multi-start's local solves in this process, one after another: one
    ``(x, stats, status)`` of :func:`solve_round` per row of ``points``, in order (the
    default of :func:`optimize_mounts`; ``analyses.starts.parallel_starts``: on an executor)."""
    return [solve_round(nlp, speeds, weights, xi, f0, nlp.problem.max_iter)
            for xi in points]


def latin_hypercube(lower, upper, count: int, seed: int = 0) -> np.ndarray:
    """``count`` points of a Latin hypercube in the box ``[lower, upper]`` (rows)."""
    rng = np.random.default_rng(seed)
    n = len(lower)
    u = (rng.permuted(np.tile(np.arange(count), (n, 1)), axis=1).T
         + rng.random((count, n))) / count
    return np.asarray(lower) + u * (np.asarray(upper) - np.asarray(lower))


def _windows_break(model, values, problem: DesignProblem) -> bool:
    """Whether the design's dominant mode (the verification's,
    :func:`~enginemount.design.verify.mode_window_check`) is outside a frequency window
    of ``problem``. Its energy fraction is not asked: the blend bounds it conservatively."""
    if not any(w.framed for w in problem.mode_windows):
        return False
    rows = mode_window_check(model, values, problem)[0]
    return any(window_breaks(w, r["frequency_hz"], r["energy_fraction"])[0]
               for w, r in zip(problem.mode_windows, rows, strict=True))


def _multi_start(nlp, speeds, weights, x_first, f0, problem, solve_starts):
    """The first round from the given start and ``starts - 1`` Latin-hypercube points:
    ``(x_best, stats, status, local_optima, iterations, history, solves)`` (``solves``:
    ``(label, length)`` of each start's part of ``history``). ``solve_starts``
    solves them (in any order, on any process) and returns them in order, so the
    combination below does not depend on where they ran."""
    dm = nlp.dmap
    lo, hi = dm.to_x(dm.lower), dm.to_x(dm.upper)
    points = [x_first] + list(latin_hypercube(lo, hi, problem.starts - 1))
    runs, its, hist, solves = [], 0, [], []
    for k, (x, stats, status) in enumerate(solve_starts(nlp, speeds, weights, points, f0)):
        its += int(stats.get("iter_count", 0))
        part = [float(np.exp(v)) * f0 for v in stats.get("iterations", {}).get("obj", [])]
        hist += part
        solves.append((f"start {k + 1}", len(part)))
        d = np.clip(dm.to_d(x), dm.lower, dm.upper)
        f = nlp.evaluate(dm.to_x(d), speeds, weights)[0]
        runs.append((bool(stats.get("success", False)), f, x, stats, status, d))
    ok = [r for r in runs if r[0]] or runs
    best = min(ok, key=lambda r: r[1])
    optima = []
    span = np.maximum(hi - lo, 1e-12)
    for r in sorted(runs, key=lambda r: (not r[0], r[1])):
        if not any(np.max(np.abs(r[2] - o[0]) / span) < 1e-4 for o in optima):
            optima.append((r[2], r[5], r[1], r[4]))
    return (best[2], best[3], best[4], tuple((d, f, st) for _, d, f, st in optima), its,
            hist, solves)


def optimize_mounts(model, problem: DesignProblem, verify: bool = True,
                    accuracy: float = 1e-9, stability_check=None,
                    solve_starts=None, threads: int = 1) -> OptimizationResult:
    """Solve the mount design problem with Ipopt and verify the optimum.

    Parameters
    ----------
    model : EngineModel
    problem : DesignProblem
    verify : bool
        Run the outer loop and the independent verification (module docstring) and the
        force RMS per speed before and after; without it only one NLP is solved,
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
        (one per row of ``points``, in order): how the multi-start's local solves of the
        first round run (``problem.starts > 1``). Default :func:`solve_starts_serially`;
        ``enginemount.analyses.starts.parallel_starts(executor, model)`` runs them on an
        executor, with the same result.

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
    extra: list[float] = []
    history: list[float] = []
    solves: list[tuple[str, int]] = []
    iterations, wall, rounds, check = 0, 0.0, 0, None
    x = x0
    lti = None
    local_optima = ()
    label = None                         # of the solves after a switch of the windows
    if problem.lti_presolve:
        t0 = time.perf_counter()
        lti_nlp = DesignNLP(model, problem, constant=True, threads=threads)
        xl, st_l, status_l = solve_round(lti_nlp, speeds, weights, x0, f0, problem.max_iter)
        wall += time.perf_counter() - t0
        dl = np.clip(dm.to_d(xl), dm.lower, dm.upper)
        lti = {"design": dl, "solver_status": status_l,
               "iterations": int(st_l.get("iter_count", 0)),
               "objective_lti": lti_nlp.evaluate(dm.to_x(dl), speeds, weights)[0],
               "objective": nlp.evaluate(dm.to_x(dl), speeds, weights)[0],
               "j_nlp": nlp.instability_factors(dm.to_x(dl), problem.speeds_hz)}
        if verify:
            lti["max_instability_factor"] = float(np.max(stability_check(dm.values(dl))[1]))
        if st_l.get("success", False):
            x = dm.to_x(dl)
    while True:
        rounds += 1
        speeds, weights = nlp.grid(extra)
        t0 = time.perf_counter()
        warm = x
        if rounds == 1 and problem.starts > 1:
            x, stats, status, optima, its, hist, parts = _multi_start(
                nlp, speeds, weights, x, f0, problem, solve_starts or solve_starts_serially)
            local_optima = optima
            iterations += its
            history += hist
            solves += parts
            inits = ()
        else:
            inits = (warm, x0) if rounds > 1 or problem.lti_presolve else (x0,)
        for i_init, x_init in enumerate(inits):
            # warm start from the last optimum; if that round fails (the added speeds
            # may cut it off from every feasible point nearby), once more from the start
            x, stats, status = solve_round(nlp, speeds, weights, x_init, f0,
                                            problem.max_iter)
            iterations += int(stats.get("iter_count", 0))
            part = [float(np.exp(v)) * f0 for v in stats.get("iterations", {}).get("obj", [])]
            history += part
            solves.append((f"round {rounds}" + (", from the start" if i_init else "")
                           + (f", {label}" if label else ""), len(part)))
            if stats.get("success", False):
                break
        check = None                     # a check belongs to the design it was made of
        wall += time.perf_counter() - t0
        if not verify or not stats.get("success", False):
            break
        # Ipopt may end a hair outside a bound (bound relaxation): clip to the box.
        d = np.clip(dm.to_d(x), dm.lower, dm.upper)
        if not nlp.problem.window_candidates and _windows_break(model, dm.values(d), problem):
            # the blend met a window that the verified mode breaks: once more, warm, with
            # every candidate mode held to the windows (design/windows.py)
            counts = dict(nlp.evaluations)
            nlp = DesignNLP(model, replace(nlp.problem, window_candidates=True),
                            threads=threads)
            for key, v in counts.items():
                nlp.evaluations[key] += v
            label = "windows on every candidate mode"
            continue
        if rounds >= problem.rounds:
            break
        check = stability_check(dm.values(d))
        new = added_speeds(*check, problem.rho_max, speeds)
        if not new:
            break
        extra += new
    xopt = np.clip(dm.to_d(x), dm.lower, dm.upper)
    sp0, w0 = nlp.grid()
    fopt = nlp.evaluate(dm.to_x(xopt), sp0, w0)[0]
    j1 = nlp.instability_factors(dm.to_x(xopt), problem.speeds_hz)
    ok = bool(stats.get("success", False))
    result = OptimizationResult(ok, "Ipopt: " + status, status, iterations, wall, dm.names,
                                dm.start, xopt, f0, fopt, tuple(history), j0, j1, {},
                                int(nlp.evaluations["values"] + nlp.evaluations["gradients"]),
                                accuracy=accuracy, rounds=rounds, added_speeds_hz=tuple(extra),
                                steps=nlp.steps, integrator=problem.integrator,
                                harmonics=nlp.harmonics,
                                evaluations=dict(nlp.evaluations), lti=lti,
                                local_optima=local_optima, history_solves=tuple(solves))
    if verify:
        result = verify_optimum(model, problem, result, nlp, stability_check, check)
    return result

