"""Formulations of the engine-mount equations of motion.

Each formulation turns a :class:`~enginemount.engine.Plant` (numeric template) into
an :class:`~enginemount.models.base.EngineModel` with the same named CasADi Functions,
so that every analysis works on any of them. Register new ones in :data:`FORMULATIONS`.
"""

from .base import EngineModel, build_model
from .consistent import ConsistentFormulation
from .paper import PaperFormulation

FORMULATIONS = {"consistent": ConsistentFormulation, "paper": PaperFormulation}

__all__ = ["EngineModel", "build_model", "FORMULATIONS", "PaperFormulation", "ConsistentFormulation",
           "model_for"]


def model_for(problem):
    """The model a validated :class:`~enginemount.problem.Problem` describes."""
    from .sdof import SdofModel

    if problem.sdof is not None:
        return SdofModel.build(problem.sdof.delta, problem.sdof.eps, problem.formulation)
    return build_model(problem.plant, FORMULATIONS[problem.formulation]())
