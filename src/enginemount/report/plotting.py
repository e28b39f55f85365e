"""Plots of analysis results. Each takes a result and an optional ``ax`` and returns
the figure; none calls ``show()``."""

from __future__ import annotations

import numpy as np

from enginemount.report.figure import subplots
from enginemount.report.margins import plot_stable_chart, say_on_plane

__all__ = ["plot_multipliers", "plot_multipliers_compare", "plot_sweep", "plot_chart",
           "plot_time_history", "plot_forces", "plot_orders", "plot_compare_speed",
           "plot_convergence", "plot_design_stability", "plot_design_forces", "plot_mode_energy",
           "plot_static", "plot_orders_by_speed", "dominant_orders", "parameter_label"]


def figure_axes(ax, figsize=(6, 4.5)):
    """``(figure, axes)``: a new figure of ``figsize`` (inches) when ``ax`` is None, else
    ``ax`` and its figure."""
    if ax is None:
        fig, ax = subplots(figsize=figsize, layout="constrained")
        return fig, ax
    return ax.figure, ax


def plot_multipliers(result, ax=None, title: str | None = None):
    """Multipliers in the complex plane with the unit circle."""
    fig, ax = figure_axes(ax, (5, 5))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), color="0.6", lw=1, label="unit circle")
    b = result.multipliers
    out = np.abs(b) > 1 + result.tolerance
    ax.plot(b[~out].real, b[~out].imag, "o", color="C0", label="|b| <= 1")
    if out.any():
        ax.plot(b[out].real, b[out].imag, "s", color="C3", label="|b| > 1 (unstable)")
    ax.set_aspect("equal")
    lim = max(1.15, float(np.abs(b).max()) * 1.1)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.axhline(0, color="0.85", lw=0.8)
    ax.axvline(0, color="0.85", lw=0.8)
    ax.set_xlabel("Re b (dimensionless)")
    ax.set_ylabel("Im b (dimensionless)")
    ax.set_title(title or f"Floquet multipliers, j = {result.instability_factor:.7f}")
    ax.legend(loc="lower left", fontsize=8)
    return fig


def plot_multipliers_compare(results: dict, ax=None, title: str | None = None):
    """Multipliers of several formulations on one unit circle."""
    fig, ax = figure_axes(ax, (5, 5))
    th = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(th), np.sin(th), color="0.6", lw=1)
    markers = ["o", "x", "+", "s"]
    lim = 1.15
    for k, (name, r) in enumerate(results.items()):
        b = r.multipliers
        ax.plot(b.real, b.imag, markers[k % 4], ms=7, mfc="none",
                label=f"{name}: j = {r.instability_factor:.5f}")
        lim = max(lim, float(np.abs(b).max()) * 1.1)
    ax.set_aspect("equal")
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("Re b (dimensionless)")
    ax.set_ylabel("Im b (dimensionless)")
    ax.set_title(title or "Floquet multipliers by formulation")
    ax.legend(loc="lower left", fontsize=8)
    return fig


def plot_sweep(result, ax=None, title: str | None = None):
    """Instability factor j against speed, one line per series."""
    fig, ax = figure_axes(ax, (7, 4))
    styles = ["-", "--", "-.", ":"]
    for s, label in enumerate(result.labels):
        ax.plot(result.speeds_hz, result.instability_factor[s], styles[s % 4], lw=1.2,
                label=label)
        if result.peaks[s] is not None:
            f, j = result.peaks[s]
            ax.plot([f], [j], "k.", ms=5)
            ax.annotate(f"{j:.4f} at {f:.4f} Hz", (f, j), textcoords="offset points",
                        xytext=(5, 3), fontsize=7)
    refined = getattr(result, "refined", None)
    if refined is not None:
        for s_, r in enumerate(refined):
            for i, (lo, hi, _) in enumerate(r.intervals):
                ax.axvspan(lo, hi, color=f"C{s_}", alpha=0.18, lw=0,
                           label=f"{result.labels[s_]}: unstable (refined)" if i == 0 else None)
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("speed (Hz)")
    ax.set_ylabel("instability factor j = max |b| (dimensionless)")
    ax.set_title(title or "Instability factor over speed (shaded: refined unstable "
                          "intervals)")
    ax.legend(fontsize=8)
    return fig


def parameter_label(name: str, unit: str) -> str:
    """A person's axis label for a parameter path: ``engine.crankshaft.inertia.zz`` ->
    ``crankshaft inertia zz (kg m^2)``, ``speed_hz`` -> ``speed (Hz)``, ``delta`` ->
    ``delta (dimensionless)``."""
    words = {"speed_hz": "speed", "delta": "delta", "eps": "eps"}
    if unit is None:                  # a family's parameter: its name, its unit the user's
        return name
    if name in words:
        text = words[name]
    else:
        parts = [p for p in name.replace("[", " ").replace("]", "").split(".")
                 if p not in ("engine", "symmetric")]
        text = " ".join(parts).replace("_", " ")
    u = {"1": "dimensionless", "": "dimensionless"}.get(unit, unit.replace("*", " "))
    return f"{text} ({u})"


