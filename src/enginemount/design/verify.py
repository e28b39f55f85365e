"""Independent checks of a mount design, without the optimiser's discretisation.

* the multipliers on a speed grid four times denser than the design grid, by the
  adaptive Floquet engine (its own step count, at a requested accuracy);
* the objective by the analysis path (:func:`~enginemount.response.forced.
  forced_response`): by ``kind: response``'s own method (harmonic balance for hysteretic
  mounts, else collocation), and by shooting for viscous mounts (the second periodic
  method);
* the natural frequencies of the time-averaged system, if they are bounded;
* the static limits (every bounded mount deflection of every load case, by the static
  load of :mod:`enginemount.response.static` and the model's mount stiffness, as the NLP
  poses them) and the stiffness ratios, from the design's parameter values;
* the RMS of the total transmitted force and the objective per design speed, before and
  after, from ``kind: response``'s responses.

:mod:`enginemount.design.verdict` combines them into the verdict on an optimum.
"""

from __future__ import annotations

import numpy as np

from enginemount.design.modal import identified_modes
from enginemount.design.problem import DesignProblem, speed_weights, static_limits
from enginemount.design.verification import ModeRow, RatioRow, StabilityCheck, StaticRow
from enginemount.errors import ModelError
from enginemount.models.averaged import mean_matrices
from enginemount.models.averaged import natural_frequencies as averaged_natural_frequencies
from enginemount.monodromy.driver import floquet
from enginemount.response.forced import default_method, forced_response
from enginemount.response.static import static_equilibrium

__all__ = ["mode_window_check", "window_breaks", "added_speeds", "objective_value",
           "objective_of_forces", "design_responses", "response_method",
           "verification_speeds", "instability_factors", "floquet_results",
           "mean_mass_stiffness", "natural_frequencies", "static_limit_check", "ratio_check"]

#: Relative slack of the static and ratio checks (the NLP's own tolerance is 1e-8 on
#: rows scaled to O(1)).
STATIC_RTOL = 1e-6


def _at_speed(model, values, f):
    return model.parameters.at(values, "speed_hz", f)


def floquet_results(model, values, speeds_hz, accuracy: float = 1e-8) -> list:
    """The homogeneous system's :class:`~enginemount.monodromy.result.FloquetResult`
    per speed (what :func:`forced_response` computes with each response), to share
    between several responses of one design."""
    return [floquet(model.system(_at_speed(model, values, f)), accuracy=accuracy)
            for f in speeds_hz]


def response_method(model, values, problem: DesignProblem) -> tuple[str, dict]:
    """``(method, options)`` of ``kind: response`` on a design: harmonic balance where a
    mount is hysteretic (with the problem's ``harmonics``, default adaptive), else
    collocation, each with that kind's defaults (those of :func:`forced_response`)."""
    mounts = model.parameters.describe(np.asarray(values, float)).mount_list()
    method = default_method(mounts)
    if method == "harmonic_balance":
        return method, {"harmonics": problem.harmonics}
    return method, {}


def objective_of_forces(forces, problem: DesignProblem) -> float:
    """One speed's objective (N^2 or N) from its transmitted forces
    (:class:`~enginemount.response.transmitted.TransmittedForces`), as the NLP poses it:
    of the dynamic part (orders > 0) of the forces, unless the objective includes the
    static part (order 0, ``include_static``)."""
    L2 = problem.moment_length**2
    static = problem.include_static
    if problem.objective == "total_mean_square":
        F, Mo = (forces.total_force, forces.total_moment) if static \
            else forces.dynamic_total()
        return float(np.mean((F**2).sum(0)) + np.mean((Mo**2).sum(0)) / L2)
    if problem.objective == "order_mean_square":
        orders = (0, *problem.orders) if static else problem.orders
        return (_order_mean_square(forces.total_force, orders, problem.revolutions)
                + _order_mean_square(forces.total_moment, orders, problem.revolutions) / L2)
    fm = forces.mount_force if static else forces.mount_force_dynamic
    return float(np.sqrt(np.mean(fm**2, axis=-1)).sum())


def design_responses(model, values, problem: DesignProblem, method: str | None = None,
                     accuracy: float = 1e-8, floquets=None, estimate: bool = False) -> list:
    """The :class:`~enginemount.response.forced.ResponseResult` per design speed.

    ``method`` None: what ``kind: response`` gives (:func:`response_method`), the
    summary's objectives and forces; ``"shooting"`` the second periodic method.
    ``accuracy`` that of the multipliers (verdicts) and of an adaptive harmonic balance
    (1e-8: ``kind: response``'s default); ``floquets`` the multipliers per design speed
    if already computed (:func:`floquet_results`); ``estimate`` each time-domain
    response's error estimate (a second, coarser solution that the objective does not
    use: False gives the same values for less work).
    """
    if method is None:
        method, options = response_method(model, values, problem)
    else:
        options = {}
    if method != "harmonic_balance" and not estimate:
        options["estimate"] = False
    fls = [None] * len(problem.speeds_hz) if floquets is None else floquets
    return [forced_response(model, _at_speed(model, values, f), method,
                            revolutions=problem.revolutions, accuracy=accuracy,
                            floquet_result=fl, **options)
            for f, fl in zip(problem.speeds_hz, fls, strict=True)]


