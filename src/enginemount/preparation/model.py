"""The model a problem describes, prepared below the analysis kinds: the formulation, the
mounts linearised at the operating point, the part of the forcing that point balances,
and the check of the mass matrix at the run's speeds. Every kind, the runner and the
plausibility checks take the model from here, so a run's data flows downward
(docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from enginemount.models import formulation as make_formulation
from enginemount.models.base import build_model
from enginemount.models.sdof import SdofModel
from enginemount.periodic.checks import check_mass
from enginemount.problem.build import Problem
from enginemount.response.operating import needs_preparation, prepare_mounts
from enginemount.response.static import LoadCase, load_case

__all__ = ["model_for", "operating_case", "balanced_forcing", "formulations_of",
           "check_mass_at"]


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
    out, and a case without a drive torque balances none of ``F(t)``: None. With a
    ``gear_ratio`` ``G`` the equilibrium holds the output torque's reaction ``-G T``, of
    which ``-(G - 1) T`` is the gearbox's, a constant load both in the frame's load and in
    the equilibrium: what is taken out of ``F(t)`` is still the engine's ``-T``.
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


def check_mass_at(model, speeds) -> None:
    """Sample ``M(t)`` over one period at each speed (None: the model's own) and raise
    :class:`~enginemount.errors.ModelError` where it is singular or not finite."""
    for f in speeds:
        system = model.system(model.values({} if f is None else {"speed_hz": f}))
        check_mass(system.evaluate(np.linspace(0, system.period, 64, endpoint=False)))
