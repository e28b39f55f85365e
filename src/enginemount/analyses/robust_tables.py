"""The CSV tables and the command line's lines of ``kind: robustness``
(:class:`~enginemount.analyses.robust_result.RobustnessResult`)."""

from __future__ import annotations

import numpy as np

from enginemount.problem.units import shown
from enginemount.report.roundoff import quantile_rows_shown, round_off_zeroed
from enginemount.report.tables import Table
from enginemount.uncertainty.scalars import scalars
from enginemount.uncertainty.statistics import QUANTILES

__all__ = ["robustness_tables", "robustness_lines"]

_Q = [f"q{round(100 * q):02d}" for q in QUANTILES]


def _where(row: dict) -> str:
    return ", ".join(f"{k} {row[k]}" for k in ("load_case", "mount", "axis", "mode",
                                               "speed_hz") if k in row)


def robustness_tables(r) -> dict[str, Table]:
    """``robustness_speeds`` (probability and j's quantiles per speed),
    ``robustness_quantiles`` (every output), ``sobol_indices`` and ``samples`` (every
    sample's drawn values and outputs: the numbers the statistics count)."""
    out = {}
    speeds = r.speed_rows()
    if speeds:
        out["robustness_speeds"] = Table(
            ("speed_hz", "probability_unstable", "ci_low", "ci_high", "j_q05", "j_q50",
             "j_q95", "j_max"),
            [(s["speed_hz"], s["probability_unstable"], *s["confidence_interval"], s["j_q05"],
              s["j_q50"], s["j_q95"], s["j_max"]) for s in speeds])
    rows = quantile_rows_shown(r.quantile_rows())        # round-off shown as 0
    out["robustness_quantiles"] = Table(
        ("output", "of", "unit", "nominal", "mean", "std", "min", *_Q, "max", "samples"),
        [(q["output"], _where(q), q["unit"], q["nominal"], q["mean"], q["std"], q["min"],
          *(q[k] for k in _Q), q["max"], q["samples"]) for q in rows])
    if r.sobol:
        out["sobol_indices"] = Table(
            ("output", "input", "first_order", "first_order_conf", "total", "total_conf"),
            [(x["output"], x["input"], x["first_order"], x["first_order_conf"], x["total"],
              x["total_conf"]) for s in r.sobol for x in s.rows()])
    out["samples"] = _samples_table(r)
    return out


def _samples_table(r) -> Table:
    """Every sample's drawn parameters, in the unit typed at each parameter's key (else
    SI, named in the column), and its outputs (SI, named in the column)."""
    cols = ["sample", *(f"{t.parameter}_{u.replace('*', '')}" for t, (u, _) in
                        zip(r.tolerances, r.parameter_units(), strict=True)), "failed"]
    data = [np.arange(1, r.samples + 1), *r.drawn_in_units().T,
            r.outputs["failed"].astype(int)]
    u = r.unstable()
    if u is not None:
        cols.append("unstable")
        data.append(u.any(axis=1).astype(int))
    found = scalars(r.outputs, r.layout)
    if found:       # round-off shown as 0, among all the samples' values of each output
        shown = round_off_zeroed(np.stack([v for _, v in found], axis=1),
                                 np.array([[f"{s.output}|{s.unit}" for s, _ in found]] *
                                          len(found[0][1])))
        for k, (s, _) in enumerate(found):
            cols.append(f"{s.label}_{s.unit.replace(' ', '')}")
            data.append(shown[:, k])
    return Table(tuple(cols), [tuple(x.item() for x in row) for row in zip(*data, strict=True)])


def _pct(x: float) -> str:
    return f"{100 * x:.3g} %"


def robustness_lines(r) -> list[str]:
    """The verdict (probability of instability with its interval, where), the spread of
    the modes, and the ranking by the total Sobol' index of j's maximum."""
    unit = r.head.get("speed_unit")
    ok = int(r.analysed.sum())
    out = [f"{r.samples} samples ({ok} analysed) over {len(r.inputs)} independent inputs, "
           f"seed {r.seed}"]
    p = r.probability_unstable()
    if p is not None:
        where = r.unstable_speeds()
        at = (f"; unstable in some draw at {len(where)} of {len(r.layout.speeds_hz)} speeds, "
              f"{shown(where[0], unit, 'Hz')} to {shown(where[-1], unit, 'Hz')}"
              if where else "")
        out.insert(0, f"probability that some speed is unstable: {_pct(p.value)} "
                      f"({round(100 * p.confidence):d} % confidence interval {_pct(p.low)} to "
                      f"{_pct(p.high)}; {p.count} of {p.samples} samples){at}")
    for q in r.quantile_rows():
        if q["output"] == "mode_frequency":
            out.append(f"  mode {q['mode']}: {q['nominal']:.4g} Hz nominal, 5-95 % "
                       f"{q['q05']:.4g} to {q['q95']:.4g} Hz")
    for s in r.sobol:
        if s.output == "max_instability_factor":
            top = s.rows()[:3]
            out.append("  ranking by total Sobol' index of the largest j (with its "
                       "confidence half-width; more samples narrow it): " + ", ".join(
                           f"{x['input']} {x['total']:.2f} ± {x['total_conf']:.2f}"
                           for x in top))
    return out
