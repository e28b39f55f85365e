"""The engineer's tables of ``report.html``, made from an analysis' summary (the numbers
of ``summary.json``, so the page and the file cannot disagree): the mounts (static load
per load case, dynamic RMS and peak per axis, top three orders), the modes with their
decoupling, the torque-roll axis and the elastic centre, stability and its unstable
intervals, the optimisation's before and after, the free forces and moments by order.
Every number carries its unit; speeds
are in the unit the user typed them (rpm or Hz); round-off is shown as 0
(:mod:`enginemount.report.roundoff`)."""

from __future__ import annotations

import html

import numpy as np

from enginemount.report.roundoff import round_off_zeroed
from enginemount.report.tables import SPEED_FACTORS

__all__ = ["kind_tables", "table_html", "speed_text", "num"]



def num(v, digits: int = 4) -> str:
    """A number to ``digits`` significant digits (no ``-0``), or the text of a non-number."""
    if isinstance(v, (int, float, np.floating)) and not isinstance(v, bool):
        text = f"{float(v):.{digits}g}"
        return "0" if text in ("-0", "0") else text
    return html.escape(str(v))


def speed_text(hz: float, unit: str | None) -> str:
    """A speed in the unit the user typed (one of :data:`SPEED_FACTORS`), else Hz."""
    factor = SPEED_FACTORS.get(unit or "Hz")
    return f"{num(hz, 5)} Hz" if factor is None else f"{num(factor * hz, 5)} {unit}"


def table_html(caption: str, columns, rows, cls: str = "") -> str:
    """An HTML table; ``columns`` carry their units."""
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return (f"<table class='{cls}'><caption>{html.escape(caption)}</caption><thead><tr>{head}"
            f"</tr></thead><tbody>{body}</tbody></table>")


def _triple(v, scale: float = 1.0, digits: int = 4) -> str:
    """``(x, y, z)``; entries below 1e-9 of the largest are round-off, shown as 0."""
    v = scale * np.asarray(v, dtype=float)
    v = np.where(np.abs(v) <= 1e-9 * np.abs(v).max(), 0.0, v)
    return "(" + ", ".join(num(x, digits) for x in v) + ")"


def _mounts_static(s: dict) -> str:
    loads = s.get("mount_loads")
    if not loads or not loads.get("load_cases"):
        return ""
    names = loads["mounts"]
    travel = loads.get("travel_m") or [None] * len(names)
    forces = round_off_zeroed([c["force_N"] for c in loads["load_cases"]])
    deflections = round_off_zeroed([c["deflection_m"] for c in loads["load_cases"]])
    rows = []
    for m, name in enumerate(names):
        for k, c in enumerate(loads["load_cases"]):
            f, d = forces[k, m], deflections[k, m]
            t = travel[m]
            limits = "" if t is None else ", ".join(
                f"{a}: {num(1e3 * x[0], 3)} to {num(1e3 * x[1], 3)}" for a, x in zip(
                    "xyz", t, strict=True) if x is not None)
            rows.append([html.escape(name), html.escape(c["name"]), *(num(x) for x in f),
                         *(num(1e3 * x, 3) for x in d), limits])
    cols = ["mount", "load case", "force x (N)", "force y (N)", "force z (N)",
            "deflection x (mm)", "deflection y (mm)", "deflection z (mm)", "travel (mm)"]
    return ("<h3>Mounts: static loads</h3><p>Force each mount transmits to its support and "
            "its deflection, per load case (gravity alone first).</p>"
            + table_html("static force and deflection per mount and load case", cols, rows))


def _response_fields(s: dict) -> dict | None:
    if "mount_force_rms_N" in s:
        return s
    for r in s.get("per_speed", ()):
        if r.get("speed_hz") == s.get("detail_speed_hz"):
            return r
    return None


def _top_orders(orders, amp, count: int = 3) -> str:
    a = np.linalg.norm(np.asarray(amp, dtype=float), axis=0)        # (orders,)
    keep = [k for k in np.argsort(-a, kind="stable") if orders[k] > 0 and a[k] > 0][:count]
    return "; ".join(f"order {num(orders[k])}: {num(a[k])} N" for k in keep)


