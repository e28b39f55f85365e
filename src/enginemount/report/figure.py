"""Matplotlib as matplotlib documents it for scripts without a GUI: the
:class:`~matplotlib.figure.Figure` class and the Agg canvas, without pyplot.

A figure made this way is not registered with pyplot's figure manager: nothing to close,
no GUI backend, and it is freed with its last reference. :func:`subplots` is
``pyplot.subplots`` without pyplot; saving one as PNG uses the Agg canvas. (Until
2026-12 this module replaced two private matplotlib functions during the import, to save
the property tables of the artists' docstrings; that start-up target was withdrawn, and
nothing of matplotlib is patched.)
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg", force=False)

import matplotlib.backends.backend_agg  # noqa: E402,F401  (the PNG canvas)
from matplotlib.figure import Figure  # noqa: E402

from enginemount.report.tables import SPEED_FACTORS  # noqa: E402

__all__ = ["Figure", "subplots", "speed_axes_in"]


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, layout=None, **kwargs):
    """A :class:`Figure` and its axes, as ``matplotlib.pyplot.subplots(nrows, ncols,
    figsize=..., layout=..., **kwargs)`` returns them, but not registered with pyplot."""
    fig = Figure(figsize=figsize, layout=layout)
    return fig, fig.subplots(nrows, ncols, **kwargs)




def speed_axes_in(fig, unit: str | None) -> None:
    """Draw every axis labelled ``speed (Hz)`` of ``fig`` in ``unit`` (the unit the user
    typed the speeds in: rpm, rad/s) where it is one of :data:`SPEED_FACTORS`: round
    ticks in that unit and the label ``speed (rpm)``; the data stay in Hz."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, MaxNLocator

    factor = SPEED_FACTORS.get(unit or "Hz")
    if factor is None or factor == 1.0:
        return
    for ax in fig.axes:
        if ax.get_xlabel() != "speed (Hz)":
            continue
        lo, hi = ax.get_xlim()
        ticks = MaxNLocator(nbins=8).tick_values(lo * factor, hi * factor) / factor
        ax.xaxis.set_major_locator(FixedLocator(ticks[(ticks >= lo) & (ticks <= hi)]))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x * factor:g}"))
        ax.set_xlabel(f"speed ({unit})")
