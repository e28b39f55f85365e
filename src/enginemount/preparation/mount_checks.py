"""The mounts under the problem's static load cases and under the forced response:
their loads for the report, and the warnings of a mount that unloads, goes into tension
or runs out of travel (``docs/mounts.md``, "Travel limits and unloading").

- **Load cases**: the problem-level ``load_cases`` and those of the analysis
  (``static``, ``optimize``), each solved on the mounts by
  :func:`~enginemount.response.static.static_equilibrium` (on their curves where they
  have them), beside gravity alone.
- **Unloading and tension**: a mount that gravity alone loads in compression along e3
  (the force it transmits to its support points down, ``f_z < 0``) *unloads* in a load
  case when that force falls below :data:`UNLOAD_FRACTION` of its gravity load, and
  goes *into tension* when it changes sign. Elastomer mounts are built to carry
  compression: in tension a bonded mount may tear, an unbonded one lifts off.
- **Travel**: ``mounts[i].travel`` gives per axis a length (either way) or
  ``[lower, upper]``, m. A static deflection outside it is warned per load case; in a
  forced response, the static deflection at the operating point (gravity alone without
  one) plus the response's deflection over the period, at every speed: its largest and
  smallest (the response is about the static equilibrium; its mean, order 0, holds what
  the operating point does not balance, and is part of the deflection).
"""

from __future__ import annotations

import numpy as np

from enginemount.errors import ModelError
from enginemount.models.averaged import mean_matrices
from enginemount.plant.mounts import mount_element
from enginemount.problem.mounting import travel_limits
from enginemount.problem.units import shown, speed_unit
from enginemount.response.static import LoadCase, load_case, static_equilibrium

__all__ = ["UNLOAD_FRACTION", "UNCHECKED_TRAVEL_M", "load_case_equilibria", "mount_loads",
           "static_mount_warnings", "dynamic_travel_warnings", "mount_names", "mount_summary",
           "mount_result_warnings"]

#: A compressed mount whose load falls below this share of its gravity load unloads.
UNLOAD_FRACTION = 0.2

#: A static deflection beyond this (m) along an axis without a ``travel`` is warned:
#: elastomer and hydraulic engine mounts and torque rods meet their snubbers within
#: about 5 to 20 mm, so a larger deflection is a mount that would snub, or a stiffness
#: typed in the wrong unit.
UNCHECKED_TRAVEL_M = 0.02


def mount_names(problem, count: int) -> list[str]:
    """How warnings name the mounts: their key paths (``mounts[1]``), or the four mounts
    of a ``symmetric`` block by corner."""
    if isinstance(problem.source.get("mounts"), dict):
        return [f"mounts.symmetric ({c})" for c in ("+x+y", "+x-y", "-x+y", "-x-y")][:count]
    return [f"mounts[{i}]" for i in range(count)]


def _cases(problem) -> list:
    specs = list(problem.load_cases)
    own = getattr(problem.analysis, "load_cases", None) or ()
    names = {c.name for c in specs}
    return specs + [c for c in own if c.name not in names]


def load_case_equilibria(problem, model, values) -> tuple:
    """``(gravity, cases)``: the equilibrium under gravity alone (None without gravity)
    and those of the problem's and the analysis' load cases, at parameter ``values``.
    A load case whose equilibrium cannot be found is left out (the analyses that need it
    say why)."""
    from enginemount.models.gas import has_gas, mean_gas_torque  # CasADi's, already loaded

    M_bar, _ = mean_matrices(model, values)
    K = np.array(model.functions["K_mounts"](values), dtype=float)
    F_s = np.array(model.functions["F_static"](values), dtype=float).ravel()
    plant = model.parameters.describe(values)
    mounts = plant.mount_list()
    gas = mean_gas_torque(plant) if has_gas(plant) else 0.0

    def solve(case):
        try:
            return static_equilibrium(case, K, F_s, M_bar, mounts)
        except ModelError:
            return None
    gravity = solve(LoadCase("gravity")) if np.abs(F_s).max() > 0 else None
    cases = [solve(load_case(c, gas)) for c in _cases(problem)]
    return gravity, [e for e in cases if e is not None]


def mount_loads(problem, model, values) -> dict:
    """The summary block ``mount_loads``: per load case (gravity alone first, unless a
    load case of the problem is named so) each mount's static force and deflection, and
    the mounts' travel limits."""
    gravity, cases = load_case_equilibria(problem, model, values)
    if gravity is not None and "gravity" not in {e.case.name for e in cases}:
        cases = [gravity, *cases]
    out = {"load_cases": [{"name": e.case.name, "drive_torque_Nm": e.case.drive_torque_Nm}
                          | ({"gear_ratio": e.case.gear_ratio,
                              "output_torque_Nm": e.case.reaction_torque_Nm}
                             if e.case.gear_ratio != 1 else {})
                          | {"force_N": e.force, "deflection_m": e.deflection} for e in cases],
           "mounts": mount_names(problem, len(model.parameters.describe(values).mount_list())),
           "units": {"force_N": "N, transmitted to the support, [mount][axis]",
                     "deflection_m": "m, [mount][axis]"}}
    travel = travel_limits(problem.source)
    if travel:
        out["travel_m"] = [None if t is None else [None if a is None else list(a) for a in t]
                           for t in travel]
    return out


def _mm(x: float) -> str:
    return f"{1e3 * x:.3g} mm"


def _limit(t) -> str:
    lo, hi = t
    return f"+-{_mm(hi)}" if lo == -hi else f"{_mm(lo)} to +{_mm(hi)}"