def _mounts_dynamic(s: dict) -> str:
    r = _response_fields(s)
    if r is None:
        return ""
    unit = s.get("speed_unit")
    names = (s.get("mount_loads") or {}).get("mounts") or [
        f"mount {m + 1}" for m in range(len(r["mount_force_rms_N"]))]
    rms, peak = round_off_zeroed([r["mount_force_rms_N"], r["mount_force_peak_N"]])
    rows = []
    for m, name in enumerate(names):
        rows.append([html.escape(name), *(num(x) for x in rms[m]), *(num(x) for x in peak[m]),
                     _top_orders(r["orders"], r["mount_force_orders_N"][m])])
    cols = ["mount", "RMS x (N)", "RMS y (N)", "RMS z (N)", "peak x (N)", "peak y (N)",
            "peak z (N)", "top three orders (|f| over x, y, z)"]
    at = speed_text(r["speed_hz"], unit)
    what = (f" at {at}, the speed of the largest total force RMS of the sweep"
            if "per_speed" in s else f" at {at}")
    return (f"<h3>Mounts: dynamic forces</h3><p>The dynamic part (orders &gt; 0){what}; "
            f"the static part is in the table above.</p>"
            + table_html("dynamic RMS and peak force per mount and axis", cols, rows))


def _modes(s: dict) -> str:
    if "modes" not in s:
        return ""
    rows = [[str(i + 1), num(m["frequency_hz"]), html.escape(m["dominant_dof"]["dof"]),
             num(100 * m["dominant_dof"]["fraction"], 3),
             "" if m["angle_to_torque_roll_axis_deg"] is None
             else num(m["angle_to_torque_roll_axis_deg"], 3)]
            for i, m in enumerate(s["modes"])]
    out = ("<h3>Rigid-body modes</h3>" + table_html(
        "modes and their decoupling", ["mode", "frequency (Hz)", "dominant DOF",
                                       "its kinetic energy (%)",
                                       "rotation axis to the torque-roll axis (deg)"], rows))
    line, centre = s.get("torque_roll_axis_line"), s.get("elastic_centre")
    items = []
    if line:
        items.append(f"<li>Torque-roll axis: the line through the centre of mass "
                     f"{_triple(line['point_m'], 1e3, 4)} mm along "
                     f"{_triple(line['direction'], 1.0, 4)}, at "
                     f"{num(line['angle_to_crank_axis_deg'], 3)} deg to the crank axis.</li>")
    if centre:
        items.append(f"<li>Elastic centre of the mounts: {_triple(centre['point_m'], 1e3, 4)}"
                     f" mm; a force there turns the engine as if applied "
                     f"{num(1e3 * centre['residual_m'], 3)} mm away (0 mm: exact).</li>")
    return out + (f"<ul>{''.join(items)}</ul>" if items else "")


def _stability(s: dict) -> str:
    unit = s.get("speed_unit")
    rows = []
    for series in s.get("series", ()):
        iv = series.get("unstable_intervals_hz") or []
        text = "; ".join(f"{speed_text(lo, unit)} to {speed_text(hi, unit)}" for lo, hi in iv)
        rows.append([html.escape(series["label"]), num(max(series["instability_factor"]), 7),
                     text or "none"])
    if rows:
        return "<h3>Stability</h3>" + table_html(
            "instability factor and unstable intervals by series",
            ["series", "largest j on the grid (dimensionless)", "unstable intervals"], rows)
    if "unstable_speeds_hz" in s:
        bad = s["unstable_speeds_hz"]
        return ("<h3>Stability</h3><p>Homogeneous system unstable at "
                + (", ".join(speed_text(f, unit) for f in bad) if bad else "no speed")
                + f" of the sweep; largest j = {num(max(s['instability_factor']), 7)}.</p>")
    if "unstable_fraction" in s:
        return (f"<h3>Stability</h3><p>{num(100 * s['unstable_fraction'], 3)} % of the chart "
                f"unstable; largest j = {num(s['max_instability_factor'], 7)}.</p>")
    return ""