def objective_value(model, values, problem: DesignProblem, method: str | None = None,
                    accuracy: float = 1e-8, floquets=None, estimate: bool = False) -> float:
    """The design objective at parameter values by the analysis path: the weighted sum
    over the design speeds of :func:`objective_of_forces` of :func:`design_responses`
    (``method`` None: ``kind: response``'s; ``"shooting"``: the second periodic
    method, which verifies the optimiser's collocation)."""
    rs = design_responses(model, values, problem, method, accuracy, floquets, estimate)
    terms = [objective_of_forces(r.forces, problem) for r in rs]
    return float(speed_weights(problem) @ np.array(terms))


def _order_mean_square(x: np.ndarray, orders, revolutions: int = 1) -> float:
    """Mean square of the components of ``x`` (3, samples over ``revolutions``
    revolutions, uniform) at the engine ``orders``: ``sum 2 |c_k|^2`` with ``c_k`` the
    discrete Fourier coefficient of order ``k`` (``c_0^2`` for order 0, the mean)."""
    c = np.fft.rfft(x, axis=-1) / x.shape[-1]
    return float(sum((2 if k else 1) * (np.abs(c[:, int(round(k * revolutions))]) ** 2).sum()
                     for k in orders))


def added_speeds(check: StabilityCheck, rho_max: float, present, most: int = 3) -> list:
    """The outer loop's new constraint speeds: the local maxima of the check's
    instability factor ``j`` that violate ``rho_max`` (beyond the error estimate), worst
    first, at most ``most``, skipping speeds already in ``present``."""
    sp, j, err = (np.asarray(a, dtype=float) for a in (
        check.speeds_hz, check.instability_factor, check.error_estimate))
    bad = j > rho_max + err + 1e-9
    cand = []
    for i in np.flatnonzero(bad):
        left = j[i - 1] if i > 0 else -np.inf
        right = j[i + 1] if i + 1 < j.size else -np.inf
        if j[i] >= left and j[i] >= right:
            cand.append(i)
    cand.sort(key=lambda i: -j[i])
    have = np.asarray(present, dtype=float)
    out = []
    for i in cand:
        if have.size and np.min(np.abs(have - sp[i])) < 1e-9 * max(1.0, sp[i]):
            continue
        out.append(float(sp[i]))
        if len(out) == most:
            break
    return out


def verification_speeds(problem: DesignProblem) -> np.ndarray:
    """The design grid four times denser (the grid itself if it has one speed), Hz."""
    sp = np.asarray(problem.speeds_hz, dtype=float)
    return np.linspace(sp.min(), sp.max(), 4 * (sp.size - 1) + 1) if sp.size > 1 else sp


def instability_factors(model, values, speeds_hz, accuracy: float = 1e-9):
    """``(j, error_estimate)`` per speed, each shape (s,): the largest multiplier modulus
    by the adaptive Floquet engine at ``accuracy``, and its error estimate."""
    j, err = [], []
    for f in speeds_hz:
        r = floquet(model.system(_at_speed(model, values, f)), accuracy=accuracy)
        j.append(r.instability_factor)
        err.append(r.error_estimate)
    return np.array(j), np.array(err)


def mean_mass_stiffness(model, values, speed_hz: float):
    """``(M_bar, K_bar)`` at ``speed_hz`` (:func:`~enginemount.models.averaged.
    mean_matrices`: the time-averaged system of the checks below; computed once per
    design and passed to each as ``mean``)."""
    return mean_matrices(model, _at_speed(model, values, speed_hz))


def natural_frequencies(model, values, speed_hz: float, mean=None) -> np.ndarray:
    """Undamped natural frequencies, Hz, of the time-averaged system (or ``mean``:
    :func:`mean_mass_stiffness`'s at ``speed_hz``) at ``speed_hz``, ascending; a
    negative eigenvalue (the engine not held) counts as 0 Hz."""
    M, K = mean if mean is not None else mean_mass_stiffness(model, values, speed_hz)
    return np.maximum(averaged_natural_frequencies(M, K), 0.0)


def window_breaks(window, frequency_hz: float, fraction: float) -> tuple[bool, bool]:
    """Whether a mode of ``frequency_hz`` and kinetic-energy ``fraction`` breaks the
    frequency bounds of a :class:`~enginemount.design.problem.ModeWindow`, and its
    ``min_fraction`` (1e-6 slack, relative on the frequency, absolute on the fraction)."""
    w = window
    # written as "not inside", so that a NaN breaks the window
    freq = not ((w.min_hz is None or frequency_hz >= w.min_hz * (1 - 1e-6))
                and (w.max_hz is None or frequency_hz <= w.max_hz * (1 + 1e-6)))
    frac = not (w.min_fraction is None or fraction >= w.min_fraction - 1e-6)
    return freq, frac


