"""The engineer's tables of ``report.html`` for ``robustness`` and ``sensitivity``, from
the summary: the probability of instability with its interval and where, the spread of
the modes and static deflections, the ranking by Sobol' index, and the largest
elasticities per output."""

from __future__ import annotations

import html

from enginemount.report.roundoff import quantile_rows_shown, sensitivity_rows_shown
from enginemount.report.sections import num, speed_text, table_html

__all__ = ["robustness_tables", "sensitivity_tables", "robust_design_tables"]


def _pct(x) -> str:
    return f"{num(100 * x, 3)} %"


def _where(q: dict, unit: str | None = None) -> str:
    """What a quantile row is of, its speed in the unit the user typed."""
    items = [str(q[k]) for k in ("load_case", "mount", "axis", "mode") if k in q]
    if q.get("speed_hz") is not None:
        items.append(speed_text(q["speed_hz"], unit))
    return html.escape(", ".join(items))


def _tolerances(s: dict) -> str:
    """The tolerances drawn, each in the unit typed at its parameter's key (else SI)."""
    rows = [[html.escape(t["parameter"]), html.escape(t["unit"]), num(t["nominal"], 6),
             html.escape(t["distribution"]), num(t["tolerance"], 4),
             f"{num(t['low'], 6)} to {num(t['high'], 6)}", html.escape(t["input"])]
            for t in s.get("tolerances", [])]
    if not rows:
        return ""
    return "<h3>Tolerances</h3>" + table_html(
        "each parameter's tolerance (uniform: the half-width; normal: 3 sigma; lognormal: "
        "the 3-sigma factor minus 1, times the value) and the range of its draws, in the "
        "unit typed at its key", ["parameter", "unit", "nominal", "distribution",
                                  "tolerance", "range", "drawn from"], rows)


def robustness_tables(s: dict) -> str:
    """Probability, spread and ranking of ``kind: robustness``."""
    if s.get("kind") != "robustness":
        return ""
    unit = s.get("speed_unit")
    out = []
    p = s.get("probability_unstable")
    if p is not None:
        lo, hi = p["confidence_interval"]
        where = s.get("unstable_in_some_sample_hz") or []
        at = (f" Unstable in some draw at {len(where)} speeds from "
              f"{speed_text(where[0], unit)} to {speed_text(where[-1], unit)}."
              if where else " No speed unstable in any draw.")
        out.append(f"<h3>Stability under the tolerances</h3><p>Probability that some speed "
                   f"is unstable: <b>{_pct(p['value'])}</b> ({num(100 * p['confidence'], 3)}"
                   f" % confidence interval {_pct(lo)} to {_pct(hi)}; {p['count']} of "
                   f"{p['samples']} samples).{at}</p>")
        rows = [[speed_text(r["speed_hz"], unit), _pct(r["probability_unstable"]),
                 num(r["j_q50"], 7), num(r["j_q95"], 7), num(r["j_max"], 7)]
                for r in s.get("speeds", []) if r["probability_unstable"] > 0]
        if rows:
            out.append(table_html("speeds unstable in some draw", [
                "speed", "probability unstable", "median j", "95 % j", "largest j"], rows))
    out.append(_tolerances(s))
    spread = [[html.escape(q["output"]), _where(q, unit), html.escape(q["unit"]), num(q["nominal"]),
               num(q["q05"]), num(q["q50"]), num(q["q95"])]
              for q in quantile_rows_shown(s.get("quantiles", []))
              if q["output"] in ("mode_frequency", "mode_energy_fraction", "force_rms")]
    if spread:
        out.append("<h3>Spread of the outputs</h3>" + table_html(
            "nominal value and 5 %, 50 %, 95 % quantiles (all outputs: "
            "robustness_quantiles.csv)",
            ["output", "of", "unit", "nominal", "5 %", "50 %", "95 %"], spread))
    sob = [r for r in s.get("sobol_indices", []) if r["output"] == "max_instability_factor"]
    sob = sob or s.get("sobol_indices", [])
    if sob:
        out.append("<h3>Which tolerance matters most</h3>" + table_html(
            f"Sobol' indices of {sob[0]['output']} ({html.escape(s.get('sobol_library', ''))})",
            ["input", "first order", "total"],
            [[html.escape(r["input"]), num(r["first_order"], 3), num(r["total"], 3)]
             for r in sob if r["output"] == sob[0]["output"]][:12]))
    return "".join(out)