def plot_chart(result, ax=None, title: str | None = None):
    """Instability factor j over the plane of two parameters, on a colour scale (j <= 1
    in one colour), the unstable region outlined; a chart stable at every point draws its
    margin 1 - j instead (:func:`~enginemount.report.margins.plot_stable_chart`)."""
    x_label = parameter_label(result.x_name, result.x_unit)
    y_label = parameter_label(result.y_name, result.y_unit)
    if not result.unstable.any():
        return plot_stable_chart(result, x_label, y_label, ax, title)
    fig, ax = figure_axes(ax, (6.6, 4.8))
    j = np.clip(np.asarray(result.instability_factor, dtype=float), 1.0, None)
    hi = float(np.nanmax(j))
    if hi - 1.0 <= 1e-6 * hi:
        # one value over the unstable plane: a colour bar would show only round-off
        say_on_plane(ax, result, f"j = {hi:.6g} at every unstable point")
    else:
        mesh = ax.pcolormesh(result.x, result.y, j, cmap="magma_r", vmin=1.0, vmax=hi,
                             shading="nearest", rasterized=True)
        if not result.unstable.all():
            ax.contour(result.x, result.y, result.unstable.astype(float), levels=[0.5],
                       colors="C0", linewidths=0.8)
        bar = fig.colorbar(mesh, ax=ax, label="instability factor j = max |b| "
                                               "(dimensionless)")
        bar.formatter.set_useOffset(False)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.set_title(title or "Instability factor (j = 1: stable)")
    return fig


def plot_time_history(result, dofs=None, ax=None, title: str | None = None):
    """Chosen degrees of freedom of a homogeneous response against time, one panel per
    unit (m, rad); ``dofs`` are indices (default: the last one)."""
    dofs = [result.q.shape[0] - 1] if dofs is None else list(np.atleast_1d(dofs))
    units = list(dict.fromkeys(result.dof_units[k] for k in dofs))
    if ax is None:
        fig, axes = subplots(len(units), 1, figsize=(7, 2.2 + 1.8 * len(units)),
                                 layout="constrained", sharex=True, squeeze=False)
        axes = axes[:, 0]
    else:
        fig, axes = ax.figure, [ax] * len(units)
    for a, unit in zip(axes, units, strict=True):
        for k in dofs:
            if result.dof_units[k] == unit:
                a.plot(result.t, result.q[k], lw=0.8, label=result.dof_names[k])
        a.set_ylabel(f"displacement ({unit})")
        a.legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel(f"time ({result.time_unit})")
    j = result.floquet.instability_factor
    axes[0].set_title(title or f"Homogeneous response, j = {j:.4f}")
    return fig


AXES = ("x", "y", "z")