def mode_window_check(model, values, problem: DesignProblem,
                      mean=None) -> tuple[list, bool]:
    """The dominant mode of each window's DOF (largest kinetic-energy fraction, mean M
    and K over 256 samples of a revolution at the lowest speed): a list of
    :class:`~enginemount.design.result.ModeRow` and whether all hold, within 1e-6
    (relative on the frequency, absolute on the fraction: the NLP's mean M and K sample
    24 angles and these 256, and Ipopt meets a bound to its tolerance, ~1e-8). ``mean``:
    :func:`mean_mass_stiffness` at the lowest speed, if already computed."""
    f_low = min(problem.speeds_hz)
    M, K = mean if mean is not None else mean_mass_stiffness(model, values, f_low)
    wins = problem.mode_windows
    lam, e = identified_modes(K, M, [w.dof for w in wins])
    rows, ok_all = [], True
    for w, li, ei in zip(wins, lam, e, strict=True):
        f = float(np.sqrt(max(li, 0.0)) / (2 * np.pi))
        ok = not any(window_breaks(w, f, float(ei)))
        ok_all &= ok
        rows.append(ModeRow(w.mode, f, float(ei), bool(ok)))
    return rows, ok_all


def static_limit_check(model, values, problem: DesignProblem,
                       mean=None) -> tuple[list, bool]:
    """Every bounded static deflection of a design.

    Parameters
    ----------
    model : EngineModel
    values : ndarray
        The design's parameter values.
    problem : DesignProblem
        Its ``max_static_deflection`` and ``static_limits``.
    mean : tuple, optional
        :func:`mean_mass_stiffness` at the lowest design speed, if already computed (the
        mean mass of the g-load cases).

    Returns
    -------
    rows : list of StaticRow
        One per bounded deflection (mount numbered from 1), or one with ``ok`` False and
        ``error`` for a load case without an equilibrium (the
        :class:`~enginemount.errors.ModelError`'s text).
    ok : bool
        Whether all hold (within :data:`STATIC_RTOL` relative).

    Notes
    -----
    The equilibrium is :func:`enginemount.response.static.static_equilibrium`'s linear
    one (``on_curves=False``: ``K q = Q`` by numpy) with the model's mount stiffness,
    mass and gravity load of these parameters at the lowest design speed, as the NLP
    poses it: a second code path to the NLP's symbolic rows. On mounts with
    force-deflection curves that stiffness is their tangent at the operating point, as in
    the NLP; the equilibrium on the curves themselves is ``kind: static``'s.
    """
    limits = static_limits(problem)
    if not limits:
        return [], True
    f_low = float(min(problem.speeds_hz))
    v = _at_speed(model, values, f_low)
    K = np.array(model.functions["K_mounts"](v), dtype=float)
    F_s = np.array(model.functions["F_static"](v), dtype=float).ravel()
    M_bar = (mean if mean is not None else mean_mass_stiffness(model, values, f_low))[0]
    mounts = model.parameters.describe(v).mount_list()
    rows, ok_all = [], True
    for lim in limits:
        try:
            eq = static_equilibrium(lim.case, K, F_s, M_bar, mounts, on_curves=False)
        except ModelError as exc:
            rows.append(StaticRow(lim.case.name, False, error=str(exc)))
            ok_all = False
            continue
        chosen = range(len(mounts)) if lim.mounts is None else lim.mounts
        for k in chosen:
            for ax, dmax in enumerate(lim.max_m):
                if dmax is None:
                    continue
                d = float(eq.deflection[k, ax])
                ok = abs(d) <= dmax * (1 + STATIC_RTOL)
                ok_all &= ok
                rows.append(StaticRow(lim.case.name, bool(ok), k + 1, "xyz"[ax], d,
                                      float(dmax)))
    return rows, ok_all


def ratio_check(model, values, problem: DesignProblem) -> tuple[list, bool]:
    """Every bounded parameter ratio of a design.

    Parameters
    ----------
    model : EngineModel
    values : ndarray
        The design's parameter values.
    problem : DesignProblem
        Its ``ratios``.

    Returns
    -------
    rows : list of RatioRow
        One per ratio (``min``, ``max`` None where free).
    ok : bool
        Whether all hold (within :data:`STATIC_RTOL` relative).
    """
    rows, ok_all = [], True
    v = np.asarray(values, dtype=float)
    index = model.parameters.index
    for r in problem.ratios:
        q = float(v[index(r.numerator)] / v[index(r.denominator)])
        ok = ((r.lower is None or q >= r.lower - STATIC_RTOL * abs(r.lower))
              and (r.upper is None or q <= r.upper + STATIC_RTOL * abs(r.upper)))
        ok_all &= ok
        rows.append(RatioRow(r.numerator, r.denominator, q, r.lower, r.upper, bool(ok)))
    return rows, ok_all
