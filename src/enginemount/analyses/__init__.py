"""Analyses: one module per kind, each with a subclass of
:class:`~enginemount.analyses.base.Kind` (the contract) and its result class.

The one registry of kinds is :data:`enginemount.problem.analysis.ANALYSIS_KINDS` (kind ->
spec); each spec names its implementation (``"module:Class"``), imported on first use
so that a command only pays for the kind it runs. Adding a kind: its spec class, its
module here, and its line in ``ANALYSIS_KINDS`` (``docs/architecture.md``).
"""

from __future__ import annotations

from importlib import import_module

from enginemount.problem.analysis import ANALYSIS_KINDS

__all__ = ["analysis", "implementation_of"]


def implementation_of(kind: str) -> str:
    """``"module:Class"`` of the Kind that runs ``kind``."""
    if kind not in ANALYSIS_KINDS:
        raise ValueError(f"unknown analysis kind {kind!r}; expected one of "
                         f"{', '.join(ANALYSIS_KINDS)}")
    return ANALYSIS_KINDS[kind].implementation


def analysis(kind: str):
    """The :class:`~enginemount.analyses.base.Kind` that runs ``kind`` (an instance)."""
    module, _, name = implementation_of(kind).partition(":")
    return getattr(import_module(module), name)()
