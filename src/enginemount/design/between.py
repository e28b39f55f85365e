"""Instability between the speeds of a design's grid, found by the sweep's tongue-exact
refinement: the one computation of the nominal verification's stability test
(:class:`~enginemount.design.stability_test.StabilityTest`) and of a robust
optimisation's check of realisations (:mod:`enginemount.uncertainty.violations`).

Each parameter vector's grid results start one
:class:`~enginemount.stability.refine.SeriesRefinement` with ``rho_max`` as its threshold
and ``min_growth`` 0, its branches from the vector's own rigid-body modes (mean mass and
stiffness at the lowest speed), at most ``budget`` extra points each. Unlike a sweep it
uses neither the averaged system's predicted frequencies nor Krein signatures: each
multiplier takes the branch nearest it. Every series advances together, one batched
Floquet call a round (:func:`~enginemount.stability.refine.refine_all`). The midpoint of
each interval found that holds no grid speed is then computed with its own ``j`` and
error estimate, and joins the check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.models.averaged import mean_matrices, natural_frequencies
from enginemount.monodromy.driver import floquet_many
from enginemount.monodromy.integrators import DEFAULT_METHOD
from enginemount.stability.refine import RefineOptions, SeriesRefinement, refine_all

__all__ = ["between_points", "floquet_at", "Between", "REFINE_BUDGET"]

#: Floquet points the refinement between the grid speeds may spend per parameter vector.
REFINE_BUDGET = 200


@dataclass(frozen=True)
class Between:
    """What the refinement found.

    Attributes
    ----------
    points : list of list of (speed_hz, j, error)
        For each parameter vector, the midpoints of the intervals found between its grid
        speeds (empty where none, or where its grid results were None).
    spent : tuple of int
        Extra Floquet points each vector's refinement cost (its midpoints not counted).
    skipped : tuple of int
        Collision candidates each left unchecked when its budget ran out.
    """

    points: list
    spent: tuple
    skipped: tuple


def _series(model, v, speeds: np.ndarray, part, options: RefineOptions) -> SeriesRefinement:
    v0 = model.parameters.at(v, "speed_hz", float(speeds[0]))
    M, K = mean_matrices(model, v0)
    modes = [float(f) for f in natural_frequencies(M, K) if f > 0]
    return SeriesRefinement(speeds, [r.multipliers for r in part],
                            np.array([r.error_estimate for r in part]), modes,
                            options=options)


def between_points(model, values, speeds, parts, *, rho_max: float, accuracy: float,
                   method: str = DEFAULT_METHOD, budget: int = REFINE_BUDGET) -> Between:
    """The refinement between the grid ``speeds`` (Hz, ascending; fewer than two:
    nothing is refined) of each parameter vector of ``values`` (m, n_p), from its grid
    results ``parts[i]`` (None: skipped), with ``j > rho_max`` as unstable, the Floquet
    engine at ``accuracy`` with ``method``."""
    speeds = np.asarray(speeds, dtype=float)
    m = len(values)
    out: list[list[tuple]] = [[] for _ in range(m)]
    spent, skipped = [0] * m, [0] * m
    if speeds.size < 2:
        return Between(out, tuple(spent), tuple(skipped))
    options = RefineOptions(threshold=rho_max, budget=int(budget), min_growth=0.0)
    index = [i for i, part in enumerate(parts) if part is not None]
    series = [_series(model, values[i], speeds, parts[i], options) for i in index]

    def at(points):
        return floquet_at(model, points, accuracy, method)

    asks = []
    refined = refine_all(series, lambda a: at([(values[index[s]], f) for s, f in a]))
    for i, r in zip(index, refined, strict=True):
        spent[i], skipped[i] = r.points, r.skipped
        asks += [(i, 0.5 * (lo + hi)) for lo, hi, _ in r.intervals
                 if not np.any((speeds >= lo) & (speeds <= hi))]
    for (i, f), res in zip(asks, at([(values[i], f) for i, f in asks]), strict=True):
        out[i].append((f, res.instability_factor, res.error_estimate))
    return Between(out, tuple(spent), tuple(skipped))


def floquet_at(model, points, accuracy: float, method: str = DEFAULT_METHOD) -> list:
    """Floquet results of ``[(values, speed_hz), ...]``, one batch."""
    if not points:
        return []
    pv = model.parameters
    return floquet_many([model.system(pv.at(v, "speed_hz", f)) for v, f in points],
                        accuracy, method=method, keep_monodromy=False)
