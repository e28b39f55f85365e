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

from dataclasses import dataclass, replace

import numpy as np

from enginemount import __version__
from enginemount.errors import EXIT_OK
from enginemount.execution.context import RunContext
from enginemount.models import formulation as make_formulation
from enginemount.models.base import build_model
from enginemount.models.sdof import SdofModel
from enginemount.periodic.checks import check_mass
from enginemount.problem.build import Problem
from enginemount.problem.units import shown, speed_unit
from enginemount.report.tables import Table
from enginemount.response.operating import needs_preparation, prepare_mounts
from enginemount.response.static import LoadCase, load_case

__all__ = ["Kind", "RunContext", "AnalysisResult", "model_for", "operating_case",
           "balanced_forcing", "header", "formulations_of", "check_mass_at"]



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


def formulations_of(problem: Problem) -> list[str]:
    """The formulations an analysis runs in: ``analysis.formulations`` or the problem's."""
    names = getattr(problem.analysis, "formulations", None) or [problem.formulation]
    return list(dict.fromkeys(names))


def model_for(problem: Problem, formulation: str | None = None):
    """The model a problem describes, in its own formulation or in ``formulation``.

    The SDOF equation (``sdof:``) gives an :class:`~enginemount.models.sdof.SdofModel`;
    an engine an :class:`~enginemount.models.base.EngineModel` built from the plant.
    """
    name = formulation or problem.formulation
    if problem.sdof is not None:
        return SdofModel.build(problem.sdof.delta, problem.sdof.eps, name)
    options = {"geometric_stiffness": True} if problem.geometric_stiffness else {}
    form = make_formulation(name, **options)
    model = build_model(problem.plant, form)
    if not needs_preparation(problem.plant):
        return model
    case = operating_case(problem)
    plant, notes, state = prepare_mounts(problem.plant, model, case)
    balanced = balanced_forcing(problem.plant, case) if "q" in state else None
    if balanced is not None:
        state["balanced_drive_torque_Nm"] = case.drive_torque_Nm
    return replace(build_model(plant, form, balanced), notes=notes, operating_point=state)


def balanced_forcing(plant, case: LoadCase):
    """The part of the forcing ``F(t)`` that the operating point ``case`` already balances,
    (6,) N and N m, or None when there is none.

    The one place that decides what the forced response is relative to
    (``docs/forced-response.md``, "Static loads and the operating point"). Gravity and the
    g-loads of a load case are never in ``F(t)`` (gravity is ``F_static``, reported as the
    static deflection beside the response). The drive torque is: with gas forces, ``F(t)``
    carries the reaction of the whole gas torque, whose mean is the static drive torque. So
    when the mounts are linearised at ``case``, whose equilibrium holds the frame's
    reaction ``-T`` about e1 (``T = case.drive_torque_Nm``), that reaction is taken out of
    the forcing: the response is the deviation from the operating point, and its order 0
    holds only what ``T`` does not balance (``T`` minus the mean gas torque, zero when
    ``drive_torque_Nm`` is left out). Without gas ``F(t)`` has no drive torque to take
    out, and a case without a drive torque balances none of ``F(t)``: None.
    """
    from enginemount.models.gas import has_gas

    if not has_gas(plant) or case.drive_torque_Nm == 0:
        return None
    Q = np.zeros(6)
    Q[3] = -case.drive_torque_Nm        # the frame's reaction, as in static_load
    return Q


def operating_case(problem: Problem) -> LoadCase:
    """The load case the mounts are linearised at: ``operating_point`` among the
    problem-level ``load_cases``, or gravity alone. Its drive torque is what the case
    gives: 0 when left out, the mean gas torque where it says ``mean_gas``."""
    from enginemount.models.gas import mean_gas_torque

    for c in problem.load_cases:
        if c.name == problem.operating_point:
            gas = mean_gas_torque(problem.plant) if c.drive_torque_Nm == "mean_gas" else 0.0
            return load_case(c, gas)
    return LoadCase("gravity")


def header(problem: Problem, model) -> dict:
    """The summary fields every analysis starts with."""
    head = {"name": problem.name, "description": problem.description, "kind": problem.kind,
            "formulation": problem.formulation, "model": "sdof" if problem.sdof else "engine",
            "enginemount_version": __version__, "n_dof": len(model.dof_names),
            "dof": [f"{n} ({u})" for n, u in zip(model.dof_names, model.dof_units,
                                                  strict=True)],
            "speed_unit": speed_unit(problem.source) or "Hz"}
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

    def title(self, what: str, speed_hz: float | None = None,
              formulation: str | None = None) -> str:
        """A figure title naming the problem, the formulation and the speed."""
        at = f" at {shown(speed_hz, self.head.get('speed_unit'), 'Hz')}" if speed_hz else ""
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
        """Plausibility warnings of the run (see :mod:`enginemount.analyses.plausibility`)."""
        return list(self.head.get("warnings", []))

    @property
    def exit_code(self) -> int:
        """:data:`EXIT_OK`, or :data:`EXIT_NOT_CONVERGED` for results written but not
        to be trusted."""
        return EXIT_OK


def check_mass_at(model, speeds) -> None:
    """Sample ``M(t)`` over one period at each speed (None: the model's own) and raise
    :class:`~enginemount.errors.ModelError` where it is singular or not finite."""
    for f in speeds:
        system = model.system(model.values({} if f is None else {"speed_hz": f}))
        check_mass(system.evaluate(np.linspace(0, system.period, 64, endpoint=False)))