def _optimisation(s: dict) -> str:
    if s.get("kind") != "optimize" or "design" not in s:
        return ""
    rows = []
    for d in s["design"]:
        lo, hi, x = d["lower"], d["upper"], d["final"]
        tol = 1e-6 * (hi - lo)
        active = "lower bound" if x - lo <= tol else "upper bound" if hi - x <= tol else ""
        u = html.escape(d.get("unit", ""))
        rows.append([html.escape(str(d["parameter"])), u, num(lo), num(hi), num(d["initial"]),
                     num(x, 6), active])
    out = "<h3>Optimisation: before and after</h3>" + table_html(
        "design variables", ["parameter", "unit", "lower", "upper", "start", "optimum",
                             "active bound"], rows)
    return out + _constraints(s)


def _constraints(s: dict) -> str:
    v = s.get("verification") or {}
    rows = []
    if "max_instability_factor" in v:
        j, rho = v["max_instability_factor"], s.get("rho_max")
        rows.append(["stability: largest j over the speeds (dimensionless)", num(j, 7),
                     f"&le; {num(rho, 7)}", _active(j, rho)])
    for c in v.get("static_limits", ()):
        d, cap = abs(c["deflection_m"]), c["max_m"]
        rows.append([html.escape(f"static deflection, mount {c['mount']} {c['axis']}, "
                                 f"{c['load_case']} (mm)"), num(1e3 * d), f"&le; "
                     f"{num(1e3 * cap)}", _active(d, cap)])
    for c in v.get("mode_windows", ()):
        rows.append([html.escape(f"{c['mode']} mode (Hz)"), num(c["frequency_hz"]),
                     "ok" if c.get("ok") else "violated", ""])
    if not rows:
        return ""
    return table_html("constraints at the optimum (verified)", ["constraint", "value",
                                                                 "limit", "active"], rows)


def _active(value: float, limit: float) -> str:
    return "active" if limit is not None and value >= (1 - 1e-4) * limit else ""


def _balance(s: dict) -> str:
    if s.get("kind") != "balance" or "free_force_N" not in s:
        return ""
    unit = s.get("speed_unit")
    force, moment = np.asarray(s["free_force_N"]), np.asarray(s["free_moment_cm_N_m"])
    phase = np.asarray(s["free_force_phase_deg"])
    if force.ndim == 3:             # a grid: the highest speed
        k = int(np.argmax(s["speeds_hz"]))
        force, moment, phase, at = force[k], moment[k], phase[k], s["speeds_hz"][k]
        what = f"at {speed_text(at, unit)}, the highest speed of the grid"
    else:
        what = f"at {speed_text(s['speed_hz'], unit)}"
    rows = [[num(o), *(num(x) for x in f), *(num(x, 3) for x in p), *(num(x) for x in m)]
            for o, f, p, m in zip(s["orders"], force, phase, moment, strict=True)]
    cols = ["order", "force x (N)", "force y (N)", "force z (N)", "phase x (deg)",
            "phase y (deg)", "phase z (deg)", "moment x (N m)", "moment y (N m)",
            "moment z (N m)"]
    c = s.get("centre_of_mass_m")
    where = f" about the centre of mass {_triple(c, 1e3, 4)} mm" if c is not None else ""
    return (f"<h3>Free forces and moments</h3><p>What the engine exerts on rigid supports "
            f"{what}, by order (amplitude, and phase: amplitude cos(order &gamma; + phase)); "
            f"moments{where}, the moments about the origin in "
            f"<code>summary.json</code>. 0: below round-off.</p>"
            + table_html("free forces and moments by order", cols, rows))


def kind_tables(summary: dict) -> str:
    """The engineer's tables of one analysis (module docstring), as HTML."""
    return "".join(f(summary) for f in (_mounts_static, _mounts_dynamic, _modes, _stability,
                                        _optimisation, _balance))
