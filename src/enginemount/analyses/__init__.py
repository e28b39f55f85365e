"""Analyses: one module per kind, registered in :data:`ANALYSES`.

Each module has ``check(problem, model)``, ``run(problem, model, context)`` and its
result class (see :mod:`enginemount.analyses.base` for the contract). The registry
names modules, imported on first use, so that a command only pays for the kind it
runs. Adding a kind: its module here, its spec in
:mod:`enginemount.problem.analysis`, and one line in :data:`ANALYSES`.
"""

from __future__ import annotations

from importlib import import_module

__all__ = ["ANALYSES", "analysis"]

#: Analysis kind (``analysis.kind`` in a problem file) -> module.
ANALYSES = {
    "multipliers": "enginemount.analyses.multipliers",
    "sweep": "enginemount.analyses.sweep",
    "chart": "enginemount.analyses.chart",
    "time_history": "enginemount.analyses.time_history",
    "response": "enginemount.analyses.response",
    "compare": "enginemount.analyses.compare",
    "optimize": "enginemount.analyses.optimize",
    "modes": "enginemount.analyses.modes",
    "static": "enginemount.analyses.static",
}


def analysis(kind: str):
    """The module of analysis ``kind`` (with ``check``, ``run`` and its result class)."""
    if kind not in ANALYSES:
        raise ValueError(f"unknown analysis kind {kind!r}; expected one of "
                         f"{', '.join(ANALYSES)}")
    return import_module(ANALYSES[kind])
