"""The checks of ``kind: optimize`` against the model before anything runs
(:func:`check_design`): design variables, bounds, tied and mirrored parameters, load
cases, static limits, ratios, mode and frequency windows, and the start design the
static limits need; one small validator each, in this order (the first error found is
the one reported). The kind adds the mass-matrix check of every kind
(:meth:`enginemount.analyses.optimize.OptimizeKind.check`).

Also the start design's parameter values (:func:`start_values`) and the warning that the
static limits look infeasible (:func:`stiffest_static_warnings`). The messages name the
problem file's keys and units (:mod:`enginemount.problem.units`, the one module of
``problem/`` that ``design/`` imports)."""

from __future__ import annotations

import re

import numpy as np

from enginemount.design.hill import uses_harmonic_balance
from enginemount.design.spec import design_problem_of
from enginemount.design.verify import static_limit_check
from enginemount.errors import ProblemError
from enginemount.execution.evaluate import check_overrides
from enginemount.problem.units import unit_of_parameter, unit_text
from enginemount.response.static import free_dof

__all__ = ["check_design", "parameter_values", "start_values", "stiffest_static_warnings"]


def _index(model, name, where):
    try:
        return model.parameters.index(name)
    except ProblemError as exc:
        raise ProblemError(where, f"{name!r}: {exc.message}") from None


def check_design(problem, model) -> None:
    """Design variables name parameters, their bounds are physical, tied parameters
    have one factor each, the constraints name known load cases, mounts and
    parameters (each a :class:`~enginemount.errors.ProblemError` naming the key)."""
    spec = problem.analysis
    _check_variables(spec, model, problem.allow_nonphysical)
    _check_orders(spec)
    _check_static_limits(spec, _load_case_names(spec, problem.load_cases),
                         len(model.parameters.symbolic.mount_list()))
    start = start_values(problem, model)
    _check_ratios(spec, model, start)
    _check_windows(spec)
    if spec.harmonics is not None and not uses_harmonic_balance(model, start):
        raise ProblemError("analysis.harmonics", "is the truncation of the harmonic balance, "
                                                 "which the optimiser uses where a mount has "
                                                 "a loss factor or dynamic tables; these "
                                                 "mounts are viscous (their mesh is "
                                                 "intervals and degree)")
    if spec.static_limits or spec.max_static_deflection is not None:
        _check_start_stiffness(model, start, "analysis.static_limits" if spec.static_limits
                               else "analysis.max_static_deflection")


def _check_variables(spec, model, allow_nonphysical: bool) -> None:
    """Each variable's parameters exist, share one unit, are set once, and its factors
    (one per parameter, none 0) times its bounds are physical values."""
    seen = {}
    for i, d in enumerate(spec.design):
        names = _names(d)
        if d.factors is not None and len(d.factors) != len(names):
            raise ProblemError(f"analysis.design[{i}].factors",
                               f"needs one factor per parameter ({len(names)}), got "
                               f"{len(d.factors)}")
        for name in names:                   # a misspelt name first, not as a unit clash
            _index(model, name, f"analysis.design[{i}].parameter")
        other = next((n for n in names[1:]
                      if unit_of_parameter(n) != unit_of_parameter(names[0])), None)
        if other is not None:
            raise ProblemError(f"analysis.design[{i}].parameter",
                               f"tied parameters must share one unit: {names[0]!r} is "
                               f"{unit_text(unit_of_parameter(names[0]))}, {other!r} is "
                               f"{unit_text(unit_of_parameter(other))}")
        for name, w in zip(names, _factors(d), strict=True):
            if name in seen:
                raise ProblemError(f"analysis.design[{i}].parameter",
                                   f"{name!r} is already set by analysis.design[{seen[name]}]")
            seen[name] = i
            if w == 0:
                raise ProblemError(f"analysis.design[{i}].factors", "must not be 0")
            for key in ("lower", "upper"):
                check_overrides(model, {name: w * getattr(d, key)},
                                f"analysis.design[{i}].{key}", allow_nonphysical)


def _check_orders(spec) -> None:
    if spec.objective == "order_mean_square" and not spec.orders:
        raise ProblemError("analysis.orders",
                           "objective 'order_mean_square' needs a list of engine orders")
    if spec.orders and spec.objective != "order_mean_square":
        raise ProblemError("analysis.orders", f"only the objective 'order_mean_square' uses "
                                              f"engine orders; this one is {spec.objective!r}")


def _load_case_names(spec, problem_cases) -> list[str]:
    """``gravity``, the problem-level load cases and the analysis' own, each once."""
    names = ["gravity"] + [c.name for c in problem_cases]
    for i, c in enumerate(spec.load_cases or []):
        if c.name in names:
            raise ProblemError(f"analysis.load_cases[{i}].name",
                               f"{c.name!r} is defined twice (problem-level load_cases, or "
                               f"the built-in 'gravity')")
        names.append(c.name)
    return names


def _check_static_limits(spec, names, n_mounts: int) -> None:
    for i, lim in enumerate(spec.static_limits):
        md = lim.max_deflection
        if md.x is None and md.y is None and md.z is None:
            raise ProblemError(f"analysis.static_limits[{i}].max_deflection",
                               "bounds nothing: give at least one of x, y, z")
        if lim.load_case not in names:
            raise ProblemError(f"analysis.static_limits[{i}].load_case",
                               f"unknown load case {lim.load_case!r}; known: {names}")
        for k in lim.mounts or []:
            if k > n_mounts:
                raise ProblemError(f"analysis.static_limits[{i}].mounts",
                                   f"mount {k} does not exist (mounts 1 to {n_mounts})")


