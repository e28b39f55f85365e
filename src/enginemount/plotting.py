"""Plots of analysis results. Each takes a result and an optional ``ax`` and returns
the figure; none calls ``show()``."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

__all__ = ["plot_multipliers", "plot_multipliers_compare", "plot_sweep", "plot_chart",
           "plot_time_history"]


def _axes(ax, figsize=(6, 4.5)):
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize, layout="constrained")
        return fig, ax
    return ax.figure, ax


def plot_multipliers(result, ax=None, title: str | None = None):
    """Multipliers in the complex plane with the unit circle."""
    fig, ax = _axes(ax, (5, 5))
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
    ax.set_xlabel("Re b")
    ax.set_ylabel("Im b")
    ax.set_title(title or f"Floquet multipliers, j = {result.instability_factor:.7f}")
    ax.legend(loc="lower left", fontsize=8)
    return fig


def plot_multipliers_compare(results: dict, ax=None, title: str | None = None):
    """Multipliers of several formulations on one unit circle."""
    fig, ax = _axes(ax, (5, 5))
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
    ax.set_xlabel("Re b")
    ax.set_ylabel("Im b")
    ax.set_title(title or "Floquet multipliers by formulation")
    ax.legend(loc="lower left", fontsize=8)
    return fig


def plot_sweep(result, ax=None, title: str | None = None):
    """Instability factor j against speed, one line per series."""
    fig, ax = _axes(ax, (7, 4))
    styles = ["-", "--", "-.", ":"]
    for s, label in enumerate(result.labels):
        ax.plot(result.speeds_hz, result.instability_factor[s], styles[s % 4], lw=1.2,
                label=label)
        if result.peaks[s] is not None:
            f, j = result.peaks[s]
            ax.plot([f], [j], "k.", ms=5)
            ax.annotate(f"{j:.4f} at {f:.4f} Hz", (f, j), textcoords="offset points",
                        xytext=(5, 3), fontsize=7)
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel("speed (Hz)")
    ax.set_ylabel("instability factor j = max |b|")
    ax.set_title(title or "Instability factor over speed")
    ax.legend(fontsize=8)
    return fig


def plot_chart(result, ax=None, title: str | None = None):
    """Unstable region (dark) in the plane of two parameters."""
    fig, ax = _axes(ax, (6, 4.8))
    cmap = ListedColormap(["white", "0.25"])
    ax.pcolormesh(result.x, result.y, result.unstable.astype(float), cmap=cmap, vmin=0, vmax=1,
                  shading="nearest", rasterized=True)
    ax.set_xlabel(f"{result.x_name} ({result.x_unit})")
    ax.set_ylabel(f"{result.y_name} ({result.y_unit})")
    ax.set_title(title or "Regions of instability (dark: max |b| > 1)")
    return fig


def plot_time_history(result, dof: int | None = None, ax=None, title: str | None = None):
    """One degree of freedom of a homogeneous response against time."""
    fig, ax = _axes(ax, (7, 4))
    k = result.q.shape[0] - 1 if dof is None else dof
    ax.plot(result.t, result.q[k], lw=0.8)
    ax.set_xlabel(f"t ({result.time_unit})")
    ax.set_ylabel(f"{result.dof_names[k]} ({result.dof_units[k]})")
    j = result.floquet.instability_factor
    ax.set_title(title or f"Homogeneous response, j = {j:.4f}")
    return fig
