"""The verdict on an optimum: every independent check of :mod:`enginemount.design.verify`
run on the optimiser's result, and the result's ``success``, ``message`` and
``verification`` from them (every failed check named, or what holds); and
(:func:`better_known`) the designs the run knows that are lower than the final one, which
make a verified result no plain success."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from enginemount.design.problem import DesignProblem, objective_unit, speed_weights
from enginemount.design.search import FEASIBLE_TOL, SAME_OBJECTIVE, violation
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
    stability_passes,
    static_limit_check,
    window_breaks,
)

__all__ = ["verify_optimum", "better_known"]

#: Largest relative difference between the optimiser's objective (collocation, or harmonic
#: balance for hysteretic mounts) and the verification's (shooting; the response's own
#: harmonic balance) that verifies: two discretisations of one periodic response, within
#: 3e-8 of each other on the bundled problems; 1e-3 allows a coarse mesh and fails a
#: wrong objective.
OBJECTIVE_RTOL = 1e-3


def verify_optimum(model, problem: DesignProblem, result, nlp, stability_check, check):
    """The independent check of an optimiser's result (module docstring).

    Parameters
    ----------
    model : EngineModel
    problem : DesignProblem
    result : OptimizationResult
        What the optimiser found (:class:`~enginemount.design.optimizer.
        OptimizationResult`), in the design map of ``nlp``.
    nlp : DesignNLP
    stability_check : callable
        ``stability_check(values) -> (speeds_hz, j, error_estimate)``: the stability test
        of parameter values.
    check : tuple or None
        Its output for ``result.optimum`` if already made.

    Returns
    -------
    OptimizationResult
        ``result`` with ``success``, ``message``, ``verification``, and the start's and
        the optimum's force RMS and objective per speed from the responses of ``kind:
        response`` (:func:`~enginemount.design.verify.design_responses`): its
        ``objective_initial`` and ``objective_final`` are theirs, the optimiser's values
        go to ``verification["objective_optimizer_initial"]`` and
        ``["objective_optimizer"]``.
    """
    dm = nlp.dmap
    values = dm.values(result.optimum)
    if check is None:
        check = stability_check(values)
    dense, j, err = check
    stable_ok = stability_passes(check, problem.rho_max)
    (before, after), by_speed, objectives = _objectives(model, problem, values,
                                                       dm.values(result.start))
    w = speed_weights(problem)
    natural, nat_ok = None, True
    f_low = min(problem.speeds_hz)
    mean = mean_mass_stiffness(model, values, f_low)      # shared by the three checks
    if problem.natural_frequency_bounds_hz is not None:
        natural = natural_frequencies(model, values, f_low, mean)
        lo, hi = problem.natural_frequency_bounds_hz
        tol = 1e-6
        nat_ok = bool((lo is None or natural.min() >= lo * (1 - tol))
                      and (hi is None or natural.max() <= hi * (1 + tol)))
    modes, modes_ok = ([], True) if not problem.mode_windows else \
        mode_window_check(model, values, problem, mean)
    statics, statics_ok = static_limit_check(model, values, problem, mean)
    ratios, ratios_ok = ratio_check(model, values, problem)
    reference = objectives["objective_reference"]
    rel = abs(reference - result.objective_final) / max(abs(reference), 1e-300)
    obj_ok = bool(rel <= OBJECTIVE_RTOL)
    j_before, _ = instability_factors(model, dm.values(result.start), dense, result.accuracy)
    rms = [np.array([r.forces.rms_total()[0] for r in rs]) for rs in (before, after)]
    ver = {"speeds_hz": dense, "instability_factor": j, "error_estimate": err,
           "max_instability_factor": float(j.max()), "rho_max_satisfied": stable_ok,
           "natural_frequencies_hz": natural, "natural_frequencies_satisfied": nat_ok,
           "objective_optimizer": result.objective_final,
           "objective_optimizer_initial": result.objective_initial, **objectives,
           "objective_relative_difference": rel,
           "instability_factor_initial_design": j_before, "mode_windows": modes,
           "static_limits": statics, "ratios": ratios}
    ver["objective_agrees"] = obj_ok
    success = (result.success and stable_ok and obj_ok and nat_ok and modes_ok
               and statics_ok and ratios_ok)
    message = result.message + _verdict(problem, ver, result.objective_final, stable_ok,
                                        obj_ok, nat_ok, modes_ok, statics_ok, ratios_ok)
    if result.added_speeds_hz:
        message += (f"; {result.rounds} rounds, speeds added: "
                    + ", ".join(f"{f:.4f}" for f in result.added_speeds_hz) + " Hz")
    return replace(result, success=success, message=message, verification=ver,
                   objective_initial=float(w @ by_speed[0]),
                   objective_final=float(w @ by_speed[1]),
                   objective_by_speed_initial=by_speed[0], objective_by_speed_final=by_speed[1],
                   j_initial_verified=j_before, total_force_rms_initial=rms[0],
                   total_force_rms_final=rms[1], response_warnings=tuple(dict.fromkeys(
                       f"the optimum's forced response at {f:g} Hz (kind: response's): {text}"
                       for f, r in zip(problem.speeds_hz, after, strict=True)
                       for text in r.response.warnings)))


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


def _bounds_text(lo, hi) -> str:
    if lo is None:
        return f"above its maximum {hi}"
    if hi is None:
        return f"below its minimum {lo}"
    return f"outside [{lo}, {hi}]"


def _verdict(problem, ver, objective, stable_ok, obj_ok, nat_ok, modes_ok, statics_ok,
             ratios_ok) -> str:
    """The verification's part of the result message: every check that failed (the
    stability bound first, then the static limits, ratios, natural frequencies, mode
    windows and the objective), or what holds."""
    dense, j = ver["speeds_hz"], ver["instability_factor"]
    failed = []
    if not stable_ok:
        k = int(np.argmax(j - problem.rho_max - ver["error_estimate"]))
        failed.append(f"max |multiplier| = {j[k]:.6f} > rho_max = {problem.rho_max} at "
                      f"{dense[k]:.4f} Hz on the 4x denser grid")
    if not statics_ok:
        failed.append(_static_failure(ver["static_limits"]))
    if not ratios_ok:
        bad = [r for r in ver["ratios"] if not r["ok"]]
        failed += [f"{w['numerator']} / {w['denominator']} = {w['ratio']:.6g} "
                   f"{_bounds_text(w['min'], w['max'])}" for w in bad]
    if not nat_ok:
        failed.append(f"natural frequencies {np.round(ver['natural_frequencies_hz'], 4).tolist()}"
                      " Hz outside the bounds")
    if not modes_ok:
        failed += [_window_failure(row, win) for row, win in
                   zip(ver["mode_windows"], problem.mode_windows, strict=True) if not row["ok"]]
    if not obj_ok:
        unit = objective_unit(problem.objective)
        mesh = ("the NLP's truncation of the harmonic balance (analysis.harmonics)"
                if ver.get("objective_method") == "harmonic_balance"
                else "the collocation mesh (intervals, degree)")
        failed.append(f"{ver['objective_reference_label']}, {ver['objective_reference']:.6g} "
                      f"{unit}, differs from the optimiser's {objective:.6g} {unit} by "
                      f"{ver['objective_relative_difference']:.1e} relative (more than "
                      f"{OBJECTIVE_RTOL:g}): {mesh} is too coarse for this design, or the "
                      f"NLP's objective is wrong (please report it if a finer one does not "
                      f"help)")
    if failed:
        count = "" if len(failed) == 1 else f" ({len(failed)} checks)"
        return f"; verification FAILED{count}: " + "; ".join(failed)
    held = [what for what, rows in (("static limits", ver["static_limits"]),
                                    ("ratios", ver["ratios"]),
                                    ("natural frequency bounds",
                                     problem.natural_frequency_bounds_hz),
                                    ("mode windows", ver["mode_windows"])) if rows]
    tail = ""
    if held:
        tail = ", " + (held[0] if len(held) == 1 else
                       ", ".join(held[:-1]) + " and " + held[-1]) + " hold"
    rel = ver["objective_relative_difference"]
    hb = ver.get("objective_method") == "harmonic_balance"
    near = "" if rel <= 0.1 * OBJECTIVE_RTOL else (
        f" (near the {OBJECTIVE_RTOL:g} limit: more "
        f"{'harmonics' if hb else 'collocation intervals'} would give margin)")
    by = "by the response's harmonic balance" if hb else "by shooting"
    return (f"; verified: max |multiplier| = {j.max():.6f} <= {problem.rho_max} on "
            f"{dense.size} speeds, objective {by} within {rel:.1e}{near}{tail}")


def _static_failure(rows) -> str:
    """The worst broken static limit (or a load case without an equilibrium), and how
    many are broken."""
    bad = [r for r in rows if not r["ok"]]
    errors = [r for r in bad if "error" in r]
    broken = [r for r in bad if "error" not in r]
    parts = [f"static load case '{r['load_case']}': {r['error']}" for r in errors]
    if broken:
        w = max(broken, key=lambda r: abs(r["deflection_m"]) / r["max_m"])
        more = "" if len(broken) == 1 else f" (the worst of {len(broken)} broken static limits)"
        parts.append(f"static deflection of mount {w['mount']} along {w['axis']} under "
                     f"'{w['load_case']}' is {1e3 * w['deflection_m']:.3f} mm, limit "
                     f"{1e3 * w['max_m']:.3f} mm{more}")
    return "; ".join(parts)


def _window_failure(row, win) -> str:
    """What a mode window's dominant mode breaks."""
    frac = row["energy_fraction"]
    freq_broken, frac_broken = window_breaks(win, row["frequency_hz"], frac)
    window = []                       # the conditions it breaks
    if freq_broken:
        window.append("frequency " + _bounds_text(win.min_hz, win.max_hz) + " Hz")
    if frac_broken:
        window.append(f"energy fraction below {win.min_fraction}")
    split = ""
    if frac < 0.5 and win.min_fraction is None:
        # no mode holds most of the DOF's energy: which mode is "the" mode is ill-defined
        split = (f"; no mode holds most of the {row['mode']} energy, so 'the "
                 f"{row['mode']} mode' is ill-defined: give its window a "
                 f"min_energy_fraction (e.g. 0.6) to decouple it")
    return (f"the dominant {row['mode']} mode ({row['frequency_hz']:.4f} Hz, energy "
            f"fraction {row['energy_fraction']:.3f}) breaks its window "
            f"({' or '.join(window)}){split}")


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
        j0 = ver.get("instability_factor_initial_design")
        known.append(("the start design", x_start, None if j0 is None else
                      (ver["speeds_hz"], j0, np.zeros_like(j0)), None))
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
        final = ver.get("objective_optimizer", result.objective_final)
        if (not f < final * (1 - SAME_OBJECTIVE)
                or violation(nlp, g, len(speeds)) > FEASIBLE_TOL
                or np.array_equal(d, result.optimum)):
            continue
        reason = _why_not(check, problem.rho_max)
        if unconverged is not None:
            reason = f"no converged optimum (Ipopt: {unconverged}), {reason}"
        rows.append({"source": source, "objective": float(f), "reason": reason})
    rows.sort(key=lambda r: r["objective"])
    out = replace(result, better_known=tuple(rows))
    if not rows or not result.success:
        return out
    unit = objective_unit(problem.objective)
    text = "; ".join(f"{r['source']} has {r['objective']:.6g} {unit} but is {r['reason']}"
                     for r in rows[:2])
    more = "" if len(rows) <= 2 else f" (and {len(rows) - 2} more)"
    return replace(out, message=out.message + f"; NOT the best design known: {text}{more}")


def _why_not(check, rho_max) -> str:
    """Why a feasible design with a lower objective is not the result: its stability
    between the design speeds."""
    if check is None:
        return "not checked between the design speeds"
    sp, j, _ = check
    i = int(np.argmax(j))
    state = "stable" if stability_passes(check, rho_max) else "unstable"
    return (f"{state} between the design speeds (max |multiplier| {j[i]:.6f} at "
            f"{sp[i]:.4f} Hz)")


def _source(c) -> str:
    """How a first-round design is named in a message."""
    if c.status == "point" or c.kept:
        return c.source
    return f"the local optimum {c.source}" if c.source.startswith("from ") else \
        f"the local optimum of {c.source}"
