"""Running a study (:class:`~enginemount.problem.study.Study`): every analysis of one file,
checked first, then run one after another through the runner; the model is built once per
distinct operating point (:class:`ModelCache`).

What makes two analyses' models differ is what :func:`~enginemount.analyses.base.
model_for` reads: the formulation, the geometric stiffness and the plant, and, where the
mounts are prepared at the operating point (curves, hysteretic mounts), the operating
load case, its drive torque as a number (a pressure map's mean torque is read at the
nominal speed: with a map and ``mean_gas`` it differs by speed). The nominal speed
enters the preparation itself only for hysteretic mounts: their stand-in dashpots sit at
the rigid-body modes of the mean stiffness at that speed, so those models are one per
nominal speed. Elsewhere the nominal speed is only the model's default speed value: one
model serves every such analysis, each with its own default speed
(:meth:`~enginemount.plant.parameters.ParameterVector.with_values`), so that it runs as
it would alone.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import yaml

from enginemount import __version__
from enginemount.analyses.base import RunContext
from enginemount.analyses.runner import check_problem, checked_model, run_problem
from enginemount.errors import EXIT_OK, ModelError, ProblemError
from enginemount.preparation.model import model_for, operating_case
from enginemount.problem.build import Problem
from enginemount.problem.study import Study, at_analysis
from enginemount.report.study import grouped_warnings
from enginemount.response.operating import needs_preparation

__all__ = ["ModelCache", "StudyResult", "check_study", "run_study", "view_texts"]


def _key(problem: Problem) -> tuple:
    """What the problem's model depends on (module docstring)."""
    if problem.plant is None:
        return ("sdof", problem.formulation, problem.sdof)
    plant = problem.plant
    case = operating_case(problem) if needs_preparation(plant) else None
    speed = plant.speed_hz if _hysteretic(plant) else 0.0
    return (problem.formulation, problem.geometric_stiffness,
            replace(plant, speed_hz=speed), case)


def _hysteretic(plant) -> bool:
    return any(getattr(m, "hysteretic", False) for m in plant.mount_list())


def _same(a: tuple, b: tuple) -> bool:
    try:
        return bool(a == b)
    except ValueError:          # an array somewhere: not shared
        return False


class ModelCache:
    """The models of a study's analyses, one per distinct key (module docstring)."""

    def __init__(self):
        self._entries: list = []

    @property
    def built(self) -> int:
        """Models built so far."""
        return len(self._entries)

    def model(self, problem: Problem):
        """The model of ``problem``: built, or shared with an earlier analysis and given
        this one's nominal speed as its default."""
        key = _key(problem)
        for k, m in self._entries:
            if _same(k, key):
                return _at_nominal_speed(m, problem)
        m = model_for(problem)
        self._entries.append((key, m))
        return m


def _at_nominal_speed(model, problem: Problem):
    if problem.plant is None:
        return model
    pv = model.parameters
    values = pv.at(pv.values, "speed_hz", float(problem.plant.speed_hz))
    if np.array_equal(values, pv.values):
        return model
    return replace(model, parameters=pv.with_values(values))


def _located(problem: Problem, exc: Exception) -> Exception:
    """An analysis' error, named by its place in the study."""
    if isinstance(exc, ProblemError):
        return at_analysis(exc, problem.where)
    return ModelError(f"{problem.where} ({problem.analysis_name}): {exc}")


def _models(study: Study, cache: ModelCache) -> list:
    """The checked model of every analysis (raising, located, on the first mistake)."""
    out = []
    for p in study.problems:
        try:
            out.append(checked_model(p, cache.model(p))[0])
        except (ProblemError, ModelError) as exc:
            raise _located(p, exc) from None
    return out


def check_study(study: Study, cache: ModelCache | None = None) -> list[str]:
    """What ``enginemount check`` prints for a study: every analysis checked, then the
    plausibility warnings, each once, named by the analyses it is of."""
    cache = cache or ModelCache()
    lines, found = [], []
    for p in study.problems:
        try:
            _, out = check_problem(p, cache.model(p))
        except (ProblemError, ModelError) as exc:
            raise _located(p, exc) from None
        lines += [x for x in out if not x.startswith("warning: ")]
        found += [(p.analysis_name, x[len("warning: "):]) for x in out
                  if x.startswith("warning: ")]
    n = len(study.problems)
    head = (f"ok: study {study.name} ({n} analys{'es' if n != 1 else 'is'}, {cache.built} "
            f"model{'s' if cache.built != 1 else ''})")
    return [head] + lines + [f"warning: {w}" for w in grouped_warnings(found, study.names)]


