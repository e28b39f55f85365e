"""The result of ``kind: robustness`` (:class:`RobustnessResult`): the samples, their
outputs, and the statistics made from them on demand."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import AnalysisResult
from enginemount.problem.units import unit_of_parameter
from enginemount.report.tables import Table
from enginemount.uncertainty.scalars import Layout, ranked, scalars
from enginemount.uncertainty.statistics import Probability, probability, quantiles

__all__ = ["RobustnessResult", "unstable_of", "SOBOL_LIBRARY"]

#: How the Sobol' indices were made (the summary names it).
SOBOL_LIBRARY = ("SALib (SALib.analyze.sobol: Saltelli 2010 first-order and Jansen 1999 "
                 "total-order estimators, bootstrap confidence intervals)")


def unstable_of(j: np.ndarray, error: np.ndarray) -> np.ndarray:
    """Which points are unstable: ``j > 1 + max(error estimate, 1e-10)``, the test of
    :attr:`FloquetResult.stable <enginemount.monodromy.result.FloquetResult>` (NaN:
    False)."""
    with np.errstate(invalid="ignore"):
        return np.asarray(j > 1 + np.maximum(np.nan_to_num(error, nan=0.0), 1e-10))


def _unit(name: str) -> str:
    u = unit_of_parameter(name)
    return "1" if u is None else u[0].replace(" ", "")


@dataclass(frozen=True)
class RobustnessResult(AnalysisResult):
    """Result of ``kind: robustness``.

    Attributes
    ----------
    layout : Layout
        The speeds, modes, load cases and response speeds of the arrays.
    tolerances : tuple of Tolerance
    inputs : tuple of str
        The independent inputs (the Sobol' indices' factors).
    drawn : ndarray, shape (N, t)
        Each sample's value of each tolerance's parameter (SI).
    outputs : dict of ndarray
        The samples' outputs (:func:`~enginemount.uncertainty.outputs.compute_samples`).
    nominal : dict of ndarray
        The same of the nominal design (one row).
    sobol : tuple of SobolIndices
    samples, seed, sobol_samples : int
    confidence : float
    """

    layout: Layout
    tolerances: tuple
    inputs: tuple
    drawn: np.ndarray
    outputs: dict
    nominal: dict
    sobol: tuple
    samples: int
    seed: int
    sobol_samples: int
    confidence: float

    # --- the statistics -------------------------------------------------------------

    @property
    def analysed(self) -> np.ndarray:
        """The samples whose outputs were all computed (N,)."""
        return ~np.asarray(self.outputs["failed"], dtype=bool)

    def unstable(self) -> np.ndarray | None:
        """(N, s) bool: unstable points, or None without the instability factor."""
        if "j" not in self.outputs:
            return None
        return unstable_of(self.outputs["j"], self.outputs["error"])

    def probability_unstable(self) -> Probability | None:
        """That some speed is unstable, among the analysed samples (a direct count)."""
        u = self.unstable()
        return None if u is None else probability(u[self.analysed].any(axis=1),
                                                  self.confidence)

    def speed_rows(self) -> list[dict]:
        """Per speed: the probability of instability with its interval, j's quantiles."""
        u = self.unstable()
        if u is None:
            return []
        ok = self.analysed
        out = []
        for i, f in enumerate(self.layout.speeds_hz):
            p = probability(u[ok, i], self.confidence)
            q = quantiles(self.outputs["j"][ok, i])
            out.append({"speed_hz": f, "probability_unstable": p.value,
                        "confidence_interval": [p.low, p.high], "j_q05": q["q05"],
                        "j_q50": q["q50"], "j_q95": q["q95"], "j_max": q["max"]})
        return out

    def unstable_speeds(self) -> list[float]:
        """Speeds (Hz) unstable in at least one analysed sample."""
        u = self.unstable()
        if u is None:
            return []
        hit = u[self.analysed].any(axis=0)
        return [float(f) for f, h in zip(self.layout.speeds_hz, hit, strict=True) if h]

    def quantile_rows(self) -> list[dict]:
        ok = self.analysed
        nominal = {s.label: v[0] for s, v in scalars(self.nominal, self.layout)}
        return [{"output": s.output, **s.where, "unit": s.unit,
                 "nominal": float(nominal[s.label])} | quantiles(v[ok])
                for s, v in scalars(self.outputs, self.layout)]

    def tolerance_rows(self) -> list[dict]:
        return [{"parameter": t.parameter, "unit": _unit(t.parameter), "nominal": t.nominal,
                 "distribution": t.distribution, "tolerance": t.half_width,
                 "low": t.bounds()[0], "high": t.bounds()[1], "input": t.input}
                for t in self.tolerances]

    # --- the result's faces ---------------------------------------------------------

    def summary(self) -> dict:
        p = self.probability_unstable()
        out = self.head | {
            "samples": self.samples, "seed": self.seed, "sobol_samples": self.sobol_samples,
            "sampling": "scrambled Sobol' points (scipy.stats.qmc.Sobol), seeded",
            "inputs": list(self.inputs), "tolerances": self.tolerance_rows(),
            "failed_samples": int((~self.analysed).sum()),
            "outputs": sorted({s.output for s, _ in scalars(self.outputs, self.layout)})}
        if p is not None:
            out["probability_unstable"] = p.as_dict() | {
                "interval": "Clopper-Pearson (exact binomial)"}
            out["unstable_in_some_sample_hz"] = self.unstable_speeds()
            out["speeds"] = self.speed_rows()
        out["quantiles"] = self.quantile_rows()
        if self.sobol:
            out["sobol_indices"] = [r for s in self.sobol for r in s.rows()]
            out["sobol_library"] = SOBOL_LIBRARY
        out["units"] = {"speed_hz": "Hz", "nominal, mean, std, min, max, q*": "the row's unit",
                        "tolerance, low, high": "the parameter's unit (SI)"}
        return out

    def tables(self) -> dict[str, Table]:
        from enginemount.analyses.robust_tables import robustness_tables

        return robustness_tables(self)

    def figures(self) -> dict:
        from enginemount.report.plot_robust import (  # matplotlib on demand
            plot_histograms,
            plot_sobol,
            plot_speed_probability,
        )

        ok = self.analysed
        out = {}
        if "j" in self.outputs:
            out["robustness_speeds"] = plot_speed_probability(
                self.speed_rows(), self.title("probability of instability"),
                self.head.get("speed_unit"))
        hists = [(s.label, s.unit, v[ok]) for s, v in scalars(self.outputs, self.layout,
                                                               per_speed=False)
                 if s.output != "static_deflection"]
        # the static deflections as each load case's largest (any mount and axis), in
        # mm: one panel per load case rather than one per mount and axis
        hists += [(s.label, "mm", 1e3 * v[ok]) for s, v in ranked(self.outputs, self.layout)
                  if s.output == "largest_static_deflection"]
        if hists:
            out["robustness_histograms"] = plot_histograms(hists, self.title("spread"))
        if self.sobol:
            out["sobol_indices"] = plot_sobol(self.sobol, self.title("Sobol' indices"))
        return out

    def lines(self) -> list[str]:
        from enginemount.analyses.robust_tables import robustness_lines

        return robustness_lines(self)

    def result_warnings(self) -> list[str]:
        out = []
        failed = int((~self.analysed).sum())
        if failed:
            first = next(m for m in self.outputs["message"] if m)
            out.append(f"{failed} of {self.samples} samples could not be analysed and are "
                       f"left out of the statistics (the first: {first}); narrow the "
                       f"tolerances that reach such designs")
        if "converged" in self.outputs:
            bad = int((~self.outputs["converged"][self.analysed]).sum())
            if bad:
                out.append(f"{bad} Floquet points did not reach the accuracy "
                           f"{self.head.get('accuracy_requested', '')}; their j carries its error "
                           f"estimate: raise analysis.accuracy or check the samples")
        return out
