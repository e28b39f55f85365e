"""Formulations of the engine-mount equations of motion.

Each formulation turns a :class:`~enginemount.engine.Plant` (numeric template) into
an :class:`~enginemount.models.base.EngineModel` with the same named CasADi Functions,
so that every analysis works on any of them. Register new ones in :data:`FORMULATIONS`.
"""

from .base import EngineModel, build_model
from .paper import PaperFormulation

FORMULATIONS = {"paper": PaperFormulation}

__all__ = ["EngineModel", "build_model", "FORMULATIONS", "PaperFormulation"]
