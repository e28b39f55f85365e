"""The Python API that mirrors the command line.

>>> import enginemount
>>> problem = enginemount.load_problem("problems/table2-example2.yaml")  # doctest: +SKIP
>>> result = enginemount.run(problem)                                     # doctest: +SKIP
>>> result.summary()["instability_factor"]                                # doctest: +SKIP
1.2087883...
>>> sorted(result.tables()), sorted(result.figures())                     # doctest: +SKIP
(['multipliers'], ['multipliers'])

See ``docs/api.md``.
"""

from __future__ import annotations

from concurrent.futures import Executor
from pathlib import Path

from enginemount.analyses.base import AnalysisResult, RunContext
from enginemount.analyses.runner import check_problem, run_problem
from enginemount.problem.build import Problem
from enginemount.problem.loader import load_problem
from enginemount.report.writing import write_outputs

__all__ = ["load_problem", "check", "run", "write", "Problem", "AnalysisResult", "RunContext"]


def check(problem: Problem) -> list[str]:
    """What ``enginemount check`` does: build the model and run the checks of the
    problem's analysis kind without running it; :class:`~enginemount.errors.ProblemError`
    or :class:`~enginemount.errors.ModelError` on the first mistake found."""
    return check_problem(problem)[1]


def run(problem: Problem, executor: Executor | None = None, *, workers: int | None = None,
        progress: bool | None = False, checkpoint: str | Path | None = None) -> AnalysisResult:
    """Run the analysis a problem asks for and return its result.

    Parameters
    ----------
    problem : Problem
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

    Returns
    -------
    AnalysisResult
        With ``summary()``, ``tables()``, ``figures()`` and ``lines()``.
    """
    context = RunContext(executor=executor, workers=workers, progress=progress,
                         checkpoint=None if checkpoint is None else Path(checkpoint))
    return run_problem(problem, context)


def write(result: AnalysisResult, folder: str | Path, problem_text: str | None = None
          ) -> list[Path]:
    """Write a result as the command line does (``summary.json``, CSV, PNG, a manifest):
    only into a new or empty folder, or over this tool's earlier results."""
    return write_outputs(result, Path(folder), problem_text, option="folder")
