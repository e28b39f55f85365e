"""From a validated :class:`~enginemount.problem.Problem` to a :class:`RunOutput`:
one function per analysis kind, registered in :data:`RUNNERS`."""

from __future__ import annotations

import copy

import numpy as np

from enginemount import __version__
from enginemount.analyses.points import chart, check_axes, check_overrides, multipliers_at, sweep, time_history
from enginemount.errors import ProblemError
from enginemount.monodromy.driver import floquet
from enginemount.models import model_for
from enginemount.report.writing import RunOutput, Table, unit_suffix
from enginemount.problem.build import Problem

__all__ = ["run_problem", "check_problem", "RUNNERS"]


def _header(problem: Problem, model) -> dict:
    return {"name": problem.name, "description": problem.description, "kind": problem.kind,
            "formulation": problem.formulation, "model": "sdof" if problem.sdof else "engine",
            "enginemount_version": __version__, "n_dof": len(model.dof_names),
            "dof": [f"{n} ({u})" for n, u in zip(model.dof_names, model.dof_units,
                                                  strict=True)]}


def _integrator_name(method: str) -> str:
    """``rk4`` -> ``RK4``, ``gauss16`` -> ``Gauss-Legendre order-16``."""
    return "RK4" if method == "rk4" else f"Gauss-Legendre order-{method[5:]}"


def _floquet_fields(r) -> dict:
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


def _multipliers_table(r, time_unit: str) -> Table:
    a = r.exponents
    per = f"per_{time_unit}"
    cols = ("index", "re_dimless", "im_dimless", "abs_dimless", "angle_deg",
            f"exponent_re_{per}", f"exponent_im_rad_{per}")
    rows = [(i + 1, b.real, b.imag, abs(b), np.degrees(np.angle(b)), e.real, e.imag)
            for i, (b, e) in enumerate(zip(r.multipliers, a, strict=True))]
    return Table(cols, rows)


#: Set by the command line (--workers, --scheduler); override the problem file.
EXECUTION = {"workers": None, "scheduler": None, "checkpoint": None}


def _workers(spec):
    return EXECUTION["workers"] if EXECUTION["workers"] is not None else spec.workers


def _scheduler(spec):
    return EXECUTION["scheduler"] if EXECUTION["scheduler"] is not None else spec.scheduler


def _speed(problem):
    return None if problem.sdof is not None else problem.analysis.speed_hz


def _formulations(problem: Problem) -> list[str]:
    names = getattr(problem.analysis, "formulations", None) or [problem.formulation]
    return list(dict.fromkeys(names))


def run_multipliers(problem: Problem, model, progress=None) -> RunOutput:
    spec = problem.analysis
    names = _formulations(problem)
    results = {}
    for name in names:
        m = model if name == problem.formulation else model_for(problem, name)
        results[name] = multipliers_at(m, _speed(problem), spec.accuracy, spec.steps,
                                       spec.integrator)
    first = results[names[0]]
    r = first.floquet
    summary = _header(problem, model) | {"formulation": names[0], "speed_hz": first.speed_hz}
    summary |= _floquet_fields(r)
    summary["units"] = {"speed_hz": "Hz", "period_s": "s", "multipliers": "dimensionless [re, im]",
                        "error_estimate": "dimensionless (absolute error of the multipliers)"}
    tu = model.time_unit
    where = f" at {first.speed_hz:g} Hz" if first.speed_hz else ""
    lines = []
    for name, res in results.items():
        fr = res.floquet
        lines += [f"multipliers{where}, formulation {name} (T = {fr.period:.6g} {tu}): "
                  f"j = {fr.instability_factor:.7f}, {fr.stability}",
                  f"  {fr.steps} {_integrator_name(fr.method)} steps per period, "
                  f"error estimate {fr.error_estimate:.2e}, "
                  f"Liouville residual {fr.liouville_residual:.2e}"]
        lines += [f"  {b.real:+.7f} {b.imag:+.7f}i   |b| = {abs(b):.7f}" for b in fr.multipliers]
    tables = {"multipliers": _multipliers_table(r, tu)}
    if len(names) == 1:
        figures = {"multipliers": first.plot()}
    else:
        from enginemount.report.plotting import plot_multipliers_compare

        summary["comparison"] = [{"formulation": n} | _floquet_fields(results[n].floquet)
                                 for n in names]
        cols = ["index"] + [f"{n}_{c}" for n in names for c in ("re_dimless", "im_dimless",
                                                                  "abs_dimless")]
        rows = []
        for i in range(len(r.multipliers)):
            row = [i + 1]
            for n in names:
                b = results[n].floquet.multipliers[i]
                row += [b.real, b.imag, abs(b)]
            rows.append(tuple(row))
        tables["multipliers_compare"] = Table(tuple(cols), rows)
        figures = {"multipliers": plot_multipliers_compare({n: results[n].floquet
                                                            for n in names})}
    return RunOutput(summary, tables, figures, lines)


