"""The Python API that mirrors the command line.

>>> import enginemount
>>> problem = enginemount.load_problem("problems/paper-engine-study.yaml",
...                                    "table2-example2")               # doctest: +SKIP
>>> result = enginemount.run(problem)                                     # doctest: +SKIP
>>> result.summary()["instability_factor"]                                # doctest: +SKIP
1.2087883...
>>> sorted(result.tables()), sorted(result.figures())                     # doctest: +SKIP
(['multipliers'], ['multipliers'])

A study file (``analyses:``) loads as a :class:`~enginemount.problem.study.Study`; ``run``
gives a :class:`~enginemount.analyses.study.StudyResult` (``only=`` runs one analysis),
and ``load_problem(path, analysis=NAME)`` the :class:`Problem` of one analysis. See
``docs/api.md``.
"""

from __future__ import annotations

from concurrent.futures import Executor
from pathlib import Path

from enginemount.analyses.base import AnalysisResult, RunContext
from enginemount.analyses.runner import check_problem, run_problem
from enginemount.errors import ProblemError
from enginemount.problem.build import Problem
from enginemount.problem.loader import load_problem
from enginemount.problem.study import Study
from enginemount.report.writing import write_outputs

__all__ = ["load_problem", "check", "run", "write", "Problem", "Study", "AnalysisResult",
           "RunContext"]


def _is_study(problem) -> bool:
    return isinstance(problem, Study)


def check(problem: Problem | Study) -> list[str]:
    """What ``enginemount check`` does: build the model and run the checks of the
    problem's analysis kind (of every analysis of a study) without running it;
    :class:`~enginemount.errors.ProblemError` or :class:`~enginemount.errors.ModelError`
    on the first mistake found."""
    if _is_study(problem):
        from enginemount.analyses.study import check_study

        return check_study(problem)
    return check_problem(problem)[1]


def run(problem: Problem | Study, executor: Executor | None = None, *,
        workers: int | None = None, progress: bool | None = False,
        checkpoint: str | Path | None = None, only: str | None = None):
    """Run the analysis a problem asks for (every analysis of a study) and return its
    result.

    Parameters
    ----------
    problem : Problem or Study
        From :func:`load_problem`.
    executor : concurrent.futures.Executor, optional
        Where sweeps and charts evaluate their points (a process pool, or Dask's
        ``client.get_executor()``); by default local processes.
    workers : int, optional
        Local processes when no executor is given (default: the problem's, else all
        cores).
    progress : bool or None
        Progress bars (None: on a terminal only).
    checkpoint : path, optional
        Folder for finished blocks of points, so that an interrupted run resumes.
    only : str, optional
        The one analysis of a study to run.

    Returns
    -------
    AnalysisResult or StudyResult
        With ``summary()``, ``lines()`` and, for one analysis, ``tables()`` and
        ``figures()``; a study's has ``results``, one per analysis.
    """
    context = RunContext(executor=executor, workers=workers, progress=progress,
                         checkpoint=None if checkpoint is None else Path(checkpoint))
    if _is_study(problem):
        from enginemount.analyses.study import run_study

        return run_study(problem.only(only, "only"), context)
    if only is not None:
        raise ProblemError("only", "names an analysis of a study; this problem has one")
    return run_problem(problem, context)


def write(result, folder: str | Path, problem_text: str | None = None) -> list[Path]:
    """Write a result as the command line does (``summary.json``, CSV, PNG, a manifest;
    for a study one folder per analysis beside the study's summary and report): only into
    a new or empty folder, or over this tool's earlier results."""
    if hasattr(result, "study"):
        from enginemount.report.study import write_study

        return write_study(result, Path(folder), problem_text, option="folder")
    return write_outputs(result, Path(folder), problem_text, option="folder")