def static_mount_warnings(problem, model, values) -> list[str]:
    """Unloading, tension and travel of every mount in every load case (module
    docstring)."""
    gravity, cases = load_case_equilibria(problem, model, values)
    names = mount_names(problem, len(model.parameters.describe(values).mount_list()))
    out = []
    for e in cases:
        if gravity is not None and e.case.gravity:
            out += _unloading(names, gravity, e)
    travel = travel_limits(problem.source)
    for e in ([gravity] if gravity is not None else []) + cases:
        for i, limits in enumerate(travel):
            for a, t in enumerate(limits or ()):
                d = e.deflection[i, a]
                if t is not None and not t[0] <= d <= t[1]:
                    out.append(f"{names[i]} deflects {_mm(d)} along {'xyz'[a]} in load case "
                               f"{e.case.name!r}, beyond its travel ({_limit(t)}): it would "
                               f"run into its snubber; stiffen it, move it, or give it more "
                               f"travel")
    for e in cases:         # gravity alone has its own sag check (plausibility.py)
        out += _unchecked_travel(names, travel, e)
    return list(dict.fromkeys(out))


def _unchecked_travel(names, travel, e) -> list[str]:
    """Deflections beyond :data:`UNCHECKED_TRAVEL_M` along axes without a travel: the
    largest such axis of each mount."""
    out = []
    for i, name in enumerate(names):
        limits = (travel[i] if i < len(travel) else None) or (None, None, None)
        free = [a for a in range(3) if limits[a] is None
                and abs(e.deflection[i, a]) > UNCHECKED_TRAVEL_M]
        if free:
            a = max(free, key=lambda k: abs(e.deflection[i, k]))
            key = "mounts.symmetric.travel" if name.startswith("mounts.symmetric") else \
                f"{name}.travel"
            d = 1e3 * e.deflection[i, a]
            out.append(f"{name} deflects {d:.4g} mm along {'xyz'[a]} in load case "
                       f"{e.case.name!r}, more than the {_mm(UNCHECKED_TRAVEL_M)} within "
                       f"which engine mounts and torque rods meet their snubbers, and no "
                       f"travel is given: give {key} to check it against the mount's own, "
                       f"or stiffen it (is its stiffness in the unit meant?)")
    return out


def _unloading(names, gravity, e) -> list[str]:
    out = []
    for i, (g, f) in enumerate(zip(gravity.force[:, 2], e.force[:, 2], strict=True)):
        if not g < 0:
            continue            # not loaded in compression by gravity
        share = f / g
        if share < 0:
            out.append(f"{names[i]} goes into tension in load case {e.case.name!r}: "
                       f"{f:.4g} N pulling on its support along z, against {-g:.4g} N in "
                       f"compression under gravity alone; an elastomer mount may tear or lift "
                       f"off: move the mounts apart along the load, or stiffen the others")
        elif share < UNLOAD_FRACTION:
            out.append(f"{names[i]} unloads in load case {e.case.name!r}: {-f:.4g} N in "
                       f"compression along z, {100 * share:.3g} % of its {-g:.4g} N under "
                       f"gravity alone (below {100 * UNLOAD_FRACTION:g} %); under vibration "
                       f"it may lift off")
    return out


def dynamic_travel_warnings(problem, model, responses) -> list[str]:
    """Static (at the operating point) plus dynamic deflection of every mount with a
    travel limit against it, over every forced response given (module docstring)."""
    travel = travel_limits(problem.source)
    if not travel or not responses:
        return []
    plant = model.parameters.describe(model.values())
    elements = [mount_element(m) for m in plant.mount_list()]
    state = getattr(model, "operating_point", None) or {}
    if "q" in state:            # the equilibrium the mounts are linearised at
        q0 = np.asarray(state["q"], dtype=float)
        static = np.array([np.asarray(el.T(), dtype=float) @ q0 for el in elements])
    else:                       # gravity alone
        static = np.asarray(responses[0].static_deflection, dtype=float)
    names = mount_names(problem, len(elements))
    unit = speed_unit(problem.source)
    out = {}
    for r in responses:
        q = np.asarray(r.response.q, dtype=float)       # about the static deflection
        for i, limits in enumerate(travel):
            if limits is None:
                continue
            d = np.asarray(elements[i].T(), dtype=float) @ q          # (3, samples)
            for a, t in enumerate(limits):
                if t is None:
                    continue
                top, low = static[i, a] + d[a].max(), static[i, a] + d[a].min()
                key = (i, a)
                if (top > t[1] or low < t[0]) and key not in out:
                    out[key] = (f"{names[i]} along {'xyz'[a]}: static {_mm(static[i, a])} "
                                f"with the response reaches {_mm(low)} to "
                                f"{_mm(top)} at {shown(r.speed_hz, unit, 'Hz')}, beyond its "
                                f"travel ({_limit(t)}): it would run into its snubber")
    return list(out.values())


def mount_summary(problem, model, values=None) -> dict:
    """``{"mount_loads": ...}`` of an engine problem (:func:`mount_loads` at ``values``,
    the run's design), ``{}`` for the SDOF equation or mounts that hold no equilibrium."""
    if problem.sdof is not None:
        return {}
    values = model.values() if values is None else values
    try:
        return {"mount_loads": mount_loads(problem, model, values)}
    except (ModelError, np.linalg.LinAlgError):
        return {}


def mount_result_warnings(problem, model, result) -> list[str]:
    """The travel warnings of a result's forced responses (static plus dynamic)."""
    if problem.sdof is not None:
        return []
    return dynamic_travel_warnings(problem, model, result.forced_responses())
