"""The stability test of a design, independent of the NLP's discretisation: the outer
loop's (which speeds to add) and the verification's.

:class:`StabilityTest` ``(values) -> StabilityCheck``: the adaptive Floquet engine
(its own step count, at ``accuracy``) on the design grid four times denser
(:func:`~enginemount.design.verify.verification_speeds`), then, with ``refine``, the
sweep's refinement between those speeds (:mod:`enginemount.stability.refine`: edges, and
the parametric resonances a grid steps over) with "unstable" meaning ``j > rho_max``;
the midpoint of every interval found between grid speeds joins the check with its own
``j``. ``kind: optimize`` refines; :func:`~enginemount.design.optimizer.optimize_mounts`'s
default is the dense grid alone.
"""

from __future__ import annotations

import numpy as np

from enginemount.design.problem import DesignProblem
from enginemount.design.verification import StabilityCheck
from enginemount.design.verify import instability_factors, verification_speeds
from enginemount.models.averaged import mean_matrices, natural_frequencies
from enginemount.monodromy.driver import floquet_many
from enginemount.stability.refine import refine_intervals

__all__ = ["StabilityTest", "REFINE_BUDGET"]

#: Floquet points the refinement between the dense speeds may spend per check.
REFINE_BUDGET = 200


class StabilityTest:
    """The stability test of parameter values (module docstring).

    Parameters
    ----------
    model : EngineModel
    problem : DesignProblem
        Its speeds (the dense grid) and ``rho_max`` (the refinement's threshold).
    accuracy : float
        Of the adaptive Floquet engine.
    refine : bool
        Refine between the dense speeds (``kind: optimize``), or not.
    budget : int
        Floquet points of the refinement per check.
    """

    def __init__(self, model, problem: DesignProblem, accuracy: float = 1e-9,
                 refine: bool = True, budget: int = REFINE_BUDGET):
        self.model, self.problem, self.accuracy = model, problem, accuracy
        self.refine, self.budget = bool(refine), int(budget)
        self.dense = verification_speeds(problem)

    def __call__(self, values) -> StabilityCheck:
        if not self.refine:
            j, err = instability_factors(self.model, values, self.dense, self.accuracy)
            return StabilityCheck(self.dense, j, err)
        return self._refined(values)

    def _at(self, values, speeds) -> list:
        """The Floquet results of ``values`` at ``speeds``."""
        pv = self.model.parameters
        systems = [self.model.system(pv.at(values, "speed_hz", f)) for f in speeds]
        return floquet_many(systems, self.accuracy, keep_monodromy=False)

    def _refined(self, values) -> StabilityCheck:
        dense = self.dense
        res = self._at(values, dense)
        j = np.array([r.instability_factor for r in res])
        err = np.array([r.error_estimate for r in res])
        if dense.size < 2:
            return StabilityCheck(dense, j, err)
        v0 = self.model.parameters.at(values, "speed_hz", float(dense[0]))
        M, K = mean_matrices(self.model, v0)
        modes = [float(f) for f in natural_frequencies(M, K) if f > 0]
        refined = refine_intervals(lambda speeds: self._at(values, speeds), dense,
                                   [r.multipliers for r in res], err, modes,
                                   threshold=self.problem.rho_max, budget=self.budget,
                                   min_growth=0.0)
        extra = [0.5 * (lo + hi) for lo, hi, _ in refined.intervals
                 if not np.any((dense >= lo) & (dense <= hi))]
        if not extra:
            return StabilityCheck(dense, j, err)
        more = self._at(values, extra)
        sp = np.r_[dense, extra]
        order = np.argsort(sp)
        return StabilityCheck(sp[order],
                              np.r_[j, [m.instability_factor for m in more]][order],
                              np.r_[err, [m.error_estimate for m in more]][order])
