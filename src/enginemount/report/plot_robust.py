"""Plots of ``robustness`` and ``sensitivity`` results: the probability of instability
over speed with j's spread, histograms of the outputs, the Sobol' indices and the
tornado of elasticities. Each returns a figure (no pyplot)."""

from __future__ import annotations

import numpy as np

from enginemount.report.figure import speed_axes_in, subplots

__all__ = ["plot_speed_probability", "plot_histograms", "plot_sobol", "plot_tornado"]


def plot_speed_probability(rows: list[dict], title: str, speed_unit: str | None = None):
    """Upper: the probability that each speed is unstable, with its confidence band;
    lower: the 5 %, 50 % and 95 % quantiles and the largest j per speed."""
    f = np.array([r["speed_hz"] for r in rows])
    p = np.array([r["probability_unstable"] for r in rows])
    lo, hi = np.array([r["confidence_interval"] for r in rows]).T
    fig, (a, b) = subplots(2, 1, figsize=(7, 6), layout="constrained", sharex=True)
    a.fill_between(f, 100 * lo, 100 * hi, color="C3", alpha=0.2, lw=0,
                   label="confidence interval")
    a.plot(f, 100 * p, "o-", color="C3", ms=3, lw=1.2, label="estimate")
    a.set_ylabel("probability unstable (%)")
    a.set_ylim(bottom=0)
    a.legend(fontsize=8)
    a.set_title(title)
    b.fill_between(f, [r["j_q05"] for r in rows], [r["j_q95"] for r in rows], color="C0",
                   alpha=0.25, lw=0, label="5 % to 95 %")
    b.plot(f, [r["j_q50"] for r in rows], "-", color="C0", lw=1.2, label="median")
    b.plot(f, [r["j_max"] for r in rows], ":", color="C1", lw=1.0, label="largest")
    b.axhline(1.0, color="0.5", lw=0.8)
    b.ticklabel_format(axis="y", useOffset=False)
    b.set_xlabel("speed (Hz)")
    b.set_ylabel("instability factor j (dimensionless)")
    b.legend(fontsize=8)
    speed_axes_in(fig, speed_unit)
    return fig


def plot_histograms(items: list[tuple[str, str, np.ndarray]], title: str, bins: int = 30):
    """One histogram per ``(label, unit, values)``; an output without spread (all its
    values within 1e-9 of each other, relatively) says so instead of a bar of one value."""
    n = len(items)
    cols = min(3, n)
    rows = int(np.ceil(n / cols))
    fig, axes = subplots(rows, cols, figsize=(3.6 * cols, 2.7 * rows), layout="constrained",
                         squeeze=False)
    for ax, (label, unit, v) in zip(axes.ravel(), items, strict=False):
        v = np.asarray(v, dtype=float)
        v = v[np.isfinite(v)]
        u = {"1": "dimensionless"}.get(unit, unit)
        ax.set_title(label, fontsize=8)
        if v.size == 0 or np.ptp(v) <= 1e-9 * max(np.abs(v).max(), 1e-300):
            ax.text(0.5, 0.5, "no spread" if v.size else "no sample", ha="center",
                    va="center", transform=ax.transAxes)
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        ax.hist(v, bins=bins, color="C0", alpha=0.8)
        ax.ticklabel_format(axis="x", useOffset=False)
        ax.set_xlabel(f"({u})", fontsize=8)
        ax.set_ylabel("samples", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.suptitle(title, fontsize=10)
    return fig


def plot_sobol(indices, title: str, top: int = 12):
    """First-order and total Sobol' indices of each ranked output (one panel per output,
    at most 6), the ``top`` inputs by total index, with their confidence intervals."""
    shown = list(indices)[:4]
    bars = min(top, len(shown[0].inputs))
    fig, axes = subplots(len(shown), 1, figsize=(7, 1.0 + (0.5 + 0.32 * bars) * len(shown)),
                         layout="constrained", squeeze=False)
    for ax, s in zip(axes.ravel(), shown, strict=True):
        rows = s.rows()[:top][::-1]
        y = np.arange(len(rows))
        ax.barh(y + 0.2, [r["total"] for r in rows], 0.4, xerr=[r["total_conf"] for r in rows],
                color="C0", label="total")
        ax.barh(y - 0.2, [r["first_order"] for r in rows], 0.4,
                xerr=[r["first_order_conf"] for r in rows], color="C1", label="first order")
        ax.set_yticks(y, [r["input"] for r in rows], fontsize=7)
        ax.set_xlabel("Sobol' index (dimensionless)", fontsize=8)
        ax.set_title(s.output, fontsize=8)
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle(title, fontsize=10)
    return fig


def plot_tornado(panels: list[tuple[str, list[dict]]], title: str, top: int = 8):
    """Elasticities ``(p / y) dy/dp`` of several outputs, one panel each (``(label,
    rows)``), the ``top`` largest in magnitude as horizontal bars (a tornado): a 1 %
    change of the parameter moves the output by that many per cent."""
    n = max(len(panels), 1)
    cols = min(3, n)
    nrows = int(np.ceil(n / cols))
    fig, axes = subplots(nrows, cols, figsize=(4.2 * cols, 0.6 + 0.3 * top * nrows),
                         layout="constrained", squeeze=False)
    for ax, (label, rows) in zip(axes.ravel(), panels, strict=False):
        rows = [r for r in rows if r.get("elasticity") is not None
                and np.isfinite(r["elasticity"]) and r["elasticity"] != 0]
        rows = sorted(rows, key=lambda r: abs(r["elasticity"]), reverse=True)[:top][::-1]
        ax.set_title(label, fontsize=8)
        if not rows:
            ax.text(0.5, 0.5, "no elasticity defined", ha="center", va="center",
                    transform=ax.transAxes)
            ax.set_xticks([])
            ax.set_yticks([])
            continue
        e = np.array([r["elasticity"] for r in rows])
        y = np.arange(len(rows))
        ax.barh(y, e, color=np.where(e >= 0, "C0", "C3"))
        ax.set_yticks(y, [r["parameter"] for r in rows], fontsize=6)
        ax.axvline(0, color="0.4", lw=0.8)
        ax.set_xlabel("elasticity (p / y) dy/dp (dimensionless)", fontsize=7)
        ax.tick_params(axis="x", labelsize=7)
    for ax in axes.ravel()[len(panels):]:
        ax.set_visible(False)
    fig.suptitle(title, fontsize=10)
    return fig
