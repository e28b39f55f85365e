"""What the verification says (:func:`verdict_text`): every check that failed, or what
holds; the part of an optimisation's message after Ipopt's status
(:func:`~enginemount.design.verdict.verify_optimum`)."""

from __future__ import annotations

import numpy as np

from enginemount.design.problem import DesignProblem, objective_unit
from enginemount.design.verification import StabilityCheck, Verification
from enginemount.design.verify import window_breaks

__all__ = ["OBJECTIVE_RTOL", "verdict_text", "why_not"]

#: Largest relative difference between the optimiser's objective (collocation, or harmonic
#: balance for hysteretic mounts) and the verification's (shooting; the response's own
#: harmonic balance) that verifies: two discretisations of one periodic response, within
#: 3e-8 of each other on the bundled problems; 1e-3 allows a coarse mesh and fails a
#: wrong objective.
OBJECTIVE_RTOL = 1e-3


def verdict_text(problem: DesignProblem, ver: Verification) -> str:
    """The verification's part of the result message: every check that failed (the
    stability bound first, then the static limits, ratios, natural frequencies, mode
    windows and the objective), counted, or what holds."""
    failed = _failures(problem, ver)
    if failed:
        count = "" if len(failed) == 1 else f" ({len(failed)} checks)"
        return f"; verification FAILED{count}: " + "; ".join(failed)
    held = [what for what, rows in (("static limits", ver.static_limits),
                                    ("ratios", ver.ratios),
                                    ("natural frequency bounds",
                                     problem.natural_frequency_bounds_hz),
                                    ("mode windows", ver.mode_windows)) if rows]
    tail = ""
    if held:
        tail = ", " + (held[0] if len(held) == 1 else
                       ", ".join(held[:-1]) + " and " + held[-1]) + " hold"
    rel = ver.objective_relative_difference
    hb = ver.objective_method == "harmonic_balance"
    near = "" if rel <= 0.1 * OBJECTIVE_RTOL else (
        f" (near the {OBJECTIVE_RTOL:g} limit: more "
        f"{'harmonics' if hb else 'collocation intervals'} would give margin)")
    by = "by the response's harmonic balance" if hb else "by shooting"
    return (f"; verified: max |multiplier| = {ver.instability_factor.max():.6f} <= "
            f"{problem.rho_max} on {ver.speeds_hz.size} speeds, objective {by} within "
            f"{rel:.1e}{near}{tail}")


def _failures(problem: DesignProblem, ver: Verification) -> list[str]:
    """One text per failed check, in the order of :func:`verdict_text`."""
    failed = []
    if not ver.rho_max_satisfied:
        dense, j = ver.speeds_hz, ver.instability_factor
        k = int(np.argmax(j - problem.rho_max - ver.error_estimate))
        failed.append(f"max |multiplier| = {j[k]:.6f} > rho_max = {problem.rho_max} at "
                      f"{dense[k]:.4f} Hz on the 4x denser grid")
    if not ver.static_limits_satisfied:
        failed.append(_static_failure(ver.static_limits))
    failed += [f"{w.numerator} / {w.denominator} = {w.ratio:.6g} "
               f"{_bounds_text(w.min, w.max)}" for w in ver.ratios if not w.ok]
    if not ver.natural_frequencies_satisfied:
        failed.append(f"natural frequencies {np.round(ver.natural_frequencies_hz, 4).tolist()}"
                      " Hz outside the bounds")
    failed += [_window_failure(row, win) for row, win in
               zip(ver.mode_windows, problem.mode_windows, strict=True) if not row.ok]
    if not ver.objective_agrees:
        unit = objective_unit(problem.objective)
        mesh = ("the NLP's truncation of the harmonic balance (analysis.harmonics)"
                if ver.objective_method == "harmonic_balance"
                else "the collocation mesh (intervals, degree)")
        failed.append(f"{ver.objective_reference_label}, {ver.objective_reference:.6g} "
                      f"{unit}, differs from the optimiser's {ver.objective_optimizer:.6g} "
                      f"{unit} by {ver.objective_relative_difference:.1e} relative (more "
                      f"than {OBJECTIVE_RTOL:g}): {mesh} is too coarse for this design, or "
                      f"the NLP's objective is wrong (please report it if a finer one does "
                      f"not help)")
    return failed


def _bounds_text(lo, hi) -> str:
    if lo is None:
        return f"above its maximum {hi}"
    if hi is None:
        return f"below its minimum {lo}"
    return f"outside [{lo}, {hi}]"


def _static_failure(rows) -> str:
    """The worst broken static limit (or a load case without an equilibrium), and how
    many are broken."""
    bad = [r for r in rows if not r.ok]
    errors = [r for r in bad if r.error is not None]
    broken = [r for r in bad if r.error is None]
    parts = [f"static load case '{r.load_case}': {r.error}" for r in errors]
    if broken:
        w = max(broken, key=lambda r: abs(r.deflection_m) / r.max_m)
        more = "" if len(broken) == 1 else f" (the worst of {len(broken)} broken static limits)"
        parts.append(f"static deflection of mount {w.mount} along {w.axis} under "
                     f"'{w.load_case}' is {1e3 * w.deflection_m:.3f} mm, limit "
                     f"{1e3 * w.max_m:.3f} mm{more}")
    return "; ".join(parts)


def _window_failure(row, win) -> str:
    """What a mode window's dominant mode (a :class:`~enginemount.design.result.
    ModeRow`) breaks."""
    frac = row.energy_fraction
    freq_broken, frac_broken = window_breaks(win, row.frequency_hz, frac)
    window = []                       # the conditions it breaks
    if freq_broken:
        window.append("frequency " + _bounds_text(win.min_hz, win.max_hz) + " Hz")
    if frac_broken:
        window.append(f"energy fraction below {win.min_fraction}")
    split = ""
    if frac < 0.5 and win.min_fraction is None:
        # no mode holds most of the DOF's energy: which mode is "the" mode is ill-defined
        split = (f"; no mode holds most of the {row.mode} energy, so 'the "
                 f"{row.mode} mode' is ill-defined: give its window a "
                 f"min_energy_fraction (e.g. 0.6) to decouple it")
    return (f"the dominant {row.mode} mode ({row.frequency_hz:.4f} Hz, energy "
            f"fraction {row.energy_fraction:.3f}) breaks its window "
            f"({' or '.join(window)}){split}")


def why_not(check: StabilityCheck | None, rho_max: float) -> str:
    """Why a feasible design with a lower objective is not the result: its stability
    between the design speeds."""
    if check is None:
        return "not checked between the design speeds"
    sp, j = check.speeds_hz, check.instability_factor
    i = int(np.argmax(j))
    state = "stable" if check.passes(rho_max) else "unstable"
    return (f"{state} between the design speeds (max |multiplier| {j[i]:.6f} at "
            f"{sp[i]:.4f} Hz)")
