"""Coefficients of several systems at their own times, in one buffer
(:func:`sample_many`)."""

from __future__ import annotations

import numpy as np

__all__ = ["sample_many", "sample_at"]


def sample_many(systems, times) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients of several systems at their own times, in one buffer.

    Parameters
    ----------
    systems : sequence of PeriodicSystem
    times : sequence of array_like
        ``times[g]``, s, for system ``g``.

    Returns
    -------
    flat : ndarray, shape (m, 3 n^2 + n)
        Rows ``[M, D, K, F]`` flattened (row-major), the samples of system 0 first.
    which : ndarray of int, shape (m,)
        The system of each row.

    Systems that share one CasADi coefficient Function are sampled together
    (:meth:`~enginemount.periodic.sampling.CoefficientSampler.sample_rows`), with the same
    arithmetic per sample as :meth:`PeriodicSystem.evaluate`; others one by one.
    """
    systems = list(systems)
    times = [np.atleast_1d(np.asarray(t, dtype=float)) for t in times]
    which = np.repeat(np.arange(len(systems)), [t.size for t in times])
    t = np.concatenate(times) if times else np.zeros(0)
    return sample_at(systems, t, which), which


def sample_at(systems, t: np.ndarray, which: np.ndarray) -> np.ndarray:
    """:func:`sample_many` with the times flat: row ``i`` at ``t[i]`` for the system
    ``which[i]`` (the rows of each system consecutive, in the order of ``systems``)."""
    first = systems[0] if systems else None
    if first is not None and all(s.backend == "casadi" and s.coefficients is first.coefficients
                                 for s in systems):
        sampler = first.sampler
        missing = [s for s in systems if getattr(s, "_constants", None) is None]
        if missing:
            rows = sampler.constants_many(np.array([s.parameter_values for s in missing]))
            for s, row in zip(missing, rows, strict=True):
                s._constants = row
        return sampler.sample_rows(t, which, np.array([s.parameter_values for s in systems]),
                                   np.array([s._constants for s in systems]))
    parts = []
    for g, s in enumerate(systems):
        tg = t[which == g]
        c = s.evaluate(tg)
        parts.append(c.flat if c.flat is not None else np.concatenate(
            [c.M.reshape(tg.size, -1), c.D.reshape(tg.size, -1), c.K.reshape(tg.size, -1),
             c.F.reshape(tg.size, -1)], axis=1))
    n = first.n if first is not None else 0
    return np.concatenate(parts) if parts else np.zeros((0, 3 * n * n + n))
