"""The verdict on an optimum: every independent check of :mod:`enginemount.design.verify`
run on the optimiser's result, and the result's ``success``, ``message`` and
``verification`` from them (the first failure named, or what holds)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from enginemount.design.problem import DesignProblem, objective_unit
from enginemount.design.verify import (
    floquet_results,
    force_rms_by_speed,
    instability_factors,
    mean_mass_stiffness,
    mode_window_check,
    natural_frequencies,
    objective_value,
    ratio_check,
    static_limit_check,
    window_breaks,
)

__all__ = ["verify_optimum"]

#: Largest relative difference between the optimiser's objective (collocation) and the
#: verification's (shooting) that verifies: two discretisations of one periodic response,
#: within 3e-8 of each other on the bundled problems; 1e-3 allows a coarse mesh and
#: fails a wrong objective.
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
        ``result`` with ``success``, ``message``, ``verification`` and the start's and
        the optimum's force RMS per speed filled in.
    """
    dm = nlp.dmap
    values = dm.values(result.optimum)
    if check is None:
        check = stability_check(values)
    dense, j, err = check
    stable_ok = bool(np.all(j <= problem.rho_max + err + 1e-9))
    # one Floquet result per speed for both responses; their error estimates are unused
    fls = floquet_results(model, values, problem.speeds_hz)
    obj_shoot = objective_value(model, values, problem, method="shooting", floquets=fls,
                                estimate=False)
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
    rel = abs(obj_shoot - result.objective_final) / max(abs(obj_shoot), 1e-300)
    obj_ok = bool(rel <= OBJECTIVE_RTOL)
    before = dm.values(result.start)
    j_before, _ = instability_factors(model, before, dense, result.accuracy)
    rms_before = force_rms_by_speed(model, before, problem.speeds_hz,
                                    revolutions=problem.revolutions, estimate=False)
    rms_after = force_rms_by_speed(model, values, problem.speeds_hz,
                                   revolutions=problem.revolutions, floquets=fls,
                                   estimate=False)
    ver = {"speeds_hz": dense, "instability_factor": j, "error_estimate": err,
           "max_instability_factor": float(j.max()), "rho_max_satisfied": stable_ok,
           "natural_frequencies_hz": natural, "natural_frequencies_satisfied": nat_ok,
           "objective_by_shooting": obj_shoot, "objective_relative_difference": rel,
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
                   j_initial_verified=j_before, total_force_rms_initial=rms_before,
                   total_force_rms_final=rms_after)


def _bounds_text(lo, hi) -> str:
    if lo is None:
        return f"above its maximum {hi}"
    if hi is None:
        return f"below its minimum {lo}"
    return f"outside [{lo}, {hi}]"


def _verdict(problem, ver, objective, stable_ok, obj_ok, nat_ok, modes_ok, statics_ok,
             ratios_ok) -> str:
    """The verification's part of the result message: the first failure, or what
    holds."""
    dense, j = ver["speeds_hz"], ver["instability_factor"]
    if not stable_ok:
        k = int(np.argmax(j - problem.rho_max - ver["error_estimate"]))
        return (f"; verification FAILED: max |multiplier| = {j[k]:.6f} > rho_max = "
                f"{problem.rho_max} at {dense[k]:.4f} Hz on the 4x denser grid")
    if not obj_ok:
        unit = objective_unit(problem.objective)
        return (f"; verification FAILED: the objective by shooting, "
                f"{ver['objective_by_shooting']:.6g} {unit}, differs from the optimiser's "
                f"{objective:.6g} {unit} by {ver['objective_relative_difference']:.1e} "
                f"relative (more than {OBJECTIVE_RTOL:g}): the collocation mesh "
                f"(intervals, degree) is too coarse for this design, or the NLP's "
                f"objective is wrong (please report it if a finer mesh does not help)")
    if not nat_ok:
        return (f"; verification FAILED: natural frequencies "
                f"{np.round(ver['natural_frequencies_hz'], 4).tolist()} Hz outside the bounds")
    if not modes_ok:
        row, win = next((m, w) for m, w in zip(ver["mode_windows"], problem.mode_windows,
                                               strict=True) if not m["ok"])
        frac = row["energy_fraction"]
        freq_broken, frac_broken = window_breaks(win, row["frequency_hz"], frac)
        window = []                       # the conditions it breaks
        if freq_broken:
            window.append("frequency " + _bounds_text(win.min_hz, win.max_hz) + " Hz")
        if frac_broken:
            window.append(f"energy fraction below {win.min_fraction}")
        split = ""
        if frac < 0.5 and win.min_fraction is None:
            # no mode holds most of the DOF's energy: the NLP's smooth blend of the modes
            # sharing it can meet the window while the dominant one does not
            split = (f"; no mode holds most of the {row['mode']} energy, so 'the "
                     f"{row['mode']} mode' is ill-defined: give its window a "
                     f"min_energy_fraction (e.g. 0.6) to decouple it")
        return (f"; verification FAILED: the dominant {row['mode']} mode "
                f"({row['frequency_hz']:.4f} Hz, energy fraction "
                f"{row['energy_fraction']:.3f}) breaks its window ({' or '.join(window)})"
                f"{split}")
    if not statics_ok:
        bad = [r for r in ver["static_limits"] if not r["ok"]]
        errors = [r for r in bad if "error" in r]
        if errors:
            return (f"; verification FAILED: static load case '{errors[0]['load_case']}': "
                    f"{errors[0]['error']}")
        w = max(bad, key=lambda r: abs(r["deflection_m"]) / r["max_m"])
        return (f"; verification FAILED: static deflection of mount {w['mount']} along "
                f"{w['axis']} under '{w['load_case']}' is {1e3 * w['deflection_m']:.3f} mm, "
                f"limit {1e3 * w['max_m']:.3f} mm")
    if not ratios_ok:
        w = next(r for r in ver["ratios"] if not r["ok"])
        return (f"; verification FAILED: {w['numerator']} / {w['denominator']} = "
                f"{w['ratio']:.6g} {_bounds_text(w['min'], w['max'])}")
    held = ""
    if ver["static_limits"] or ver["ratios"]:
        held = ", static limits and ratios hold"
    return (f"; verified: max |multiplier| = {j.max():.6f} <= {problem.rho_max} on "
            f"{dense.size} speeds, objective by shooting within "
            f"{ver['objective_relative_difference']:.1e}{held}")
