"""A chart stable at every point, drawn for a person: its margin ``1 - j`` on a colour
scale where the margin varies (a damped system), else the words (an undamped one, ``j = 1``
within round-off, or one value everywhere). Never a colour bar over one value or an
offset axis of round-off."""

from __future__ import annotations

import numpy as np

from enginemount.report.figure import subplots

#: Margins that differ by no more than this over the plane are one value.
FLAT = 1e-6


def say_on_plane(ax, result, text: str) -> None:
    """The chart's plane in one light grey with ``text`` boxed at its centre: a value the
    whole plane shares, said in words instead of a colour bar over it."""
    ax.pcolormesh(result.x, result.y, np.zeros(np.shape(result.instability_factor)),
                  cmap="Greys", vmin=0, vmax=4, shading="nearest", rasterized=True)
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=10,
            bbox={"facecolor": "white", "edgecolor": "0.6"})


def plot_stable_chart(result, x_label: str, y_label: str, ax=None, title: str | None = None):
    """The figure of a chart (``result.x``, ``result.y``, ``result.instability_factor``)
    with no unstable point, its axes labelled ``x_label`` and ``y_label``."""
    if ax is None:
        fig, ax = subplots(figsize=(6.6, 4.8), layout="constrained")
    else:
        fig = ax.figure
    margin = 1.0 - np.asarray(result.instability_factor, dtype=float)
    lo, hi = float(np.nanmin(margin)), float(np.nanmax(margin))
    if hi - lo <= FLAT:
        say_on_plane(ax, result, "stable at every point: j = 1 within round-off (undamped)"
                     if hi <= FLAT else
                     f"stable at every point: margin 1 - j = {hi:.6g} everywhere")
    else:
        mesh = ax.pcolormesh(result.x, result.y, margin, cmap="viridis", vmin=max(lo, 0.0),
                             vmax=hi, shading="nearest", rasterized=True)
        bar = fig.colorbar(mesh, ax=ax, label="stability margin 1 - j (dimensionless)")
        bar.formatter.set_useOffset(False)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.set_title(title or "Stable at every point: the margin 1 - j")
    return fig