def _probability(p: dict) -> str:
    lo, hi = p["confidence_interval"]
    return (f"{_pct(p['value'])} ({num(100 * p['confidence'], 3)} % interval {_pct(lo)} to "
            f"{_pct(hi)}; {p['count']} of {p['samples']})")


def robust_design_tables(s: dict) -> str:
    """The robust optimisation of ``kind: optimize`` (``analysis.robust``): the
    probability of a violation of the robust and of the nominal optimum, per constraint,
    and the exchange loop."""
    r = s.get("robust") if s.get("kind") == "optimize" else None
    if not r:
        return ""
    word = {"met": "met", "not_demonstrated": "NOT demonstrated (only the estimate is "
            "within it: more samples)", "not_met": "NOT met"}[r["probability_met"]]
    out = [f"<h3>Robust design under the tolerances</h3><p>Probability of a violation "
           f"at the robust optimum: <b>{_probability(r['probability_violation'])}</b> "
           f"against the allowed {_pct(r['probability'])}: <b>{word}</b>. Method: "
           f"{html.escape(r['method'])}, objective {html.escape(r['objective'])}.</p>"]
    mc, nom = r["monte_carlo"], r["monte_carlo_nominal_optimum"]
    rows = [[html.escape(name), _probability(mc["probability_by_constraint"][name]),
             _probability(nom["probability_by_constraint"][name])]
            for name in mc["probability_by_constraint"]]
    rows.append(["unstable (j > 1)", _probability(mc["probability_unstable"]),
                 _probability(nom["probability_unstable"])])
    rows.append(["largest j over the realisations", num(mc["max_instability_factor"], 7),
                 num(nom["max_instability_factor"], 7)])
    out.append(table_html("the same realisations of each design (Monte Carlo, seed "
                          f"{mc['seed']})", ["constraint broken", "robust optimum",
                                             "nominal optimum"], rows))
    out.append(table_html("exchange loop (each round's check on the exchange sample)",
                          ["round", "objective", "realisations breaking a constraint",
                           "scenarios added"],
                          [[str(e["round"]), num(e["objective"]),
                            f"{e['violations']} of {e['samples']}",
                            str(len(e["scenarios_added"]))] for e in r["exchange_rounds"]]))
    return "".join(out)


def sensitivity_tables(s: dict) -> str:
    """The five largest elasticities of each output of ``kind: sensitivity``."""
    if s.get("kind") != "sensitivity":
        return ""
    unit = s.get("speed_unit")
    groups: dict = {}
    for r in sensitivity_rows_shown(s.get("sensitivities", [])):   # round-off as 0
        of = ", ".join(str(r[k]) for k in ("mode", "load_case", "mount", "axis") if k in r)
        groups.setdefault((r["output"], r.get("speed_hz"), of), []).append(r)
    rows = []
    for (output, speed, of), items in groups.items():
        items = sorted((r for r in items if r.get("elasticity") is not None),
                       key=lambda r: -abs(r["elasticity"]))[:5]
        at = speed_text(speed, unit) if speed is not None else (of or "")
        for r in items:
            ou, pu = _unit(r.get("output_unit")), r.get("parameter_unit") or "1"
            rows.append([html.escape(output), html.escape(at), html.escape(r["parameter"]),
                         f"{num(r['value'])} {html.escape(ou)}".strip(),
                         html.escape(f"{num(r['derivative'])} {ou} per {pu}".replace(
                             "  ", " ")), num(r["elasticity"], 3)])
    if not rows:
        return ""
    return "<h3>Largest elasticities</h3>" + table_html(
        "per output, the five parameters of largest |elasticity| (all: sensitivity.csv)",
        ["output", "at", "parameter", "value", "derivative (per the parameter's unit)",
         "elasticity (dimensionless)"], rows[:200])


def _unit(unit) -> str:
    """A unit as printed after a number: nothing for a dimensionless one."""
    return "" if unit in (None, "", "1", "dimensionless") else str(unit)
