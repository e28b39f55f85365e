"""Plots of the results of a :class:`~enginemount.periodic.system.PeriodicSystem`'s
analyses: a response or simulation against time. Each takes a result and an optional
``ax`` and returns the figure; none calls ``show()``."""

from __future__ import annotations

import numpy as np

from enginemount.report.figure import subplots

__all__ = ["plot_states", "MAX_LINES"]

#: Entries drawn by default (the first ones); pass ``which`` for others.
MAX_LINES = 6


def plot_states(result, which=None, ax=None, title: str | None = None):
    """``q`` of a periodic response or simulation against time, and ``q'`` in a second
    panel (for a first-order system ``x`` and ``x'``).

    Parameters
    ----------
    result : PeriodicResponse or SimulationResult
        With ``t`` (s), ``q`` and ``qdot`` (n, m).
    which : sequence of int, optional
        Entries drawn; default the first :data:`MAX_LINES`.
    ax : matplotlib Axes, optional
        Draw ``q`` only, into this axes.
    """
    n = result.q.shape[0]
    which = list(range(min(n, MAX_LINES))) if which is None else \
        [int(i) for i in np.atleast_1d(which)]
    for i in which:
        if not 0 <= i < n:
            raise ValueError(f"`which` must hold indices from 0 to {n - 1}, got {i}")
    first = getattr(result, "order", 2) == 1
    name, rate = ("x", "x'") if first else ("q", "q'")
    if ax is None:
        fig, axes = subplots(2, 1, figsize=(7, 5), layout="constrained", sharex=True)
        pairs = ((axes[0], result.q, name), (axes[1], result.qdot, rate))
    else:
        fig, axes = ax.figure, [ax]
        pairs = ((ax, result.q, name),)
    for a, values, label in pairs:
        for i in which:
            a.plot(result.t, values[i], lw=1.0, label=f"{label}[{i}]")
        a.set_ylabel(f"{label} (units of the system)")
        a.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    axes[0].set_title(title or type(result).__name__)
    return fig