@dataclass(frozen=True)
class StudyResult:
    """The results of a study's analyses, in the file's order.

    Attributes
    ----------
    study : Study
        The analyses run (all, or the one of ``--only``).
    results : tuple of AnalysisResult
        One per ``study.problems``.
    models_built : int
    """

    study: Study
    results: tuple
    models_built: int = 0

    @property
    def names(self) -> list[str]:
        return self.study.names

    @property
    def exit_code(self) -> int:
        """The largest of the analyses' exit codes."""
        return max((r.exit_code for r in self.results), default=EXIT_OK)

    @property
    def warnings(self) -> list[str]:
        """Every analysis' warnings, each once, named by the analyses it is of
        (:func:`~enginemount.report.study.grouped_warnings`)."""
        return grouped_warnings([(n, w) for n, r in zip(self.names, self.results, strict=True)
                                 for w in r.warnings], self.names)

    def entries(self) -> list[dict]:
        """Per analysis: name, kind, folder, exit code, verdict (its first line), its lines
        and its warnings."""
        out = []
        for p, r in zip(self.study.problems, self.results, strict=True):
            lines = r.lines()
            out.append({"name": p.analysis_name, "kind": p.kind, "folder": p.analysis_name,
                        "exit_code": r.exit_code, "verdict": lines[0] if lines else "",
                        "lines": lines, "warnings": list(r.warnings)})
        return out

    def summary(self) -> dict:
        """The study's ``summary.json``: the analyses and their verdicts."""
        return {"name": self.study.name, "description": self.study.description,
                "kind": "study", "enginemount_version": __version__,
                "analyses": self.entries(), "models_built": self.models_built,
                "exit_code": self.exit_code}

    def lines(self) -> list[str]:
        """What the command line prints: a line per analysis and its own lines."""
        out = [f"study {self.study.name}: {len(self.results)} "
               f"analys{'es' if len(self.results) != 1 else 'is'}, "
               f"{self.models_built} model{'s' if self.models_built != 1 else ''} built"]
        for e in self.entries():
            lines = e["lines"] or [""]
            out.append(f"{e['name']} ({e['kind']}): {lines[0]}")
            out += [f"  {x}" for x in lines[1:]]
        return out

    def problem_texts(self) -> dict[str, str]:
        """Each analysis' own problem file (:func:`view_texts`)."""
        return view_texts(self.study)


def view_texts(study: Study) -> dict[str, str]:
    """Each analysis' own problem file (its single-analysis view, as YAML): what its
    folder's ``problem.yaml`` holds, runnable alone. Its ``name`` is
    ``<study>-<analysis>``, so that running it alone writes ``results/<study>-<analysis>/``
    and never replaces the study's folder."""
    out = {}
    for p in study.problems:
        name = p.view_name
        head = (f"# analysis {p.analysis_name!r} of study {study.name!r} "
                f"({p.where}), as a file of its own (results/{name}/)\n")
        view = {"name": name} | {k: v for k, v in p.source.items() if k != "name"}
        out[p.analysis_name] = head + yaml.safe_dump(
            view, sort_keys=False, allow_unicode=True, default_flow_style=None, width=100)
    return out


def run_study(study: Study, context: RunContext | None = None,
              cache: ModelCache | None = None, on_start=None) -> StudyResult:
    """Check every analysis of ``study``, then run them one after another.

    Parameters
    ----------
    study : Study
    context : RunContext, optional
        The run options, shared by the analyses.
    cache : ModelCache, optional
        Models already built (a check before the run).
    on_start : callable, optional
        ``on_start(i, n, problem)`` before the ``i``-th of ``n`` analyses runs.
    """
    cache = cache or ModelCache()
    context = context or RunContext()
    models = _models(study, cache)
    results = []
    n = len(study.problems)
    for i, (p, m) in enumerate(zip(study.problems, models, strict=True)):
        if on_start is not None:
            on_start(i, n, p)
        try:
            results.append(run_problem(p, context, m))
        except (ProblemError, ModelError) as exc:
            raise _located(p, exc) from None
    return StudyResult(study, tuple(results), cache.built)