def plot_forces(results: dict, title: str | None = None):
    """Force of each mount on the ground (x, y, z) and the total, over one period: one
    small panel per mount, for one or more labelled
    :class:`~enginemount.response.forced.ResponseResult`; the legend outside the panels."""
    first = next(iter(results.values())).forces
    nm = first.mount_force.shape[0]
    cols = min(nm + 1, 3)
    rows = -(-(nm + 1) // cols)
    fig, axes = subplots(rows, cols, figsize=(3.6 * cols, 2.6 * rows + 0.8),
                             layout="constrained", sharex=True, squeeze=False)
    styles = ["-", "--", ":", "-."]
    panels = axes.ravel()
    for k, (label, r) in enumerate(results.items()):
        f = r.forces
        for m in range(nm + 1):
            data = f.mount_force[m] if m < nm else f.total_force
            for a in range(3):
                panels[m].plot(f.t, data[a], styles[k % 4], color=f"C{a}", lw=1,
                               label=f"{AXES[a]} ({label})" if m == 0 else None)
    for m in range(nm + 1):
        panels[m].set_title(f"mount {m + 1}" if m < nm else "total on ground", fontsize=9)
        panels[m].set_ylabel("force (N)")
    for p in panels[nm + 1:]:
        p.set_visible(False)
    for p in axes[-1]:
        p.set_xlabel("time (s)")
    fig.legend(loc="outside lower center", ncol=6, fontsize=8)
    fig.suptitle(title or "Transmitted forces over one period")
    return fig


def plot_orders(results: dict, title: str | None = None):
    """Amplitudes of the total force and moment by engine order."""
    fig, (a1, a2) = subplots(1, 2, figsize=(9, 3.8), layout="constrained")
    step = 1.0 / next(iter(results.values())).forces.revolutions
    width = 0.8 * step / max(len(results), 1)
    for k, (label, r) in enumerate(results.items()):
        fo, mo = r.forces.total_orders
        orders = r.forces.order_values[:fo.shape[1]]
        a1.bar(orders + k * width, np.linalg.norm(fo, axis=0), width, label=label)
        a2.bar(orders + k * width, np.linalg.norm(mo, axis=0), width, label=label)
    a1.set_xlabel("engine order (per revolution)")
    a2.set_xlabel("engine order (per revolution)")
    a1.set_ylabel("|total force| amplitude (N)")
    a2.set_ylabel("|total moment| amplitude (N m)")
    a1.set_yscale("symlog", linthresh=1e-3)
    a2.set_yscale("symlog", linthresh=1e-3)
    a1.legend(fontsize=8)
    fig.suptitle(title or "Transmitted force and moment by engine order")
    return fig


def plot_compare_speed(result, title: str | None = None):
    """Relative difference (time-varying vs constant model) against speed."""
    fig, ax = subplots(figsize=(7, 4), layout="constrained")
    for m in range(result.mount_difference.shape[1]):
        ax.plot(result.speeds_hz, result.mount_difference[:, m], "-", lw=1,
                label=f"mount {m + 1} force")
    ax.plot(result.speeds_hz, result.total_force_difference, "k-", lw=1.8, label="total force")
    ax.plot(result.speeds_hz, result.total_moment_difference, "k--", lw=1.8,
            label="total moment")
    ax.set_xlabel("speed (Hz)")
    ax.set_ylabel("relative RMS difference, orders > 0 (dimensionless)")
    ax.set_yscale("log")
    ax.set_title(title or "Time-varying against constant model")
    ax.legend(fontsize=7)
    return fig


def plot_convergence(history, title: str | None = None, unit: str = "", solves=()):
    """Objective against Ipopt iteration; with several ``solves`` (``(label, length)``
    parts of ``history``: multi-start starts, outer-loop rounds) one line each, counted
    from its own first iteration."""
    fig, ax = subplots(figsize=(6, 4), layout="constrained")
    if len(solves) > 1:
        at = 0
        for label, n in solves:
            ax.semilogy(np.arange(n), history[at:at + n], "o-", ms=3, label=label)
            at += n
        ax.legend(fontsize=7)
    else:
        ax.semilogy(np.arange(len(history)), history, "o-", ms=3)
    ax.set_xlabel("Ipopt iteration (of each solve)" if len(solves) > 1 else "Ipopt iteration")
    ax.set_ylabel(f"objective ({unit})" if unit else "objective")
    ax.set_title(title or "Convergence")
    return fig


def plot_design_stability(speeds, j_before, j_after, rho_max, title: str | None = None):
    """Instability factor over the verification grid, before and after optimisation."""
    fig, ax = subplots(figsize=(7, 4), layout="constrained")
    ax.plot(speeds, j_before, "o-", ms=3, label="initial design")
    ax.plot(speeds, j_after, "s-", ms=3, label="optimised design")
    ax.axhline(rho_max, color="C3", ls="--", lw=1, label=f"rho_max = {rho_max}")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("speed (Hz)")
    ax.set_ylabel("max |multiplier| (dimensionless)")
    ax.set_title(title or "Stability on the verification grid (4x denser)")
    ax.legend(fontsize=8)
    return fig


def plot_design_forces(speeds, rms_before, rms_after, title: str | None = None):
    """Total transmitted force RMS per axis, before and after optimisation."""
    fig, ax = subplots(figsize=(7, 4), layout="constrained")
    for a in range(3):
        ax.plot(speeds, rms_before[:, a], "o--", color=f"C{a}", ms=3,
                label=f"{AXES[a]} initial")
        ax.plot(speeds, rms_after[:, a], "s-", color=f"C{a}", ms=3, label=f"{AXES[a]} optimised")
    ax.set_xlabel("speed (Hz)")
    ax.set_ylabel("total force RMS, orders > 0 (N)")
    ax.set_title(title or "Transmitted force before and after")
    ax.legend(fontsize=7, ncol=2)
    return fig


def plot_mode_energy(modes, title: str | None = None):
    """Kinetic-energy fraction of each DOF in each rigid-body mode, stacked bars."""
    fig, ax = figure_axes(None, (7, 4.5))
    energy = np.clip(modes.energy, 0.0, None)
    x = np.arange(len(modes.frequency_hz))
    bottom = np.zeros(len(x))
    for k, name in enumerate(modes.dof_names):
        ax.bar(x, energy[:, k], bottom=bottom, label=name, color=f"C{k}")
        bottom += energy[:, k]
    ax.set_xticks(x, [f"{i + 1}\n{f:.3g} Hz" for i, f in enumerate(modes.frequency_hz)])
    ax.set_xlabel("mode and frequency")
    ax.set_ylabel("kinetic-energy fraction (dimensionless)")
    ax.set_ylim(0, 1.05)
    ax.legend(ncol=6, fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.22))
    ax.set_title(title or "Rigid-body modes: kinetic energy by DOF")
    return fig


