"""Summary fields and tables of Floquet results, shared by the kinds (no executor, no
progress bar: the multipliers kind imports only this)."""

from __future__ import annotations

import numpy as np

from enginemount.monodromy.result import FloquetResult
from enginemount.report.tables import Table

__all__ = ["floquet_fields", "multipliers_table", "integrator_label"]


def integrator_label(method: str) -> str:
    """``rk4`` -> ``RK4``, ``gauss16`` -> ``Gauss-Legendre order-16``, ``hill`` -> ``Hill``
    (what the step count of a result counts: steps, or harmonics for Hill)."""
    if method == "rk4":
        return "RK4"
    if method == "hill":
        return "Hill harmonic"
    return f"Gauss-Legendre order-{method[5:]}"


def floquet_fields(r: FloquetResult) -> dict:
    """Summary fields of one Floquet result."""
    return {
        "integrator": r.method,
        "multipliers": [[float(b.real), float(b.imag)] for b in r.multipliers],
        "multipliers_abs": [float(abs(b)) for b in r.multipliers],
        "instability_factor": r.instability_factor,
        "stable": r.stable,
        "stability": r.stability,
        "period_s": r.period,
        "steps": r.steps,
        "error_estimate": r.error_estimate,
        "liouville_residual": r.liouville_residual,
        "trace_integral": r.trace_integral,
        "accuracy_requested": r.accuracy,
        "converged": r.converged,
    }


def multipliers_table(r: FloquetResult, time_unit: str) -> Table:
    """Multipliers and characteristic exponents, one row each."""
    a = r.exponents
    per = f"per_{time_unit}"
    cols = ("index", "re_dimless", "im_dimless", "abs_dimless", "angle_deg",
            f"exponent_re_{per}", f"exponent_im_rad_{per}")
    rows = [(i + 1, b.real, b.imag, abs(b), np.degrees(np.angle(b)), e.real, e.imag)
            for i, (b, e) in enumerate(zip(r.multipliers, a, strict=True))]
    return Table(cols, rows)
