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

__all__ = ["Figure", "subplots"]


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, layout=None, **kwargs):
    """A :class:`Figure` and its axes, as ``matplotlib.pyplot.subplots(nrows, ncols,
    figsize=..., layout=..., **kwargs)`` returns them, but not registered with pyplot."""
    fig = Figure(figsize=figsize, layout=layout)
    return fig, fig.subplots(nrows, ncols, **kwargs)
