"""Statistics of a Monte Carlo: the probability of an event with its confidence
interval, quantiles, histograms' bins, and first-order and total Sobol' indices.

- The confidence interval of a probability is Clopper and Pearson's exact binomial
  interval (:meth:`scipy.stats.binomtest`), that of ``k`` events in ``n`` independent
  draws. Scrambled Sobol' points are not independent; for an indicator (a sample is
  unstable or not, a discontinuous function) their variance is not guaranteed to be
  below that of independent draws, but it is of that order, and the binomial interval
  is the one an engineer can read (with no event in ``n`` draws its upper end is about
  ``3.7 / n`` at 95 %, two-sided). ``docs/robustness.md`` says so.
- Quantiles are the empirical ones of the samples (:func:`numpy.quantile`, its default
  linear interpolation) at :data:`QUANTILES`.
- Sobol' indices are SALib's (:func:`SALib.analyze.sobol.analyze`, Saltelli's and
  Jansen's estimators, bootstrap confidence intervals), on the design of
  :mod:`~enginemount.uncertainty.sampling`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["QUANTILES", "Probability", "probability", "quantiles", "SobolIndices",
           "sobol_indices", "salib_order"]

#: The quantile levels reported for every output.
QUANTILES = (0.01, 0.05, 0.5, 0.95, 0.99)


@dataclass(frozen=True)
class Probability:
    """``count`` events in ``samples`` draws: the estimate and its confidence interval."""

    count: int
    samples: int
    value: float
    low: float
    high: float
    confidence: float

    def as_dict(self) -> dict:
        return {"value": self.value, "confidence_interval": [self.low, self.high],
                "confidence": self.confidence, "count": self.count, "samples": self.samples}


def probability(events: np.ndarray, confidence: float = 0.95) -> Probability:
    """The fraction of True in ``events`` (a direct count) with its Clopper-Pearson
    interval (module docstring); NaN for no samples."""
    from scipy.stats import binomtest  # scipy where it is needed

    events = np.asarray(events, dtype=bool).ravel()
    n, k = int(events.size), int(events.sum())
    if n == 0:
        return Probability(0, 0, float("nan"), float("nan"), float("nan"), confidence)
    ci = binomtest(k, n).proportion_ci(confidence_level=confidence, method="exact")
    return Probability(k, n, k / n, float(ci.low), float(ci.high), confidence)


def quantiles(x: np.ndarray) -> dict:
    """``{mean, std, min, max, q01, q05, q50, q95, q99}`` of the finite values of ``x``
    (NaN where there is none), and how many there were (``samples``)."""
    x = np.asarray(x, dtype=float).ravel()
    x = x[np.isfinite(x)]
    names = [f"q{round(100 * q):02d}" for q in QUANTILES]
    if x.size == 0:
        return {k: float("nan") for k in ("mean", "std", "min", "max", *names)} | {
            "samples": 0}
    qs = np.quantile(x, QUANTILES)
    return {"mean": float(x.mean()), "std": float(x.std(ddof=1)) if x.size > 1 else 0.0,
            "min": float(x.min()), "max": float(x.max())} | {
        k: float(v) for k, v in zip(names, qs, strict=True)} | {"samples": int(x.size)}


@dataclass(frozen=True)
class SobolIndices:
    """First-order and total Sobol' indices of one output, per input.

    Attributes
    ----------
    output : str
    inputs : tuple of str
    first, first_conf, total, total_conf : ndarray, shape (D,)
        The indices and the half-widths of their bootstrap confidence intervals.
    base_samples : int
    """

    output: str
    inputs: tuple
    first: np.ndarray
    first_conf: np.ndarray
    total: np.ndarray
    total_conf: np.ndarray
    base_samples: int

    def rows(self) -> list[dict]:
        """One row per input, by decreasing total index."""
        order = np.argsort(-np.nan_to_num(self.total, nan=-np.inf), kind="stable")
        return [{"output": self.output, "input": self.inputs[i],
                 "first_order": float(self.first[i]),
                 "first_order_conf": float(self.first_conf[i]),
                 "total": float(self.total[i]), "total_conf": float(self.total_conf[i])}
                for i in order]


def salib_order(a: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """The outputs in SALib's order (``A_i, AB_1i .. AB_Di, B_i`` for each base sample
    ``i``) from those of the Monte Carlo's first rows ``a`` (N_s,) and of
    :func:`~enginemount.uncertainty.sampling.saltelli_rows` ``extra`` (N_s (D + 1),)."""
    n = len(a)
    return np.concatenate([np.asarray(a, float)[:, None],
                           np.asarray(extra, float).reshape(n, -1)], axis=1).ravel()


def sobol_indices(name: str, inputs, a: np.ndarray, extra: np.ndarray, seed: int,
                  confidence: float = 0.95) -> SobolIndices | None:
    """The Sobol' indices of output ``name`` (see :func:`salib_order`); None where the
    output has no spread or a sample of the design failed (NaN)."""
    from SALib.analyze import sobol  # SALib where it is needed

    y = salib_order(a, extra)
    if not np.all(np.isfinite(y)) or np.ptp(y) <= 1e-12 * max(np.abs(y).max(), 1e-300):
        return None
    problem = {"num_vars": len(inputs), "names": list(inputs),
               "bounds": [[0.0, 1.0]] * len(inputs)}
    # SALib seeds its bootstrap only for a seed that is not 0
    s = sobol.analyze(problem, y, calc_second_order=False, conf_level=confidence,
                      seed=seed + 1)
    return SobolIndices(name, tuple(inputs), np.asarray(s["S1"]), np.asarray(s["S1_conf"]),
                        np.asarray(s["ST"]), np.asarray(s["ST_conf"]), len(a))