def run_sweep(problem: Problem, model, progress=None) -> RunOutput:
    spec = problem.analysis
    base_series = [(s.label, dict(s.set)) for s in spec.series] or [("base", {})]
    names = _formulations(problem)
    parts = []
    for name in names:
        m = model if name == problem.formulation else model_for(problem, name)
        parts.append(sweep(m, spec.speeds(), base_series, spec.accuracy, spec.steps, progress,
                           allow_nonphysical=problem.allow_nonphysical,
                           workers=_workers(spec), scheduler=_scheduler(spec),
                           checkpoint=EXECUTION["checkpoint"], method=spec.integrator))
    res = parts[0] if len(parts) == 1 else _join_sweeps(parts, names)
    series = [(label, ov) for _ in names for label, ov in base_series]
    single = len(series) == 1
    per_series = []
    for s, (_label, ov) in enumerate(series):
        pk = res.peaks[s]
        per_series.append({
            "label": res.labels[s], "formulation": names[s // len(base_series)], "set": ov,
            "instability_factor": res.instability_factor[s],
            "error_estimate": res.error_estimate[s],
            "steps": res.steps[s],
            "liouville_residual_max": float(res.liouville_residual[s].max()),
            "all_converged": bool(res.converged[s].all()),
            "unstable_intervals_hz": res.intervals(s),
            "max_instability_factor_on_grid": float(res.instability_factor[s].max()),
            "speed_of_max_on_grid_hz": float(res.speeds_hz[np.argmax(res.instability_factor[s])]),
            "peak": None if pk is None else {"speed_hz": pk[0], "instability_factor": pk[1]},
        })
    summary = _header(problem, model) | {
        "speeds_hz": res.speeds_hz,
        "labels": list(res.labels),
        "instability_factor": (res.instability_factor[0] if single else res.instability_factor),
        "accuracy_requested": spec.accuracy,
        "integrator": spec.integrator,
        "series": per_series,
        "units": {"speeds_hz": "Hz", "instability_factor": "dimensionless",
                  "unstable_intervals_hz": "Hz (first and last unstable grid speed)"},
    }
    rows = []
    for s, label in enumerate(res.labels):
        for i, f in enumerate(res.speeds_hz):
            rows.append((label, f, res.instability_factor[s, i], res.error_estimate[s, i],
                         res.steps[s, i], res.liouville_residual[s, i], not res.unstable[s, i]))
    table = Table(("series", "speed_hz", "instability_factor_dimless", "error_estimate_dimless",
                   "steps", "liouville_residual_dimless", "stable"), rows)
    lines = [f"sweep over {res.speeds_hz.size} speeds, {res.speeds_hz[0]:g} to "
             f"{res.speeds_hz[-1]:g} Hz"]
    for d in per_series:
        iv = ", ".join(f"[{a:.3f}, {b:.3f}] Hz" for a, b in d["unstable_intervals_hz"]) or "none"
        pk = d["peak"]
        pk_txt = (f"; peak j = {pk['instability_factor']:.5f} at {pk['speed_hz']:.4f} Hz"
                  if pk else "")
        lines.append(f"  {d['label']}: unstable {iv}{pk_txt}")
        if not d["all_converged"]:
            lines.append("    warning: some points did not reach the requested accuracy")
    return RunOutput(summary, {"sweep": table}, {"sweep": res.plot()}, lines)


def _join_sweeps(parts, names):
    """One SweepResult with the series of each formulation, labelled by formulation."""
    from dataclasses import replace

    cat = {f: np.concatenate([getattr(p, f) for p in parts], axis=0)
           for f in ("instability_factor", "error_estimate", "liouville_residual", "steps",
                     "converged", "unstable")}
    labels = tuple(f"{label} ({n})" for p, n in zip(parts, names, strict=True)
                   for label in p.labels)
    peaks = tuple(pk for p in parts for pk in p.peaks)
    return replace(parts[0], labels=labels, peaks=peaks, **cat)


def run_chart(problem: Problem, model, progress=None) -> RunOutput:
    spec = problem.analysis
    base = {} if problem.sdof is not None or spec.speed_hz is None else {"speed_hz": spec.speed_hz}
    res = chart(model, spec.x.parameter, spec.x.values(), spec.y.parameter, spec.y.values(), base,
                spec.accuracy, spec.steps, progress, problem.allow_nonphysical,
                workers=_workers(spec), scheduler=_scheduler(spec),
                checkpoint=EXECUTION["checkpoint"], method=spec.integrator)
    xs, ys = unit_suffix(res.x_unit), unit_suffix(res.y_unit)
    xc, yc = f"{res.x_name}_{xs}", f"{res.y_name}_{ys}"
    rows = []
    for iy, yv in enumerate(res.y):
        for ix, xv in enumerate(res.x):
            rows.append((xv, yv, res.instability_factor[iy, ix], res.error_estimate[iy, ix],
                         res.steps[iy, ix], bool(res.unstable[iy, ix])))
    table = Table((xc, yc, "instability_factor_dimless", "error_estimate_dimless", "steps",
                   "unstable"), rows)
    summary = _header(problem, model) | {
        "x": {"parameter": res.x_name, "unit": res.x_unit, "values": res.x},
        "y": {"parameter": res.y_name, "unit": res.y_unit, "values": res.y},
        "speed_hz": base.get("speed_hz"),
        "instability_factor": res.instability_factor,
        "unstable_fraction": float(res.unstable.mean()),
        "max_instability_factor": float(res.instability_factor.max()),
        "accuracy_requested": spec.accuracy,
        "integrator": spec.integrator,
        "units": {"instability_factor": "dimensionless, rows along y, columns along x"},
    }
    lines = [f"chart {res.y.size} x {res.x.size} points over ({res.x_name}, {res.y_name}): "
             f"{100 * res.unstable.mean():.1f} % unstable, max j = "
             f"{res.instability_factor.max():.5f}"]
    return RunOutput(summary, {"chart": table}, {"chart": res.plot()}, lines)


def run_time_history(problem: Problem, model, progress=None) -> RunOutput:
    spec = problem.analysis
    res = time_history(model, _speed(problem), spec.initial.q, spec.initial.qdot, spec.duration_s,
                       spec.periods, spec.accuracy, spec.steps)
    tu = res.time_unit
    cols = [f"t_{tu}"]
    cols += [f"{n}_{u}" for n, u in zip(res.dof_names, res.dof_units, strict=True)]
    cols += [f"{n}dot_{u}_per_{tu}" for n, u in zip(res.dof_names, res.dof_units, strict=True)]
    rows = np.column_stack([res.t, res.q.T, res.qdot.T]).tolist()
    fl = res.floquet
    k = res.q.shape[0] - 1
    summary = _header(problem, model) | {
        "speed_hz": res.speed_hz, "duration": float(res.t[-1]), "time_unit": tu,
        "samples": int(res.t.size), "steps_per_period": fl.steps,
        "instability_factor": fl.instability_factor, "stability": fl.stability,
        "max_abs": {n: float(np.abs(res.q[i]).max()) for i, n in enumerate(res.dof_names)},
        "plotted_dof": res.dof_names[k],
    }
    lines = [f"time history over {res.t[-1]:.6g} {tu} ({res.t.size} samples), "
             f"j = {fl.instability_factor:.5f} ({fl.stability}); max |{res.dof_names[k]}| = "
             f"{np.abs(res.q[k]).max():.4g} {res.dof_units[k]}"]
    return RunOutput(summary, {"time_history": Table(tuple(cols), rows)},
                     {"time_history": res.plot()}, lines)


def _response_options(spec) -> dict:
    if spec.method == "collocation":
        return {"intervals": spec.intervals, "degree": spec.degree, "scheme": spec.scheme,
                "samples": spec.samples}
    return {"steps": spec.steps, "samples": spec.samples}


def _axes_names(prefix: str, unit: str) -> list[str]:
    return [f"{prefix}_{a}_{unit}" for a in "xyz"]


def _response_fields(r) -> dict:
    """JSON fields of one ResponseResult (units in the keys)."""
    f = r.forces
    fo, mo = f.total_orders
    rf, rm = f.rms_total()
    return {
        "speed_hz": r.speed_hz,
        "method": r.response.method,
        "resolution": r.response.resolution,
        "error_estimate": r.response.error_estimate,
        "instability_factor": r.floquet.instability_factor,
        "multipliers": [[float(b.real), float(b.imag)] for b in r.floquet.multipliers],
        "stable": r.response.stable,
        "condition_min_abs_1_minus_b": r.response.condition,
        "warnings": list(r.response.warnings),
        "response_amplitude": {"q_max_abs": np.abs(r.response.q).max(axis=1),
                               "qdot_max_abs": np.abs(r.response.qdot).max(axis=1)},
        "mount_force_rms_N": f.rms,
        "mount_force_peak_N": f.peak,
        "mount_force_orders_N": f.mount_orders,
        "total_force_rms_N": rf,
        "total_moment_rms_N_m": rm,
        "total_force_peak_N": np.abs(f.total_force).max(axis=1),
        "total_moment_peak_N_m": np.abs(f.total_moment).max(axis=1),
        "total_force_orders_N": fo,
        "total_moment_orders_N_m": mo,
        "static_equilibrium_q": r.static_q,
        "static_mount_deflection_m": r.static_deflection,
    }


def _force_table(r) -> Table:
    f = r.forces
    nm = f.mount_force.shape[0]
    cols = ["t_s"] + [c for m in range(nm) for c in _axes_names(f"mount{m + 1}", "N")]
    cols += _axes_names("total_force", "N") + _axes_names("total_moment", "N_m")
    data = np.column_stack([f.t, f.mount_force.reshape(nm * 3, -1).T, f.total_force.T,
                            f.total_moment.T])
    return Table(tuple(cols), data.tolist())


def _orders_table(r) -> Table:
    f = r.forces
    nm = f.mount_force.shape[0]
    mo = f.mount_orders
    fo, mm = f.total_orders
    cols = ["order"] + [c for m in range(nm) for c in _axes_names(f"mount{m + 1}", "N")]
    cols += _axes_names("total_force", "N") + _axes_names("total_moment", "N_m")
    data = np.column_stack([np.arange(fo.shape[1]), mo.reshape(nm * 3, -1).T, fo.T, mm.T])
    return Table(tuple(cols), data.tolist())


def _response_table(r, model) -> Table:
    resp = r.response
    cols = ["t_s"] + [f"{n}_{u}" for n, u in zip(model.dof_names, model.dof_units, strict=True)]
    cols += [f"{n}dot_{u}_per_s" for n, u in zip(model.dof_names, model.dof_units, strict=True)]
    return Table(tuple(cols), np.column_stack([resp.t, resp.q.T, resp.qdot.T]).tolist())


def run_response(problem: Problem, model, progress=None) -> RunOutput:
    from enginemount.response.forced import response_at
    from enginemount.report.plotting import plot_forces, plot_orders

    spec = problem.analysis
    r = response_at(model, spec.speed_hz, spec.method, spec.orders, **_response_options(spec))
    summary = _header(problem, model) | _response_fields(r)
    summary["units"] = {"forces": "N", "moments": "N m", "static_mount_deflection_m": "m",
                        "error_estimate": "relative to max |x| (mesh refinement or step "
                                          "doubling)", "q": "m, m, m, rad, rad, rad"}
    rf, rm = r.forces.rms_total()
    lines = [f"periodic response at {r.speed_hz:g} Hz by {r.response.method} "
             f"({r.response.resolution}), error estimate {r.response.error_estimate:.2e}",
             f"  total force RMS [x, y, z] = {np.array2string(rf, precision=4)} N, "
             f"moment RMS = {np.array2string(rm, precision=4)} N m",
             f"  homogeneous j = {r.floquet.instability_factor:.6f} "
             f"({'stable' if r.response.stable else 'UNSTABLE'})"]
    lines += [f"  warning: {w}" for w in r.response.warnings]
    tables = {"response": _response_table(r, model), "forces": _force_table(r),
              "orders": _orders_table(r)}
    figures = {"forces": plot_forces({"time-varying": r}), "orders": plot_orders(
        {"time-varying": r})}
    return RunOutput(summary, tables, figures, lines)


def run_compare(problem: Problem, model, progress=None) -> RunOutput:
    from enginemount.response.forced import compare
    from enginemount.report.plotting import plot_compare_speed, plot_forces, plot_orders

    spec = problem.analysis
    res = compare(model, spec.speeds(), spec.method, spec.orders, **_response_options(spec))
    per_speed = []
    for i, f in enumerate(res.speeds_hz):
        per_speed.append({
            "speed_hz": f,
            "dof_difference": res.dof_difference[i],
            "mount_force_difference": res.mount_difference[i],
            "total_force_difference": res.total_force_difference[i],
            "total_moment_difference": res.total_moment_difference[i],
            "time_varying": _response_fields(res.varying[i]),
            "constant": _response_fields(res.constant[i]),
        })
    summary = _header(problem, model) | {
        "speeds_hz": res.speeds_hz,
        "max_total_force_difference": float(res.total_force_difference.max()),
        "max_mount_force_difference": float(res.mount_difference.max()),
        "instability_factor_time_varying": [r.floquet.instability_factor for r in res.varying],
        "instability_factor_constant": [r.floquet.instability_factor for r in res.constant],
        "per_speed": per_speed,
        "units": {"differences": "RMS(varying - constant) / RMS(varying), dimensionless",
                  "forces": "N", "moments": "N m"},
    }
    nm = res.mount_difference.shape[1]
    cols = (["speed_hz"] + [f"{n}_difference_dimless" for n in model.dof_names]
            + [f"mount{m + 1}_force_difference_dimless" for m in range(nm)]
            + ["total_force_difference_dimless", "total_moment_difference_dimless",
               "j_time_varying_dimless", "j_constant_dimless"]
            + _axes_names("total_force_rms_time_varying", "N")
            + _axes_names("total_force_rms_constant", "N"))
    rows = []
    for i, f in enumerate(res.speeds_hz):
        rows.append(tuple([f, *res.dof_difference[i], *res.mount_difference[i],
                           res.total_force_difference[i], res.total_moment_difference[i],
                           res.varying[i].floquet.instability_factor,
                           res.constant[i].floquet.instability_factor,
                           *res.varying[i].forces.rms_total()[0],
                           *res.constant[i].forces.rms_total()[0]]))
    worst = int(np.argmax(res.total_force_difference))
    pair = {"time-varying": res.varying[worst], "constant": res.constant[worst]}
    figures = {"forces": plot_forces(pair, title=f"Transmitted forces at "
                                                 f"{res.speeds_hz[worst]:g} Hz"),
               "orders": plot_orders(pair, title=f"Orders at {res.speeds_hz[worst]:g} Hz")}
    if res.speeds_hz.size > 1:
        figures["difference"] = plot_compare_speed(res)
    lines = [f"time-varying vs constant model at {res.speeds_hz.size} speed(s), "
             f"{res.speeds_hz.min():g} to {res.speeds_hz.max():g} Hz",
             f"  largest relative difference: total force {res.total_force_difference.max():.3e}"
             f" at {res.speeds_hz[worst]:g} Hz, mount force {res.mount_difference.max():.3e}"]
    for i, f in enumerate(res.speeds_hz):
        for w in res.varying[i].response.warnings:
            lines.append(f"  {f:g} Hz: warning: {w}")
    return RunOutput(summary, {"compare": Table(tuple(cols), rows), "forces": _force_table(
        res.varying[worst])}, figures, lines)


def run_optimize(problem: Problem, model, progress=None) -> RunOutput:
    from enginemount.design.optimizer import DesignProblem, DesignVariable, optimize_mounts
    from enginemount.report.plotting import plot_convergence, plot_design_forces, plot_design_stability
    from enginemount.problem.dump import dump_problem, set_parameter

    spec = problem.analysis
    design = tuple(DesignVariable(d.parameter, d.lower, d.upper, d.start) for d in spec.design)
    dp = DesignProblem(design, tuple(float(f) for f in spec.speeds()),
                       None if spec.weights is None else tuple(spec.weights), spec.objective,
                       spec.moment_length, spec.rho_max, spec.max_static_deflection,
                       None if spec.natural_frequencies_hz is None else
                       (spec.natural_frequencies_hz.min, spec.natural_frequencies_hz.max),
                       spec.intervals, spec.degree,
                       None if spec.steps is None else tuple(spec.steps), spec.max_iter)
    res = optimize_mounts(model, dp)
    pv = model.parameters
    idx = [pv.index(d.parameter) for d in design]
    before, after = pv.values.copy(), pv.values.copy()
    before[idx], after[idx] = res.start, res.optimum
    ver = res.verification
    dense = np.asarray(ver["speeds_hz"])
    j_before = []
    for f in dense:
        v = before.copy()
        v[pv.index("speed_hz")] = f
        j_before.append(floquet(model.system(v), accuracy=1e-9).instability_factor)
    j_before = np.array(j_before)
    rms_before, rms_after = _force_rms_by_speed(model, dp.speeds_hz, before, after)
    summary = _header(problem, model) | {
        "success": res.success,
        "message": res.message,
        "solver_status": res.solver_status,
        "iterations": res.iterations,
        "solver_wall_time_s": res.wall_time_s,
        "objective": spec.objective,
        "objective_initial": res.objective_initial,
        "objective_final": res.objective_final,
        "objective_reduction": 1 - res.objective_final / res.objective_initial,
        "rho_max": spec.rho_max,
        "speeds_hz": list(dp.speeds_hz),
        "design": [{"parameter": n, "unit": pv.unit(n), "lower": d.lower, "upper": d.upper,
                    "initial": float(a), "final": float(b)}
                   for n, d, a, b in zip(res.names, design, res.start, res.optimum,
                                         strict=True)],
        "stability_margin_initial": float(spec.rho_max - res.j_initial.max()),
        "stability_margin_final": float(spec.rho_max - res.j_final.max()),
        "instability_factor_initial": res.j_initial,
        "instability_factor_final": res.j_final,
        "history": list(res.history),
        "verification": ver | {"instability_factor_initial_design": j_before},
        "total_force_rms_N_initial": rms_before,
        "total_force_rms_N_final": rms_after,
        "units": {"objective": "N^2" if spec.objective == "total_mean_square" else "N",
                  "speeds_hz": "Hz", "rho_max": "dimensionless"},
    }
    data = copy.deepcopy(problem.source)
    for n, value, d in zip(res.names, res.optimum, data["analysis"]["design"], strict=True):
        set_parameter(data, n, float(value))
        d["start"] = float(value)
    header = (f"# Optimised by enginemount from problem {problem.name!r}: {res.message}\n"
              f"# Re-run with: enginemount run optimized.yaml\n")
    data["name"] = f"{problem.name}-optimized"
    lines = [f"optimisation {'succeeded' if res.success else 'FAILED'}: {res.message}",
             f"  objective {res.objective_initial:.6g} -> {res.objective_final:.6g} "
             f"({100 * (1 - res.objective_final / res.objective_initial):.1f} % lower), "
             f"{res.iterations} Ipopt iterations, {res.wall_time_s:.1f} s",
             f"  max |multiplier|: {res.j_initial.max():.6f} -> {res.j_final.max():.6f} "
             f"(rho_max {spec.rho_max}); verified on {dense.size} speeds: "
             f"{ver['max_instability_factor']:.6f}"]
    for d in summary["design"]:
        lines.append(f"  {d['parameter']}: {d['initial']:.6g} -> {d['final']:.6g} {d['unit']}")
    rows = [(d["parameter"], d["unit"], d["lower"], d["upper"], d["initial"], d["final"])
            for d in summary["design"]]
    tables = {"design": Table(("parameter", "unit", "lower", "upper", "initial", "final"), rows),
              "verification": Table(("speed_hz", "instability_factor_initial_dimless",
                                     "instability_factor_final_dimless",
                                     "error_estimate_dimless"),
                                    list(zip(dense, j_before, ver["instability_factor"],
                                             ver["error_estimate"], strict=True)))}
    figures = {"convergence": plot_convergence(res.history),
               "stability": plot_design_stability(dense, j_before, ver["instability_factor"],
                                                  spec.rho_max),
               "forces": plot_design_forces(dp.speeds_hz, rms_before, rms_after)}
    return RunOutput(summary, tables, figures, lines,
                     {"optimized.yaml": dump_problem(data, header)},
                     0 if res.success else 3)


def _force_rms_by_speed(model, speeds, before, after):
    from enginemount.response.forced import _response

    out = []
    for values in (before, after):
        rms = []
        for f in speeds:
            v = values.copy()
            v[model.parameters.index("speed_hz")] = f
            r = _response(model, model.system(v), v, f, "collocation", {}, 12)
            rms.append(r.forces.rms_total()[0])
        out.append(np.array(rms))
    return out


RUNNERS = {"multipliers": run_multipliers, "sweep": run_sweep, "chart": run_chart,
           "time_history": run_time_history, "response": run_response, "compare": run_compare,
           "optimize": run_optimize}


def run_problem(problem: Problem, progress: bool | None = None) -> RunOutput:
    """Run the analysis a problem asks for."""
    model = model_for(problem)
    return RUNNERS[problem.kind](problem, model, progress)


def check_problem(problem: Problem) -> list[str]:
    """Build the model and sample its mass matrix over a period at the analysis speeds,
    without running the analysis. Raises on the first problem found."""
    from enginemount.periodic.checks import check_mass

    model = model_for(problem)
    speeds = []
    spec = problem.analysis
    if problem.kind == "chart":
        base = {} if problem.sdof is not None or spec.speed_hz is None else \
            {"speed_hz": spec.speed_hz}
        check_axes(model, spec.x.parameter, spec.x.values(), spec.y.parameter, spec.y.values(),
                   base, problem.allow_nonphysical)
    if problem.kind == "time_history":
        n = len(model.dof_names)
        for key in ("q", "qdot"):
            vec = getattr(spec.initial, key)
            if vec is not None and len(vec) != n:
                raise ProblemError(f"analysis.initial.{key}",
                                   f"must have {n} entries ({', '.join(model.dof_names)}), "
                                   f"got {len(vec)}")
    if problem.kind == "optimize":
        for i, d in enumerate(spec.design):
            try:
                model.parameters.index(d.parameter)
            except ProblemError as exc:
                raise ProblemError(f"analysis.design[{i}].parameter",
                                   f"{d.parameter!r}: {exc.message}") from None
            for key in ("lower", "upper"):
                check_overrides(model, {d.parameter: getattr(d, key)},
                                f"analysis.design[{i}].{key}", problem.allow_nonphysical)
    if problem.kind == "sweep":
        for i, s in enumerate(spec.series):
            check_overrides(model, dict(s.set), f"analysis.series[{i}].set",
                            problem.allow_nonphysical)
    if problem.sdof is None:
        if problem.kind == "sweep":
            sp = spec.speeds()
            speeds = [sp.min(), sp.max()]
        elif problem.kind == "chart" and "speed_hz" in (spec.x.parameter, spec.y.parameter):
            ax = spec.x if spec.x.parameter == "speed_hz" else spec.y
            speeds = [min(ax.start, ax.stop), max(ax.start, ax.stop)]
        elif problem.kind in ("compare", "optimize"):
            sp = spec.speeds()
            speeds = [sp.min(), sp.max()]
        else:
            speeds = [spec.speed_hz]
    for f in speeds or [None]:
        system = model.system(model.values({} if f is None else {"speed_hz": f}))
        check_mass(system.evaluate(np.linspace(0, system.period, 64, endpoint=False)))
    return [f"ok: {problem.name} ({problem.kind}, formulation {problem.formulation}, "
            f"{len(model.parameters)} parameters, {len(model.dof_names)} DOF)"]
