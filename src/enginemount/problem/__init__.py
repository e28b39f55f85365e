"""Problem files: YAML in, a validated frozen :class:`Problem` out.

``schema`` (the plant's keys) and ``analysis`` (one spec per analysis kind) say what may
be written and import no numerics; ``units`` turns ``"VALUE UNIT"`` strings into SI;
``limits`` holds the work budgets; ``messages`` turns pydantic's errors into one line
naming the key path; ``loader`` reads YAML; ``build`` makes the plant and checks what
spans several keys; ``study`` reads a study (``analyses:``, several named analyses of
one engine); ``dump`` writes a problem back (``optimized.yaml``).

``Problem``, ``load_problem`` and ``parse_problem`` are imported on first use, so that
importing the schema alone stays light.
"""

from __future__ import annotations

from importlib import import_module

__all__ = ["Problem", "Study", "load_problem", "parse_problem", "parse_study"]

_LAZY = {"Problem": "enginemount.problem.build", "parse_problem": "enginemount.problem.build",
         "load_problem": "enginemount.problem.loader", "Study": "enginemount.problem.study",
         "parse_study": "enginemount.problem.study"}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
