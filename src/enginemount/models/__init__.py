"""Formulations of the engine-mount equations of motion.

Each formulation turns a :class:`~enginemount.engine.Plant` (numeric template) into
an :class:`~enginemount.models.base.EngineModel` with the same named CasADi Functions,
so that every analysis works on any of them. Register new ones in :data:`FORMULATIONS`.
"""

from enginemount.models.base import EngineModel, build_model
from enginemount.models.consistent import ConsistentFormulation
from enginemount.models.paper import PaperFormulation

FORMULATIONS = {"consistent": ConsistentFormulation, "paper": PaperFormulation}

__all__ = ["EngineModel", "build_model", "FORMULATIONS", "PaperFormulation",
           "ConsistentFormulation", "model_for"]


def model_for(problem, formulation: str | None = None):
    """The model a validated :class:`~enginemount.problem.Problem` describes (in its own
    formulation, or in ``formulation``)."""
    from enginemount.models.sdof import SdofModel

    name = formulation or problem.formulation
    if problem.sdof is not None:
        return SdofModel.build(problem.sdof.delta, problem.sdof.eps, name)
    if name == "consistent":
        return build_model(problem.plant, ConsistentFormulation(problem.geometric_stiffness))
    return build_model(problem.plant, FORMULATIONS[name]())
