"""The Campbell diagram of a sweep (``campbell.png``)."""

from __future__ import annotations

import numpy as np

from enginemount.report.figure import subplots

__all__ = ["plot_campbell"]


def plot_campbell(sweep, modes_hz=(), title: str | None = None, max_order: int = 12):
    """Campbell-style diagram of a sweep: the Floquet frequencies of every series against
    speed (unwrapped to the nearest rigid-body mode of that series), the engine-order
    lines ``f = k speed / 2`` where a mode meets a principal parametric resonance, the
    rigid-body modes, and the unstable intervals shaded; below, the growth rates
    ``ln|b| f`` (1/s).

    ``modes_hz``: the rigid-body modes (Hz), one sequence for every series, or one per
    series (in the order of ``sweep.labels``: series that change the mounts have their
    own modes)."""
    fig, (a1, a2) = subplots(2, 1, figsize=(7.5, 6.5), layout="constrained", sharex=True,
                                 height_ratios=(2, 1))
    f = sweep.speeds_hz
    per_series = (len(modes_hz) == len(sweep.labels)
                  and all(np.ndim(m) == 1 for m in modes_hz))
    modes_of = [tuple(modes_hz[s]) if per_series else tuple(modes_hz)
                for s in range(len(sweep.labels))]
    for s, label in enumerate(sweep.labels):
        nu, growth = sweep.floquet_frequencies(s, modes_of[s])
        a1.plot(np.repeat(f, nu.shape[1]), nu.ravel(), ".", ms=2, color=f"C{s}",
                label=f"Floquet frequencies ({label})")
        a2.plot(f, np.nanmax(growth, axis=1), "-", lw=1, color=f"C{s}", label=label)
        for lo, hi in sweep.intervals(s):
            for a in (a1, a2):
                a.axvspan(lo - 1e-9, hi + 1e-9, color=f"C{s}", alpha=0.15, lw=0)
    top = max(max((max(m, default=0.0) for m in modes_of), default=0.0) * 1.3, 1e-9)
    for k in range(1, max_order + 1):
        a1.plot(f, k * f / 2, color="0.8", lw=0.6, zorder=0)
    first = {}                   # each set of modes once, in its first series' colour
    for s, modes in enumerate(modes_of):
        first.setdefault(modes, s)
    for modes, s in first.items():
        for fm in modes:
            a1.axhline(fm, color="0.4" if len(first) == 1 else f"C{s}", ls="--", lw=0.7)
    a1.set_ylim(0, top)
    a1.set_ylabel("frequency (Hz)")
    a1.legend(fontsize=7, loc="upper left")
    a2.axhline(0, color="0.5", lw=0.8)
    a2.set_ylabel("largest growth rate (1/s)")
    a2.set_xlabel("speed (Hz)")
    a1.set_title(title or "Campbell diagram: Floquet frequencies (dots), modes (dashed), "
                          "orders k f / 2 (grey)", fontsize=10)
    return fig
