"""The instability of realisations between the speeds of their grid, found as the nominal
design's verification finds it (:class:`~enginemount.design.stability_test.StabilityTest`).

Each realisation's grid results start one :class:`~enginemount.stability.refine.SeriesRefinement`
(threshold ``rho_max``, its branches from the realisation's own rigid-body modes at the
lowest speed, at most :data:`~enginemount.design.stability_test.REFINE_BUDGET` points);
every series of a block advances together, one batched Floquet call a round
(:func:`~enginemount.stability.refine.refine_all`). The midpoint of each interval found
that holds no grid speed is then computed with its own ``j`` and error estimate
(:func:`between_points`), as the verification adds it to its check.
"""

from __future__ import annotations

import numpy as np

from enginemount.design.stability_test import REFINE_BUDGET
from enginemount.models.averaged import mean_matrices, natural_frequencies
from enginemount.monodromy.driver import floquet_many
from enginemount.stability.refine import RefineOptions, SeriesRefinement, refine_all

__all__ = ["between_points"]


def _series(model, v, speeds: np.ndarray, part, options: RefineOptions) -> SeriesRefinement:
    v0 = model.parameters.at(v, "speed_hz", float(speeds[0]))
    M, K = mean_matrices(model, v0)
    modes = [float(f) for f in natural_frequencies(M, K) if f > 0]
    return SeriesRefinement(speeds, [r.multipliers for r in part],
                            np.array([r.error_estimate for r in part]), modes,
                            options=options)


def between_points(model, values, speeds, parts, task) -> list[list[tuple]]:
    """For each realisation of ``values`` (m, n_p), the points between its grid speeds
    where the refinement found ``j > rho_max``: ``[(speed_hz, j, error), ...]`` (empty
    where none, or where its grid results ``parts[i]`` are None).

    Parameters
    ----------
    model : EngineModel
    values : ndarray, shape (m, n_p)
    speeds : sequence of float
        The grid, Hz, ascending (two or more; fewer: nothing is refined).
    parts : list
        Each realisation's Floquet results at ``speeds``, or None.
    task : ViolationTask
        ``problem.rho_max``, ``accuracy`` and ``method``.
    """
    speeds = np.asarray(speeds, dtype=float)
    out: list[list[tuple]] = [[] for _ in values]
    if speeds.size < 2:
        return out
    options = RefineOptions(threshold=task.problem.rho_max, budget=REFINE_BUDGET,
                            min_growth=0.0)
    index = [i for i, part in enumerate(parts) if part is not None]
    series = [_series(model, values[i], speeds, parts[i], options) for i in index]

    def evaluate(asks):
        return _at(model, [(values[index[s]], f) for s, f in asks], task)

    asks = []
    for i, refined in zip(index, refine_all(series, evaluate), strict=True):
        asks += [(i, 0.5 * (lo + hi)) for lo, hi, _ in refined.intervals
                 if not np.any((speeds >= lo) & (speeds <= hi))]
    for (i, f), r in zip(asks, _at(model, [(values[i], f) for i, f in asks], task),
                         strict=True):
        out[i].append((f, r.instability_factor, r.error_estimate))
    return out


def _at(model, points, task) -> list:
    """Floquet results of ``[(values, speed_hz), ...]``, one batch."""
    if not points:
        return []
    pv = model.parameters
    return floquet_many([model.system(pv.at(v, "speed_hz", f)) for v, f in points],
                        task.accuracy, method=task.method, keep_monodromy=False)
