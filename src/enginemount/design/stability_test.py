"""The stability test of a design, independent of the NLP's discretisation: the outer
loop's (which speeds to add) and the verification's.

:class:`StabilityTest` ``(values) -> StabilityCheck``: the adaptive Floquet engine
(its own step count, at ``accuracy``) on the design grid four times denser
(:func:`~enginemount.design.verify.verification_speeds`), then, with ``refine``, the
sweep's refinement between those speeds (:func:`~enginemount.design.between.between_points`:
edges, and the parametric resonances a grid steps over) with "unstable" meaning
``j > rho_max``; the midpoint of every interval found between grid speeds joins the check
with its own ``j``. ``kind: optimize`` refines;
:func:`~enginemount.design.optimizer.optimize_mounts`'s default is the dense grid alone.
"""

from __future__ import annotations

import numpy as np

from enginemount.design.between import REFINE_BUDGET, between_points, floquet_at
from enginemount.design.problem import DesignProblem
from enginemount.design.verification import StabilityCheck
from enginemount.design.verify import instability_factors, verification_speeds

__all__ = ["StabilityTest", "REFINE_BUDGET"]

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

    def _refined(self, values) -> StabilityCheck:
        dense = self.dense
        res = floquet_at(self.model, [(values, f) for f in dense], self.accuracy)
        j = np.array([r.instability_factor for r in res])
        err = np.array([r.error_estimate for r in res])
        found = between_points(self.model, np.asarray(values, dtype=float)[None], dense,
                               [res], rho_max=self.problem.rho_max,
                               accuracy=self.accuracy, budget=self.budget).points[0]
        if not found:
            return StabilityCheck(dense, j, err)
        sp = np.r_[dense, [f for f, _, _ in found]]
        order = np.argsort(sp)
        return StabilityCheck(sp[order], np.r_[j, [x for _, x, _ in found]][order],
                              np.r_[err, [e for _, _, e in found]][order])
