"""The :class:`~enginemount.design.problem.DesignProblem` of an ``analysis: {kind:
optimize}`` spec: its variables, load cases, static limits, ratios and mode windows.
Shared by the kind (:mod:`enginemount.analyses.optimize`) and its checks
(:mod:`enginemount.design.checks`). The spec is read by its attributes (the keys of
``problem/spec_design.py``); nothing of ``problem/`` is imported."""

from __future__ import annotations

from enginemount.design.problem import (
    DesignProblem,
    DesignVariable,
    ModeWindow,
    RatioBound,
    StaticLimit,
)
from enginemount.models.gas import has_gas, mean_gas_torque
from enginemount.response.static import LoadCase, load_case

__all__ = ["design_problem", "design_problem_of"]


def _load_cases(spec, mean_gas_torque_Nm: float, problem_cases=()) -> dict:
    """Name -> LoadCase: the built-in ``gravity``, the problem-level ``load_cases`` and
    the analysis' own."""
    specs = list(problem_cases) + list(spec.load_cases or [])
    return {"gravity": LoadCase("gravity")} | {c.name: load_case(c, mean_gas_torque_Nm)
                                              for c in specs}


def design_problem(spec, mean_gas_torque_Nm: float = 0.0, problem_cases=(),
                   revolutions: int = 1) -> DesignProblem:
    """The :class:`DesignProblem` an ``analysis: {kind: optimize}`` spec describes; a
    load case with ``drive_torque_Nm: mean_gas`` gets ``mean_gas_torque_Nm`` (N m)."""
    design = tuple(DesignVariable(d.parameter if isinstance(d.parameter, str)
                                  else tuple(d.parameter), d.lower, d.upper, d.start,
                                  None if d.factors is None else tuple(d.factors))
                   for d in spec.design)
    cases = _load_cases(spec, mean_gas_torque_Nm, problem_cases)
    limits = tuple(StaticLimit(cases[s.load_case], (s.max_deflection.x, s.max_deflection.y,
                                                    s.max_deflection.z),
                               None if s.mounts is None else tuple(k - 1 for k in s.mounts))
                   for s in spec.static_limits)
    return DesignProblem(
        design, tuple(float(f) for f in spec.speeds()),
        weights=None if spec.weights is None else tuple(spec.weights),
        objective=spec.objective, orders=tuple(spec.orders or ()),
        include_static=spec.include_static,
        moment_length=spec.moment_length, rho_max=spec.rho_max,
        max_static_deflection=spec.max_static_deflection, static_limits=limits,
        ratios=tuple(RatioBound(r.numerator, r.denominator, r.min, r.max)
                     for r in spec.ratios),
        mode_windows=tuple(ModeWindow(m.mode, m.min_hz, m.max_hz, m.min_energy_fraction)
                           for m in spec.modes),
        natural_frequency_bounds_hz=None if spec.natural_frequencies_hz is None else
        (spec.natural_frequencies_hz.min, spec.natural_frequencies_hz.max),
        intervals=spec.intervals, degree=spec.degree, harmonics=spec.harmonics,
        integrator=spec.integrator,
        steps=None if spec.steps is None else tuple(spec.steps), max_iter=spec.max_iter,
        rounds=spec.rounds, lti_presolve=spec.lti_presolve, starts=spec.starts,
        revolutions=revolutions)


def design_problem_of(problem, model) -> DesignProblem:
    """:func:`design_problem` of a problem's analysis, with its load cases, engine cycle
    and, for a load case with ``drive_torque_Nm: mean_gas``, the model's mean gas
    torque (the ``mean_gas_torque_Nm`` of the kind's summary)."""
    plant = model.parameters.describe(model.values())
    torque = mean_gas_torque(plant) if has_gas(plant) else 0.0
    return design_problem(problem.analysis, torque, problem.load_cases, problem.revolutions)
