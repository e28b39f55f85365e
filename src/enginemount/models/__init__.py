"""Formulations of the engine-mount equations of motion, and the other models.

Each formulation turns a :class:`~enginemount.plant.engine.Plant` (numeric template)
into an :class:`~enginemount.models.base.EngineModel` with the same named CasADi
Functions, so that every analysis works on any of them.

:data:`FORMULATIONS` is the registry: a name (as written in a problem file's
``formulation:``) and the class that implements it, as ``"module:Class"``. It is
resolved on first use, so the problem schema can validate names without importing
CasADi. Adding a formulation: its module here, and one line in :data:`FORMULATIONS`.
"""

from __future__ import annotations

from importlib import import_module

__all__ = ["FORMULATIONS", "formulation", "EngineModel", "build_model", "PaperFormulation",
           "ConsistentFormulation"]

#: Formulation name -> ``"module:Class"`` (see the module docstring).
FORMULATIONS = {
    "consistent": "enginemount.models.consistent:ConsistentFormulation",
    "paper": "enginemount.models.paper:PaperFormulation",
}

_LAZY = {"EngineModel": "enginemount.models.base:EngineModel",
         "build_model": "enginemount.models.base:build_model",
         "PaperFormulation": FORMULATIONS["paper"],
         "ConsistentFormulation": FORMULATIONS["consistent"]}


def _resolve(target: str):
    module, name = target.split(":")
    return getattr(import_module(module), name)


def formulation(name: str, **options):
    """The formulation registered as ``name``, built with its ``options`` (e.g.
    ``geometric_stiffness=True`` for ``consistent``).

    >>> formulation("paper").name
    'paper'
    """
    if name not in FORMULATIONS:
        raise ValueError(f"unknown formulation {name!r}; expected one of "
                         f"{', '.join(FORMULATIONS)}")
    return _resolve(FORMULATIONS[name])(**options)


def __getattr__(name: str):
    # the classes and build_model on first use (importing them imports CasADi)
    if name in _LAZY:
        return _resolve(_LAZY[name])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