def _check_ratios(spec, model, start) -> None:
    for i, r in enumerate(spec.ratios):
        for key in ("numerator", "denominator"):
            _index(model, getattr(r, key), f"analysis.ratios[{i}].{key}")
        if r.min is None and r.max is None:
            raise ProblemError(f"analysis.ratios[{i}]", "bounds nothing: give min, max or both")
        if start[model.parameters.index(r.denominator)] == 0:
            raise ProblemError(f"analysis.ratios[{i}].denominator",
                               f"{r.denominator!r} is 0 at the start design: the ratio is "
                               f"undefined there")
        if r.min is not None and r.max is not None and r.min > r.max:
            raise ProblemError(f"analysis.ratios[{i}].max", f"must be >= min ({r.min})")


def _check_windows(spec) -> None:
    """The mode windows and the natural-frequency bounds bound something, in order."""
    for i, m in enumerate(spec.modes):
        if m.min_hz is None and m.max_hz is None and m.min_energy_fraction is None:
            raise ProblemError(f"analysis.modes[{i}]", "bounds nothing: give min_hz, max_hz "
                                                       "or min_energy_fraction")
        if m.min_hz is not None and m.max_hz is not None and m.min_hz > m.max_hz:
            raise ProblemError(f"analysis.modes[{i}].max_hz", f"must be >= min_hz ({m.min_hz})")
    nf = spec.natural_frequencies_hz
    if nf is not None and nf.min is None and nf.max is None:
        raise ProblemError("analysis.natural_frequencies_hz", "bounds nothing: give min, max "
                                                              "or both")
    if nf is not None and nf.min is not None and nf.max is not None and nf.min > nf.max:
        raise ProblemError("analysis.natural_frequencies_hz.max", f"must be >= min ({nf.min})")


def _names(d) -> list[str]:
    """The parameters a design variable spec sets."""
    return [d.parameter] if isinstance(d.parameter, str) else list(d.parameter)


def _factors(d) -> list[float]:
    """Their factors (``parameters[i] = factors[i] * value``; 1 where not given)."""
    return list(d.factors) if d.factors is not None else [1.0] * len(_names(d))


def stiffest_static_warnings(problem, model) -> list[str]:
    """A warning where the static limits look infeasible: broken even by the stiffest
    design, every variable that sets only mount stiffness (positive factors) on its
    upper bound and the others at their start. Gravity sag and the deflection under a
    load case mostly fall as mounts stiffen, but not always (a mount's share of a load
    can grow), so this is a warning, not an error; it saves an optimisation that could
    only end infeasible. Empty without static limits or stiffness variables."""
    spec = problem.analysis
    if not spec.static_limits and spec.max_static_deflection is None:
        return []
    variables, stiff = [], False
    for d in spec.design:
        names, w = _names(d), _factors(d)
        up = all(re.search(r"\.stiffness\.[xyz]$", n) for n in names) and min(w) > 0
        stiff |= up
        variables.append((names, w, d.upper if up else d.start))
    if not stiff:
        return []
    dp = design_problem_of(problem, model)
    rows, ok = static_limit_check(model, parameter_values(model, variables), dp)
    bad = [r for r in rows if not r.ok and r.error is None]
    if ok or not bad:
        return []
    w = max(bad, key=lambda r: abs(r.deflection_m) / r.max_m)
    return [f"the static limits look infeasible: with every stiffness variable on its upper "
            f"bound (the other variables at their start), mount {w.mount} still deflects "
            f"{1e3 * abs(w.deflection_m):.3g} mm along {w.axis} under "
            f"'{w.load_case}' (limit {1e3 * w.max_m:.3g} mm; {len(bad)} of "
            f"{len(rows)} limits broken there)"]


def start_values(problem, model) -> np.ndarray:
    """The model's parameter values at the start design (each design variable's
    ``start``): the design the checks and the start's plausibility warnings are of."""
    return parameter_values(model, ((_names(d), _factors(d), d.start)
                                    for d in problem.analysis.design))


def parameter_values(model, variables) -> np.ndarray:
    """The model's parameter values with design variables set: ``variables`` holds
    ``(parameters, factors, value)`` of each (``parameters[i] = factors[i] * value``)."""
    values = np.array(model.values(), dtype=float)
    for names, factors, value in variables:
        for name, w in zip(names, factors, strict=True):
            values[model.parameters.index(name)] = w * value
    return values


def _check_start_stiffness(model, values, key: str) -> None:
    """The static limits (``key``) need ``K q = Q`` at the start design (``values``): its
    mount stiffness must hold the engine in every direction."""
    K = np.array(model.functions["K_mounts"](values), dtype=float)
    if not np.all(np.isfinite(K)):
        raise ProblemError(key, "the mount stiffness at the start design is not finite")
    free = free_dof(K)
    if free is not None:
        dof = model.dof_names[free]
        raise ProblemError(key, f"no static equilibrium at the start design: its mount "
                                f"stiffness matrix is singular, the engine floats free "
                                f"(mostly along {dof}); give the mounts stiffness in every "
                                f"direction at the start design (design starts, or the "
                                f"mounts' own values and layout)")