def plot_static(equilibria, title: str | None = None):
    """Deflection of each mount along x, y, z for each load case, mm."""
    n_cases = len(equilibria)
    fig, axes = subplots(1, 3, figsize=(10, 3.8), layout="constrained", sharey=True)
    n_mounts = equilibria[0].deflection.shape[0]
    width = 0.8 / max(n_cases, 1)
    x = np.arange(n_mounts)
    for a, ax in enumerate(axes):
        for c, e in enumerate(equilibria):
            ax.bar(x + (c - (n_cases - 1) / 2) * width, 1e3 * e.deflection[:, a], width,
                   label=e.case.name, color=f"C{c}")
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_xticks(x, [f"mount {m + 1}" for m in x], fontsize=8)
        ax.set_title(f"{'xyz'[a]} deflection")
    axes[0].set_ylabel("deflection (mm)")
    axes[-1].legend(fontsize=8)
    fig.suptitle(title or "Static mount deflection")
    return fig


def _mount_order_amplitude(series) -> np.ndarray:
    """Force amplitude (norm over x, y, z) of each mount by order: (speeds, mounts, orders)."""
    return np.array([np.linalg.norm(r.forces.mount_orders, axis=1) for r in series])


def dominant_orders(series, count: int = 4, share: float = 1e-2) -> list[float]:
    """The engine orders (> 0) whose largest mount-force amplitude over all speeds and
    mounts is at least ``share`` of the largest of any order: at most ``count`` of them,
    the strongest, in ascending order."""
    amp = _mount_order_amplitude(series).max(axis=(0, 1))
    values = series[0].forces.order_values[:amp.size]
    keep = [k for k in np.argsort(-amp, kind="stable") if values[k] > 0]
    top = amp[keep[0]] if keep else 0.0
    keep = [k for k in keep[:count] if top > 0 and amp[k] >= share * top]
    return sorted(float(values[k]) for k in keep)


def plot_orders_by_speed(speeds, varying, constant=None, orders=None,
                         title: str | None = None, db: bool = False):
    """Force amplitude of each mount (norm over x, y, z) at the dominant engine orders
    (:func:`dominant_orders` of ``varying``, or ``orders``) against speed: one panel per
    mount, one colour per order; solid the time-varying model (or the one model of a
    swept response), dashed the constant one.

    ``varying`` and ``constant`` are sequences of ResponseResult, one per speed. With
    ``db`` the amplitudes are in dB re 1 N, ``20 log10(|f| / 1 N)`` (a zero amplitude
    is not drawn).
    """
    nm = varying[0].forces.mount_force.shape[0]
    orders = dominant_orders(varying) if orders is None else list(orders)
    cols = min(nm, 2)
    rows = -(-nm // cols)
    fig, axes = subplots(rows, cols, figsize=(4.6 * cols, 2.8 * rows + 0.8),
                             layout="constrained", sharex=True, squeeze=False)
    panels = axes.ravel()
    for label, series, style in (("time-varying", varying, "-"),
                                 ("constant", constant, "--")):
        if series is None:
            continue
        suffix = f" ({label})" if constant is not None else ""
        values = series[0].forces.order_values
        amp = _mount_order_amplitude(series)            # (speeds, mounts, orders)
        for i, order in enumerate(orders):
            k = int(np.argmin(np.abs(values - order)))
            if abs(values[k] - order) > 1e-9 or k >= amp.shape[-1]:
                continue
            for m in range(nm):
                y = amp[:, m, k]
                if db:
                    with np.errstate(divide="ignore"):
                        y = np.where(y > 0, 20 * np.log10(np.where(y > 0, y, 1.0)), np.nan)
                panels[m].plot(speeds, y, style, color=f"C{i}", lw=1.1,
                               label=f"order {order:g}{suffix}" if m == 0 else None)
    for m in range(nm):
        panels[m].set_title(f"mount {m + 1}", fontsize=9)
        panels[m].set_ylabel("force amplitude (dB re 1 N)" if db
                             else "force amplitude |f| (N)")
    for p in panels[nm:]:
        p.set_visible(False)
    for p in axes[-1]:
        p.set_xlabel("speed (Hz)")
    fig.legend(loc="outside lower center", ncol=4, fontsize=8)
    fig.suptitle(title or "Transmitted force by engine order over speed")
    return fig
