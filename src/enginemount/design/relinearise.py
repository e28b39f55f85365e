"""Optimising mounts whose linear model depends on the design: re-linearise at the optimum.

The model of a problem with elastomer mounts is made at its nominal parameters
(:mod:`enginemount.response.operating`): the tangent of each force-deflection curve at
the operating point, and the frequency ``f_r`` of each hysteretic spring's time-domain
stand-in ``c_eq = k eta / (2 pi f_r)``. Both are data from then on, so the optimiser
works on the model of its *start* design. Its optimum, written into ``optimized.yaml``,
is a problem whose model is made at the optimum: its own operating point, tangents and
``f_r``, hence other dashpots. Without more, re-running ``optimized.yaml`` gave another
objective and other multipliers than the summary (a new user's generator set: 33183 N²
claimed, 32518 N² on re-running; a curve mount's tangent 209053 against 208377 N/m).

So the optimum is re-linearised: the model is made again at the optimum, and if its
operating state (every tangent stiffness and ``f_r``) differs from the model the optimum
was found on by more than :data:`STATE_RTOL` relative, the NLP is solved again on the new
model from the optimum (one start, no LTI pre-solve), verified on that model, up to
:data:`MAX_RELINEARISATIONS` times. The result is then that of the model
``optimized.yaml`` describes, and its start-design fields (objective, multipliers, forces)
stay those of the first model, the model of the problem file.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from enginemount.design.checks import start_values
from enginemount.design.verify import instability_factors

__all__ = ["MAX_RELINEARISATIONS", "STATE_RTOL", "operating_state", "relinearised"]

#: Most re-solves at a re-linearised optimum.
MAX_RELINEARISATIONS = 4
#: Tangents and stand-in frequencies that agree this closely (relative) are the same.
STATE_RTOL = 1e-6


def operating_state(model, plant) -> np.ndarray:
    """What the model of ``plant`` holds fixed as data: the tangent stiffness (N/m) of
    every curve axis and the stand-in frequency (Hz) of every elastomer axis, flat (empty
    without elastomer mounts). The stiffness of an axis without a curve is a parameter,
    a design variable maybe, and is left out."""
    state = getattr(model, "operating_point", None) or {}
    mounts = plant.mount_list()
    out = []
    for m in state.get("mounts", ()):
        curves = getattr(mounts[m["index"]], "curves", (None, None, None))
        out += [k for k, c in zip(m["stiffness_N_per_m"], curves, strict=True)
                if c is not None]
        out += list(m["standin_hz"])
    return np.array(out, dtype=float)


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= STATE_RTOL * np.maximum(
        np.abs(a), np.abs(b))))


def relinearised(problem, model, result, dp, solve, model_at):
    """``(result, model, count)``: ``result`` (of ``solve(model, dp)``) re-solved on the
    model made at its optimum until that model's operating state holds still (module
    docstring); ``count`` re-solves were made (0: the model of the optimum is the model
    it was found on, always so without elastomer mounts). Where a re-solve fails, the
    last verified optimum is kept, with the model it was found on, and the message says
    so.

    ``model_at(optimum)`` is the model the problem describes with the optimum written
    into it (its ``optimized.yaml``: its own operating point, tangents and stand-in
    frequencies); the kind makes it (:mod:`enginemount.analyses.optimize`), as it writes
    that file.
    """
    plant = problem.plant
    if not operating_state(model, plant).size:
        return result, model, 0
    first_model = model
    runs, models, settled = [result], [model], False
    while result.success:
        again = model_at(result.optimum)
        if _same(operating_state(again, plant), operating_state(model, plant)):
            settled = True
            break
        if len(runs) > MAX_RELINEARISATIONS:
            break
        model = again
        dp = replace(dp, starts=1, lti_presolve=False,
                     design=tuple(replace(v, start=float(x))
                                  for v, x in zip(dp.design, result.optimum, strict=True)))
        result = solve(model, dp)
        runs.append(result)
        models.append(model)
    count = len(runs) - 1
    if count == 0:
        return result, model, 0
    keep = len(runs) - 1
    if not runs[-1].success and runs[0].success:
        keep = max(k for k, r in enumerate(runs) if r.success)
    note = _note(runs, count, settled)
    return _merged(runs, keep, start_values(problem, first_model), first_model, note), \
        models[keep], count


def _note(runs, count: int, settled: bool) -> str:
    """What the message adds about the re-linearisation."""
    note = f"; re-linearised at the optimum {count} time(s)"
    if not runs[-1].success and runs[0].success:
        note += (f", and the re-solve on the model made at this optimum failed "
                 f"({runs[-1].solver_status}): this optimum and its verification are of "
                 f"the model it was found on, which optimized.yaml's differs from")
    elif runs[-1].success and not settled:
        note += (f", and its mounts' operating state still moved (more than {STATE_RTOL:g} "
                 f"relative) after the last: optimized.yaml's model differs slightly")
    return note


def _merged(runs, keep, start, first_model, note):
    """Run ``keep`` with the start design's fields of the first run (on its own model,
    ``start`` its parameter values; its multipliers recomputed on the kept run's
    verification grid where that differs) and the counters of every run."""
    first, result = runs[0], runs[keep]
    ver, j_start = result.verification, first.j_initial_verified
    if ver is not None and first.verification is not None:
        if not np.array_equal(ver.speeds_hz, first.verification.speeds_hz):
            j_start, _ = instability_factors(first_model, start, ver.speeds_hz,
                                             first.accuracy)
        ver = replace(ver, instability_factor_initial_design=j_start,
                      objective_optimizer_initial=first.verification.objective_optimizer_initial)
    solves = list(first.history_solves)
    for k, r in enumerate(runs[1:], start=1):
        solves += [(f"re-linearised {k}: {label}", n) for label, n in r.history_solves]
    return replace(
        result, start=first.start, objective_initial=first.objective_initial,
        objective_by_speed_initial=first.objective_by_speed_initial,
        j_initial=first.j_initial, j_initial_verified=j_start,
        total_force_rms_initial=first.total_force_rms_initial, verification=ver,
        iterations=sum(r.iterations for r in runs),
        wall_time_s=sum(r.wall_time_s for r in runs),
        objective_evaluations=sum(r.objective_evaluations for r in runs),
        evaluations=sum((r.evaluations for r in runs[1:]), runs[0].evaluations),
        history=sum((r.history for r in runs), ()),
        lti=first.lti, local_optima=first.local_optima, search=first.search,
        history_solves=tuple(solves),
        message=result.message + note)
