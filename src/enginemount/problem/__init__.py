"""Problem files: YAML in, a validated frozen :class:`Problem` out.

``schema`` (the plant's keys) and ``analysis`` (one spec per analysis kind) say what may
be written; ``messages`` turns pydantic's errors into one line naming the key path;
``loader`` reads YAML; ``build`` makes the plant and checks what spans several keys;
``dump`` writes a problem back (``optimized.yaml``).
"""

from enginemount.problem.build import Problem, parse_problem
from enginemount.problem.loader import load_problem

__all__ = ["Problem", "load_problem", "parse_problem"]
