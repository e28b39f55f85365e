"""Summary fields and tables of a forced response, shared by the ``response``,
``compare`` and ``optimize`` kinds."""

from __future__ import annotations

import numpy as np

from enginemount.models.gas import has_gas, mean_gas_torque
from enginemount.report.tables import Table

__all__ = ["response_options", "axes_names", "response_fields", "force_table", "orders_table",
           "orders_by_speed_table", "response_table", "gas_fields", "gas_lines"]


def gas_fields(model) -> dict:
    """``{"mean_gas_torque_Nm": T}`` (the mean indicated torque on the crank at the
    model's parameter values) when the engine has gas forces, else ``{}``."""
    plant = model.parameters.describe(model.values())
    if not has_gas(plant):
        return {}
    return {"mean_gas_torque_Nm": mean_gas_torque(plant)}


def gas_lines(fields: dict) -> list[str]:
    """The printed line of :func:`gas_fields`' torque, if any."""
    if "mean_gas_torque_Nm" not in fields:
        return []
    return [f"  mean gas (indicated) torque on the crank {fields['mean_gas_torque_Nm']:.6g} N m "
            f"(the frame receives its reaction about e1)"]


def response_options(spec) -> dict:
    """Solver options of a response spec, as keyword arguments."""
    if spec.method == "collocation":
        return {"intervals": spec.intervals, "degree": spec.degree, "scheme": spec.scheme,
                "samples": spec.samples}
    if spec.method == "harmonic_balance":
        return {"harmonics": spec.harmonics, "samples": spec.samples}
    return {"steps": spec.steps, "samples": spec.samples}


def axes_names(prefix: str, unit: str) -> list[str]:
    """``prefix_x_unit``, ``prefix_y_unit``, ``prefix_z_unit``."""
    return [f"{prefix}_{a}_{unit}" for a in "xyz"]


def response_fields(r) -> dict:
    """JSON fields of one ResponseResult (units in the keys). The RMS and peaks are of
    the dynamic part (orders > 0); the static part (order 0, the mean over the period)
    is ``*_mean_*`` beside them (``docs/forced-response.md``, "Static and dynamic
    apart")."""
    f = r.forces
    fo, mo = f.total_orders
    rf, rm = f.rms_total()
    pf, pm = f.peak_total()
    mf, mm = f.mean_total()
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
        "mount_force_mean_N": f.mean,
        "orders": f.order_values[:f.mount_orders.shape[-1]],
        "mount_force_orders_N": f.mount_orders,
        "mount_force_order_phases_deg": f.mount_order_phases,
        "total_force_rms_N": rf,
        "total_moment_rms_N_m": rm,
        "total_force_peak_N": pf,
        "total_moment_peak_N_m": pm,
        "total_force_mean_N": mf,
        "total_moment_mean_N_m": mm,
        "total_force_orders_N": fo,
        "total_moment_orders_N_m": mo,
        "static_equilibrium_q": r.static_q,
        "static_mount_deflection_m": r.static_deflection,
    }


def force_table(r) -> Table:
    """Transmitted force of each mount and the totals over one period."""
    f = r.forces
    nm = f.mount_force.shape[0]
    cols = ["t_s"] + [c for m in range(nm) for c in axes_names(f"mount{m + 1}", "N")]
    cols += axes_names("total_force", "N") + axes_names("total_moment", "N_m")
    data = np.column_stack([f.t, f.mount_force.reshape(nm * 3, -1).T, f.total_force.T,
                            f.total_moment.T])
    return Table(tuple(cols), data.tolist())


def orders_by_speed_table(speeds, varying, constant=None) -> Table:
    """Amplitude and phase of each mount's force by engine order at every speed, for the
    time-varying model and (when given) the constant one: one row per speed, model and
    order (long format). Without ``constant`` (a swept response) there is no ``model``
    column: one row per speed and order."""
    nm = varying[0].forces.mount_force.shape[0]
    with_model = constant is not None
    cols = ["speed_hz"] + (["model"] if with_model else []) + ["order"]
    for m in range(nm):
        cols += axes_names(f"mount{m + 1}", "N") + axes_names(f"mount{m + 1}_phase", "deg")
    rows = []
    for label, series in (("time_varying", varying), ("constant", constant)):
        if series is None:
            continue
        for f, r in zip(speeds, series, strict=True):
            amp, ph = r.forces.mount_orders, r.forces.mount_order_phases
            for k, order in enumerate(r.forces.order_values[:amp.shape[-1]]):
                row = [float(f)] + ([label] if with_model else []) + [float(order)]
                for m in range(nm):
                    row += [*amp[m, :, k], *ph[m, :, k]]
                rows.append(tuple(row))
    return Table(tuple(cols), rows)


def orders_table(r) -> Table:
    """Amplitudes and phases of the transmitted forces by engine order: the force along
    an axis is ``amplitude * cos(order * gamma + phase)``."""
    f = r.forces
    nm = f.mount_force.shape[0]
    mo = f.mount_orders
    fo, mm = f.total_orders
    cols = ["order"] + [c for m in range(nm) for c in axes_names(f"mount{m + 1}", "N")]
    cols += axes_names("total_force", "N") + axes_names("total_moment", "N_m")
    cols += [c for m in range(nm) for c in axes_names(f"mount{m + 1}_phase", "deg")]
    ph = f.mount_order_phases
    data = np.column_stack([f.order_values[:fo.shape[1]], mo.reshape(nm * 3, -1).T, fo.T, mm.T,
                            ph.reshape(nm * 3, -1).T])
    return Table(tuple(cols), data.tolist())


def response_table(r, model) -> Table:
    """The periodic response q(t), q'(t) over one period (``model`` gives ``dof_names``
    and ``dof_units``)."""
    resp = r.response
    cols = ["t_s"] + [f"{n}_{u}" for n, u in zip(model.dof_names, model.dof_units, strict=True)]
    cols += [f"{n}dot_{u}_per_s" for n, u in zip(model.dof_names, model.dof_units, strict=True)]
    return Table(tuple(cols), np.column_stack([resp.t, resp.q.T, resp.qdot.T]).tolist())
