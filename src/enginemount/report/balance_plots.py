"""Plots of ``kind: balance``: the free forces and moments by order (bars per axis) and,
over a speed grid, the largest orders against speed. Each returns its figure."""

from __future__ import annotations

import numpy as np

from enginemount.report.figure import subplots

__all__ = ["plot_balance", "plot_balance_by_speed", "top_orders"]


def plot_balance(orders, force, moment, title: str | None = None):
    """Bars of the free force (N) and the free moment about the centre of mass (N m) per
    order, one bar per axis. ``force``, ``moment``: amplitudes (k, 3)."""
    fig, axes = subplots(2, 1, figsize=(9, 6), layout="constrained", sharex=True)
    x = np.arange(len(orders))
    width = 0.27
    for ax, data, what in ((axes[0], force, "free force (N)"),
                           (axes[1], moment, "free moment about the centre of mass (N m)")):
        for a in range(3):
            ax.bar(x + (a - 1) * width, np.asarray(data)[:, a], width, label="xyz"[a],
                   color=f"C{a}")
        ax.set_ylabel(what)
        top = float(np.max(data))
        ax.set_ylim(0, 1.08 * top if top > 0 else 1.0)
        if top > 0:
            ax.legend(fontsize=8, ncols=3)
        else:
            ax.text(0.5, 0.5, "0 at every order (within round-off)", ha="center",
                    transform=ax.transAxes)
    axes[1].set_xticks(x, [f"{o:g}" for o in orders], fontsize=8)
    axes[1].set_xlabel("engine order")
    fig.suptitle(title or "Free forces and moments")
    return fig


def top_orders(amplitude, count: int = 4) -> list[int]:
    """Indices of the ``count`` orders with the largest amplitude over speeds and axes
    (``amplitude``: (s, k, 3)), strongest first; orders that are 0 everywhere left out."""
    peak = np.asarray(amplitude).max(axis=(0, 2))
    return [int(k) for k in np.argsort(-peak, kind="stable")[:count] if peak[k] > 0]


def _db(x: np.ndarray) -> np.ndarray:
    """``20 log10(x / 1)``; NaN (not drawn) where ``x`` is 0."""
    with np.errstate(divide="ignore"):
        return np.where(x > 0, 20 * np.log10(np.where(x > 0, x, 1.0)), np.nan)


def plot_balance_by_speed(speeds_hz, orders, force, moment, title: str | None = None,
                          db: bool = False):
    """The norm over x, y, z of the free force (N) and of the free moment about the
    centre of mass (N m) of the largest orders, against speed; with ``db`` in dB re 1 N
    and re 1 N m (``20 log10``; a zero amplitude is not drawn)."""
    fig, axes = subplots(2, 1, figsize=(8, 6), layout="constrained", sharex=True)
    labels = (("free force (dB re 1 N)", "free moment about the centre of mass (dB re 1 N m)")
              if db else ("free force (N)", "free moment about the centre of mass (N m)"))
    for ax, data, what in zip(axes, (force, moment), labels, strict=True):
        norm = np.linalg.norm(np.asarray(data), axis=2)          # (s, k)
        shown = top_orders(data)
        for k in shown:
            ax.plot(speeds_hz, _db(norm[:, k]) if db else norm[:, k], marker="o", ms=3,
                    label=f"order {orders[k]:g}")
        if not shown:
            ax.text(0.5, 0.5, "0 at every order (within round-off)", ha="center",
                    transform=ax.transAxes)
        if not db:
            ax.set_ylim(bottom=0)
        ax.set_ylabel(what)
        if shown:
            ax.legend(fontsize=8)
    axes[1].set_xlabel("speed (Hz)")
    fig.suptitle(title or "Free forces and moments by speed")
    return fig
