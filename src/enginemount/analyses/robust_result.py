"""The result of ``kind: robustness`` (:class:`RobustnessResult`): the samples, their
outputs, and the statistics made from them on demand."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.analyses.base import AnalysisResult
from enginemount.problem.dump import parameter_unit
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
    units : tuple of (str, float)
        Per tolerance, the unit its parameter is reported in (the one typed at the
        parameter's key, else SI) and the factor from SI to it
        (:func:`~enginemount.problem.dump.parameter_unit`); empty: SI.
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
    units: tuple = ()

    def parameter_units(self) -> list[tuple[str, float]]:
        """Per tolerance, its parameter's reported unit and the factor from SI to it."""
        if self.units:
            return list(self.units)
        return [parameter_unit({}, t.parameter) for t in self.tolerances]

    def drawn_in_units(self) -> np.ndarray:
        """:attr:`drawn` in the reported units (N, t)."""
        c = np.array([f for _, f in self.parameter_units()], dtype=float)
        return self.drawn * c if len(c) else self.drawn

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
        """Per parameter, its tolerance in the unit typed at the parameter's key (else
        SI): the nominal value, the half-width and the range of the draws."""
        return [{"parameter": t.parameter, "unit": u, "nominal": c * t.nominal,
                 "distribution": t.distribution, "tolerance": c * t.half_width,
                 "low": c * t.bounds()[0], "high": c * t.bounds()[1], "input": t.input}
                for t, (u, c) in zip(self.tolerances, self.parameter_units(), strict=True)]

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
                        "tolerance, low, high": "the row's unit: the one typed at the "
                        "parameter's key, else SI"}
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
        hists = [(self._label(s), s.unit, v[ok]) for s, v in scalars(
            self.outputs, self.layout, per_speed=False) if s.output != "static_deflection"]
        # the static deflections as each load case's largest (any mount and axis), in
        # mm: one panel per load case rather than one per mount and axis
        hists += [(s.label, "mm", 1e3 * v[ok]) for s, v in ranked(self.outputs, self.layout)
                  if s.output == "largest_static_deflection"]
        if hists:
            out["robustness_histograms"] = plot_histograms(hists, self.title("spread"))
        if self.sobol:
            out["sobol_indices"] = plot_sobol(self.sobol, self.title("Sobol' indices"))
        return out

    def _label(self, s) -> str:
        """A scalar's label with its speed in the unit the user typed (``force_rms[1800
        rpm]``); the data files keep Hz (:attr:`Scalar.label`)."""
        if "speed_hz" not in s.where:
            return s.label
        return f"{s.output}[{self.speed_text(s.where['speed_hz'])}]"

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
