"""A study: one file for an engine and all its analyses (``docs/problem-format.md``,
"Studies").

A study file has ``analyses:``, a list of named analyses, instead of ``analysis:``. Every
analysis shares the file's engine, mounts, loads, load cases and operating point; each has
its own ``kind`` and keys, and a ``name`` (its results folder). Each is validated exactly
as a file with that one ``analysis`` would be (its *view*: the study's keys with
``analysis:`` set to the entry without its ``name``), by
:func:`~enginemount.problem.build.parse_problem`, which has no branch on the kind; a
mistake is reported at ``analyses[i]....``. The view is the analysis' ``source``, so every
later check and file (``optimized.yaml``) sees a single-analysis problem.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

from enginemount.errors import ProblemError
from enginemount.problem.build import Problem, parse_problem

__all__ = ["Study", "parse_study", "at_analysis", "analysis_view", "RESERVED_NAMES"]

#: Names an analysis may not take: the study folder's own files.
RESERVED_NAMES = frozenset({"summary.json", "report.html", "problem.yaml", "manifest.json"})

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")


def at_analysis(exc: ProblemError, where: str) -> ProblemError:
    """``exc`` with the key path (and the paths its message quotes) of the single-analysis
    view, ``analysis...``, moved to the study's ``where`` (``analyses[2]...``)."""
    def moved(text: str) -> str:
        return re.sub(r"(?<![\w.\[])analysis(?=$|[.\[])", where, text)

    return ProblemError(moved(exc.path), moved(exc.message))


def analysis_view(data: dict, entry: dict) -> dict:
    """The single-analysis mapping of one entry of ``analyses``: the study's keys with
    ``analysis`` the entry without its ``name``."""
    out = {k: v for k, v in data.items() if k != "analyses"}
    out["analysis"] = {k: v for k, v in entry.items() if k != "name"}
    return out


@dataclass(frozen=True)
class Study:
    """A validated study.

    Attributes
    ----------
    name : str
        The results folder: ``results/<name>/<analysis name>/``.
    description : str
    source : dict
        The study mapping as read.
    problems : tuple of Problem
        One per analysis, in the file's order, each with its ``analysis_name`` and its
        ``where`` (``analyses[i]``).
    """

    name: str
    description: str
    source: dict
    problems: tuple

    @property
    def names(self) -> list[str]:
        """The analyses' names, in the file's order."""
        return [p.analysis_name for p in self.problems]

    def problem(self, name: str, option: str = "analysis") -> Problem:
        """The analysis called ``name``; :class:`ProblemError` naming ``option`` and the
        study's analyses when there is none."""
        for p in self.problems:
            if p.analysis_name == name:
                return p
        raise ProblemError(option, f"no analysis named {name!r} in study {self.name!r}; its "
                                   f"analyses are {', '.join(self.names)}")

    def only(self, name: str | None, option: str = "--only") -> Study:
        """This study with the one analysis ``name`` (all of them for None)."""
        if name is None:
            return self
        return replace(self, problems=(self.problem(name, option),))


def _names(entries) -> list[str]:
    names: list[str] = []
    folded: dict[str, int] = {}
    for i, entry in enumerate(entries):
        where = f"analyses[{i}]"
        if not isinstance(entry, dict):
            raise ProblemError(where, f"must be a mapping (name, kind and the kind's keys), "
                                      f"got {type(entry).__name__}")
        if "name" not in entry:
            raise ProblemError(f"{where}.name", "missing required key (the analysis' results "
                                                "folder)")
        name = entry["name"]
        if not isinstance(name, str) or not _NAME.fullmatch(name):
            raise ProblemError(f"{where}.name", f"must be a folder-safe string (letters, "
                                                f"digits, '_', '-', '.'), got {name!r}")
        if name.lower() in RESERVED_NAMES:
            raise ProblemError(f"{where}.name", f"{name!r} is a file of the study's results "
                                                f"folder; choose another name")
        if name.lower() in folded:
            j = folded[name.lower()]
            raise ProblemError(f"{where}.name", f"{name!r} is the name of analyses[{j}] "
                                                f"already (names are folders, and some "
                                                f"systems do not tell case apart)")
        folded[name.lower()] = i
        names.append(name)
    return names


def parse_study(data) -> Study:
    """Validate a study mapping (``analyses:``); return a :class:`Study` or raise one
    :class:`ProblemError` naming the key path (``analyses[1].speed_hz``)."""
    if not isinstance(data, dict):
        raise ProblemError("", f"a problem file must be a mapping of keys, got "
                               f"{type(data).__name__}")
    if "analysis" in data:
        raise ProblemError("analyses", "give either analysis (one analysis) or analyses (a "
                                       "study: a list of named analyses), not both")
    entries = data.get("analyses")
    if not isinstance(entries, list):
        raise ProblemError("analyses", f"must be a list of analyses, each with a name and a "
                                       f"kind, got {type(entries).__name__}")
    if not entries:
        raise ProblemError("analyses", "must not be empty")
    names = _names(entries)
    problems = []
    for i, (name, entry) in enumerate(zip(names, entries, strict=True)):
        where = f"analyses[{i}]"
        try:
            p = parse_problem(analysis_view(data, entry))
        except ProblemError as exc:
            raise at_analysis(exc, where) from None
        problems.append(replace(p, analysis_name=name, where=where))
    first = problems[0]
    return Study(first.name, first.description, data, tuple(problems))
