"""What every analysis kind shares: the contract of a kind (:class:`Kind`), the run
context, the model a problem describes, and the result base class with ``summary()``,
``tables()`` and ``figures()``.

An analysis kind is one module of this package with a subclass of :class:`Kind` (every
hook declared there, with its default) and a frozen result class, a subclass of
:class:`AnalysisResult`. Its spec (what the user may write under ``analysis:``) is in
:mod:`enginemount.problem.analysis`, where :data:`~enginemount.problem.analysis.
ANALYSIS_KINDS` registers it and the spec's ``implementation`` names the Kind class, so
that validating a problem imports no numerics.
"""

from __future__ import annotations

from dataclasses import dataclass

from enginemount import __version__
from enginemount.errors import EXIT_OK
from enginemount.execution.context import RunContext
from enginemount.problem.build import Problem
from enginemount.problem.units import shown, speed_unit
from enginemount.report.tables import Table

__all__ = ["Kind", "RunContext", "AnalysisResult", "header"]


class Kind:
    """The contract of an analysis kind; a subclass per kind overrides what it needs.

    1. :meth:`check`: the checks that need the model (parameter names, the size of an
       initial vector, the physics at the extremes of a grid), raising
       :class:`~enginemount.errors.ProblemError` naming the key; returns extra lines for
       ``enginemount check``. It allocates no grid and runs no analysis.
    2. :meth:`run`: the analysis, with the run options of ``context``
       (:class:`RunContext`); returns the kind's :class:`AnalysisResult`.
    3. :meth:`start_values`: the parameter values the run starts from where the kind has
       its own (the start design of an optimisation), else None (the problem's values);
       the runner's plausibility warnings describe them.
    4. :meth:`start_warnings`: the kind's own warnings about the problem before it runs
       (an optimisation's static limits that look infeasible).
    """

    def check(self, problem: Problem, model) -> list[str]:
        return []

    def run(self, problem: Problem, model, context: RunContext) -> AnalysisResult:
        raise NotImplementedError

    def start_values(self, problem: Problem, model):
        return None

    def start_warnings(self, problem: Problem, model) -> list[str]:
        return []


def header(problem: Problem, model) -> dict:
    """The summary fields every analysis starts with."""
    head = {"name": problem.name, "description": problem.description, "kind": problem.kind,
            "formulation": problem.formulation, "model": "sdof" if problem.sdof else "engine",
            "enginemount_version": __version__, "n_dof": len(model.dof_names),
            "dof": [f"{n} ({u})" for n, u in zip(model.dof_names, model.dof_units,
                                                  strict=True)],
            "speed_unit": speed_unit(problem.source) or "Hz"}
    if problem.analysis_name is not None:         # one analysis of a study
        head["analysis_name"] = problem.analysis_name
    if getattr(model, "operating_point", None):
        head["mount_operating_point"] = model.operating_point
    return head


@dataclass(frozen=True)
class AnalysisResult:
    """Base of every analysis kind's result.

    Subclasses are frozen dataclasses holding the numerical results and the summary
    :attr:`head`; they implement :meth:`summary`, :meth:`tables`, :meth:`figures` and
    :meth:`lines`. Figures are drawn only when asked for.
    """

    head: dict

    def summary(self) -> dict:
        """JSON-ready summary (units in the keys or under ``units``)."""
        raise NotImplementedError

    def tables(self) -> dict[str, Table]:
        """CSV tables by file stem."""
        return {}

    def figures(self) -> dict:
        """Matplotlib figures by file stem (drawn now; the caller closes them)."""
        return {}

    def lines(self) -> list[str]:
        """What the command line prints."""
        return []

    def files(self) -> dict[str, str]:
        """Further text files by name (``optimized.yaml``)."""
        return {}

    def speed_text(self, speed_hz: float) -> str:
        """A speed (Hz) as text in the unit the user typed the speeds in (``1800 rpm``),
        else in Hz."""
        return shown(speed_hz, self.head.get("speed_unit"), "Hz")

    def title(self, what: str, speed_hz: float | None = None,
              formulation: str | None = None) -> str:
        """A figure title naming the problem, the formulation and the speed."""
        at = f" at {self.speed_text(speed_hz)}" if speed_hz else ""
        return f"{self.head['name']}: {what}{at} ({formulation or self.head['formulation']})"

    def result_warnings(self) -> list[str]:
        """Warnings about the result's own numbers (accuracy not reached, checks
        skipped); the runner adds them to :attr:`warnings`, which the command line
        prints on standard error and the summary lists."""
        return []

    def forced_responses(self) -> tuple:
        """The forced responses (``ResponseResult``) the result holds, for the checks of
        static plus dynamic mount deflection; () for a kind without any."""
        return ()

    def design_values(self, model):
        """Parameter values of the design the result is about, where it is not the
        problem file's own (the optimum of ``kind: optimize``); None otherwise. The
        runner's plausibility warnings describe this design."""
        return None

    def design_model(self, model):
        """The model the result's design is analysed on: ``model``, the run's, unless
        the analysis made another (an optimum re-linearised at its mounts' operating
        point, :mod:`enginemount.design.relinearise`)."""
        return model

    @property
    def warnings(self) -> list[str]:
        """Plausibility warnings of the run (see :mod:`enginemount.preparation.plausibility`)."""
        return list(self.head.get("warnings", []))

    @property
    def exit_code(self) -> int:
        """:data:`EXIT_OK`, or :data:`EXIT_NOT_CONVERGED` for results written but not
        to be trusted."""
        return EXIT_OK


