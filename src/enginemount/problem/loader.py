"""Reading problem files: YAML 1.2 numbers, duplicate keys refused."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from enginemount.errors import ProblemError
from enginemount.problem.build import Problem, parse_problem

__all__ = ["load_problem", "read_problem_data"]


class _Loader(yaml.SafeLoader):
    """Safe loader with YAML 1.2 floats (``2.06e6``) and duplicate-key detection."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?
                |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)
                |[-+]?\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _construct_mapping(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise ProblemError("", f"duplicate key {key!r} at line {key_node.start_mark.line + 1}")
        seen[key] = True
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def _int_or_float(loader, node):
    value = loader.construct_scalar(node)
    if re.fullmatch(r"[-+]?[0-9_]+", value):
        return int(value.replace("_", ""))
    low = value.lower()
    if low in (".nan", "+.nan", "-.nan"):
        return float("nan")        # then refused by the schema, naming the key
    if low.lstrip("+-") == ".inf":
        return float("-inf") if low.startswith("-") else float("inf")
    return float(value.replace("_", ""))


_Loader.add_constructor("tag:yaml.org,2002:float", _int_or_float)


def load_problem(path: str | Path) -> Problem:
    """Read and validate a problem file; :class:`ProblemError` on any mistake."""
    return parse_problem(read_problem_data(path))


def read_problem_data(path: str | Path):
    """The mapping of a problem file as YAML 1.2 reads it (``1e6`` a number), not yet
    validated; :class:`ProblemError` when it cannot be read."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ProblemError("", f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ProblemError("", f"{path} is not a text file (not UTF-8)") from None
    try:
        data = yaml.load(text, Loader=_Loader)
    except RecursionError:
        raise ProblemError("", f"{path} is nested too deeply") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        raise ProblemError("", f"{path} is not valid YAML{where}: "
                               f"{getattr(exc, 'problem', exc)}") from None
    return data


