"""The verdict on an optimum: every independent check of :mod:`enginemount.design.verify`
run on the optimiser's result, and the result's ``success``, ``message`` and
``verification`` (a :class:`~enginemount.design.result.Verification`) from them (every
failed check named, or what holds: :mod:`enginemount.design.messages`); and
(:func:`better_known`) the designs the run knows that are lower than the final one, which
make a verified result no plain success."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from enginemount.design.messages import OBJECTIVE_RTOL, verdict_text, why_not
from enginemount.design.problem import DesignProblem, objective_unit, speed_weights
from enginemount.design.result import KnownDesign
from enginemount.design.search import FEASIBLE_TOL, SAME_OBJECTIVE, violation
from enginemount.design.verification import StabilityCheck, Verification
from enginemount.design.verify import (
    design_responses,
    floquet_results,
    instability_factors,
    mean_mass_stiffness,
    mode_window_check,
    natural_frequencies,
    objective_of_forces,
    objective_value,
    ratio_check,
    static_limit_check,
)

__all__ = ["verify_optimum", "better_known"]


def verify_optimum(model, problem: DesignProblem, result, nlp, stability, check):
    """The independent check of an optimiser's result (module docstring).

    Parameters
    ----------
    model : EngineModel
    problem : DesignProblem
    result : OptimizationResult
        What the optimiser found, in the design map of ``nlp``.
    nlp : DesignNLP
    stability : StabilityTest
        ``stability(values) -> StabilityCheck``: the stability test of parameter values
        (:class:`~enginemount.design.stability_test.StabilityTest`).
    check : StabilityCheck or None
        Its output for ``result.optimum`` if already made.

    Returns
    -------
    OptimizationResult
        ``result`` with ``success``, ``message``, ``verification``, and the start's and
        the optimum's force RMS and objective per speed from the responses of ``kind:
        response`` (:func:`~enginemount.design.verify.design_responses`): its
        ``objective_initial`` and ``objective_final`` are theirs, the optimiser's values
        go to ``verification.objective_optimizer_initial`` and ``.objective_optimizer``.
    """
    dm = nlp.dmap
    values = dm.values(result.optimum)
    check = stability(values) if check is None else check
    (before, after), by_speed, objectives = _objectives(model, problem, values,
                                                       dm.values(result.start))
    w = speed_weights(problem)
    checks = _design_checks(model, problem, values)
    reference = objectives["objective_reference"]
    rel = abs(reference - result.objective_final) / max(abs(reference), 1e-300)
    j_before, _ = instability_factors(model, dm.values(result.start), check.speeds_hz,
                                      result.accuracy)
    rms = [np.array([r.forces.rms_total()[0] for r in rs]) for rs in (before, after)]
    j = check.instability_factor
    ver = Verification(check.speeds_hz, j, check.error_estimate, float(j.max()),
                       check.passes(problem.rho_max), **checks["natural"],
                       objective_optimizer=result.objective_final,
                       objective_optimizer_initial=result.objective_initial, **objectives,
                       objective_relative_difference=rel,
                       instability_factor_initial_design=j_before, **checks["rows"],
                       objective_agrees=bool(rel <= OBJECTIVE_RTOL))
    message = result.message + verdict_text(problem, ver)
    if result.added_speeds_hz:
        message += (f"; {result.rounds} rounds, speeds added: "
                    + ", ".join(f"{f:.4f}" for f in result.added_speeds_hz) + " Hz")
    return replace(result, success=result.success and ver.passed, message=message,
                   verification=ver, objective_initial=float(w @ by_speed[0]),
                   objective_final=float(w @ by_speed[1]),
                   objective_by_speed_initial=by_speed[0], objective_by_speed_final=by_speed[1],
                   j_initial_verified=j_before, total_force_rms_initial=rms[0],
                   total_force_rms_final=rms[1], response_warnings=tuple(dict.fromkeys(
                       f"the optimum's forced response at {f:g} Hz (kind: response's): {text}"
                       for f, r in zip(problem.speeds_hz, after, strict=True)
                       for text in r.response.warnings)))


def _design_checks(model, problem: DesignProblem, values) -> dict:
    """The checks on the design's values themselves: ``{"natural": ..., "rows": ...}``,
    the :class:`~enginemount.design.result.Verification` fields of the natural
    frequencies, and of the mode windows, static limits and ratios."""
    natural, nat_ok = None, True
    f_low = min(problem.speeds_hz)
    mean = mean_mass_stiffness(model, values, f_low)      # shared by the three checks
    if problem.natural_frequency_bounds_hz is not None:
        natural = natural_frequencies(model, values, f_low, mean)
        lo, hi = problem.natural_frequency_bounds_hz
        tol = 1e-6
        nat_ok = bool((lo is None or natural.min() >= lo * (1 - tol))
                      and (hi is None or natural.max() <= hi * (1 + tol)))
    modes = [] if not problem.mode_windows else mode_window_check(model, values, problem,
                                                                   mean)[0]
    statics = static_limit_check(model, values, problem, mean)[0]
    ratios = ratio_check(model, values, problem)[0]
    return {"natural": {"natural_frequencies_hz": natural,
                        "natural_frequencies_satisfied": nat_ok},
            "rows": {"mode_windows": tuple(modes), "static_limits": tuple(statics),
                     "ratios": tuple(ratios)}}


def _objectives(model, problem: DesignProblem, values, start):
    """What ``kind: response`` gives on the final design (``values``) and on the start:
    ``((responses before, after), (objective per speed before, after), fields)`` with
    the verification's fields ``objective_method``, ``objective_by_shooting`` (viscous
    mounts: the second periodic method; None with hysteretic ones),
    ``objective_reference`` (what the optimiser's objective must agree with: shooting's,
    or the response's own harmonic balance) and ``objective_reference_label``."""
    # one Floquet result per speed for the final design's responses (verdicts only)
    fls = floquet_results(model, values, problem.speeds_hz)
    after = design_responses(model, values, problem, floquets=fls)
    before = design_responses(model, start, problem)
    by_speed = tuple(np.array([objective_of_forces(r.forces, problem) for r in rs])
                     for rs in (before, after))
    dynamic = {}
    if problem.include_static:     # the part the design changes, from the same responses
        lean = replace(problem, include_static=False)
        w = speed_weights(problem)
        dynamic = {f"objective_dynamic_{k}": float(w @ np.array(
            [objective_of_forces(r.forces, lean) for r in rs]))
            for k, rs in (("initial", before), ("final", after))}
    method = after[0].response.method
    if method == "harmonic_balance":
        # shooting integrates the time-domain stand-in, not the hysteretic mounts: the
        # NLP's harmonic balance (CasADi) against the response's (numpy, its truncation)
        shoot, reference = None, float(speed_weights(problem) @ by_speed[1])
        label = (f"the objective by the response's harmonic balance "
                 f"({after[0].response.resolution['harmonics']} harmonics)")
    else:
        shoot = objective_value(model, values, problem, method="shooting", floquets=fls)
        reference, label = shoot, "the objective by shooting"
    return (before, after), by_speed, {"objective_method": method,
                                       "objective_by_shooting": shoot,
                                       "objective_reference": reference,
                                       "objective_reference_label": label, **dynamic}


def better_known(result, problem: DesignProblem, nlp, candidates, settled, x_start):
    """``result`` with :attr:`better_known` filled in: the designs the run knows (the
    first round's, the end of every outer loop, the start design) that meet every
    constraint of the NLP on the design speeds and whose objective is lower than the
    final one by more than 1e-3 relative, each with why it is not the result (unstable
    between the design speeds, or not checked there); a verified result that has some
    says so in its message (not a plain success). A design that breaks a constraint on
    the design speeds is no better design, whatever its objective.

    ``candidates`` are the first round's :class:`~enginemount.design.search.Candidate`
    designs, ``settled`` the :class:`~enginemount.design.rounds.Settled` outer loops,
    ``x_start`` the scaled start design."""
    dm = nlp.dmap
    ver = result.verification
    known = []                   # (source, scaled design, check or None, Ipopt's or None)
    if not any(c.source == "the start design" for c in candidates):
        j0 = None if ver is None else ver.instability_factor_initial_design
        known.append(("the start design", x_start, None if j0 is None else
                      StabilityCheck(ver.speeds_hz, j0, np.zeros_like(j0)), None))
    checks = {id(s.candidate): s.first_check for s in settled}
    known += [(_source(c), c.x, checks.get(id(c)), None) for c in candidates]
    known += [(f"the design after {s.rounds} round(s) from {s.candidate.source}", s.x,
               s.check, None if s.converged or s.note else s.status)
              for s in settled if s.x is not s.candidate.x]
    speeds, weights = nlp.grid()
    rows = []
    for source, x, check, unconverged in known:
        d = np.clip(dm.to_d(x), dm.lower, dm.upper)
        f, g = nlp.evaluate(dm.to_x(d), speeds, weights)
        # the NLP's objectives compared with each other (the summary's objective_final
        # is kind: response's, a second discretisation)
        final = result.objective_final if ver is None else ver.objective_optimizer
        if (not f < final * (1 - SAME_OBJECTIVE)
                or violation(nlp, g, len(speeds)) > FEASIBLE_TOL
                or np.array_equal(d, result.optimum)):
            continue
        reason = why_not(check, problem.rho_max)
        if unconverged is not None:
            reason = f"no converged optimum (Ipopt: {unconverged}), {reason}"
        rows.append(KnownDesign(source, float(f), reason))
    rows.sort(key=lambda r: r.objective)
    out = replace(result, better_known=tuple(rows))
    if not rows or not result.success:
        return out
    unit = objective_unit(problem.objective)
    text = "; ".join(f"{r.source} has {r.objective:.6g} {unit} but is {r.reason}"
                     for r in rows[:2])
    more = "" if len(rows) <= 2 else f" (and {len(rows) - 2} more)"
    return replace(out, message=out.message + f"; NOT the best design known: {text}{more}")


def _source(c) -> str:
    """How a first-round design is named in a message."""
    if c.status == "point" or c.kept:
        return c.source
    return f"the local optimum {c.source}" if c.source.startswith("from ") else \
        f"the local optimum of {c.source}"
