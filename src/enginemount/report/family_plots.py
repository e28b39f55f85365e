"""Plots of the sweeps and charts of a user's family
(:mod:`enginemount.stability.family`): each takes a result and an optional ``ax`` and
returns the figure (no pyplot)."""

from __future__ import annotations

import numpy as np

from enginemount.report.margins import plot_stable_chart
from enginemount.report.plotting import figure_axes, plot_chart

__all__ = ["plot_family_sweep", "plot_family_chart"]

#: A sweep whose j all lie within this of 1 draws ``j - 1``.
WEAK = 1e-3
#: |j - 1| below this is round-off (a weak sweep draws it as 0).
ROUND_OFF = 1e-12
#: A chart whose largest j exceeds this is coloured on a log scale.
LOG_FROM = 10.0
#: A sweep whose j all lie within this of 1 (and are stable) is drawn as its margin.
FLAT = 1e-6


def plot_family_sweep(result, ax=None, title: str | None = None):
    """j over the swept parameter, the refined unstable intervals shaded. A sweep stable
    everywhere with every j within :data:`FLAT` of 1 (undamped) would show only
    round-off: its figure draws ``1 - j`` (the margin, on a log scale where it is above
    round-off) and says so."""
    fig, ax = figure_axes(ax, (7, 4))
    x, j = result.values, np.asarray(result.instability_factor, dtype=float)
    flat = not result.intervals and not result.unstable.any() and np.all(np.abs(j - 1) <= FLAT)
    if flat:
        margin = 1.0 - j
        if np.all(margin <= 1e-12):
            ax.plot(x, np.zeros_like(x), "-", lw=1.2, color="C0")
            ax.set_ylim(-1.0, 1.0)
            ax.set_ylabel("margin 1 - j (dimensionless)")
            text = "stable at every value: j = 1 within round-off (undamped)"
        else:
            ax.semilogy(x, np.maximum(margin, 1e-16), "-", lw=1.2, color="C0")
            ax.set_ylabel("margin 1 - j (dimensionless, log)")
            text = f"stable at every value: j within {FLAT:g} of 1, margin drawn"
        ax.text(0.5, 0.9, text, transform=ax.transAxes, ha="center", va="top", fontsize=9,
                bbox={"facecolor": "white", "edgecolor": "0.6"})
    else:
        # growth and decay within 1e-3 of 1: j - 1 itself, not 1.000001 on every tick
        weak = float(np.abs(j - 1).max()) <= WEAK and all(
            pk - 1 <= WEAK for *_, pk in result.intervals)
        shift = 1.0 if weak else 0.0
        shown = np.where(np.abs(j - 1) <= ROUND_OFF, 1.0, j) - shift if weak else j
        ax.plot(x, shown, "-", lw=1.2, color="C0", label="j at the grid values"
                + (f" (|j - 1| <= {ROUND_OFF:g} drawn as 0)" if weak else ""))
        for i, (lo, hi, peak) in enumerate(result.intervals):
            ax.axvspan(lo, hi, color="C3", alpha=0.18, lw=0,
                       label="unstable (refined)" if i == 0 else None)
            # the interval's peak j, whose location inside it is not kept: a bar across
            # the interval at that height, and a marker at its centre so that a tongue
            # narrower than a pixel is still seen
            ax.hlines(peak - shift, lo, hi, color="C3", lw=1.0)
            ax.plot([0.5 * (lo + hi)], [peak - shift], "v", color="C3", ms=5,
                    label="peak j of each interval (drawn across it)" if i == 0 else None)
        ax.axhline(0.0 if weak else 1.0, color="0.6", lw=0.8)
        ax.set_ylabel("j - 1 (dimensionless)" if weak else
                      "instability factor j = max |b| (dimensionless)")
        ax.yaxis.get_major_formatter().set_useOffset(False)
        ax.legend(fontsize=8)
    ax.set_xlabel(result.parameter)
    fixed = ", ".join(f"{k} = {v:g}" for k, v in result.fixed.items())
    ax.set_title(title or f"Instability factor over {result.parameter}"
                 + (f" ({fixed})" if fixed else ""))
    return fig


def plot_family_chart(result, ax=None, title: str | None = None):
    """:func:`~enginemount.report.plotting.plot_chart` (j on a colour scale, or in words
    where it takes one value) with the refined edges of every row marked: points of the
    transition curves."""
    if not result.unstable.any() and not result.edges():
        return plot_stable_chart(result, result.x_name, result.y_name, ax, title)
    fig = plot_chart(result, ax=ax, title=title or "Instability factor (j = 1: stable), "
                                                   "refined edges marked")
    ax = ax if ax is not None else fig.axes[0]
    hi = float(np.nanmax(result.instability_factor))
    meshes = [c for c in ax.collections if hasattr(c, "colorbar") and c.colorbar is not None]
    if meshes and hi > LOG_FROM:
        # j from 1 to a hundred and more (Mathieu's a < 0): a log scale shows the tongues
        from matplotlib.colors import LogNorm

        meshes[0].set_norm(LogNorm(vmin=1.0, vmax=hi))
    edges = result.edges()
    if edges:
        ex, ey = np.array(edges).T
        ax.plot(ex, ey, "k.", ms=2.5, label="refined edges")
        ax.legend(fontsize=8, loc="upper left")
    return fig
