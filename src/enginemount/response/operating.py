"""The mounts as every linear analysis sees them: linearised at the operating point,
with a time-domain stand-in for their hysteretic damping (``docs/mounts.md``).

1. **Operating point.** The mounts with a force-deflection curve are linearised at the
   equilibrium of one load case (``operating_point``, default gravity alone), solved on
   the curves by :func:`~enginemount.response.static.static_equilibrium`: the tangent
   stiffness ``dF/dd`` at each axis's equilibrium deflection replaces its stiffness.
2. **Stand-in.** Floquet stability, time histories and the optimiser work in the time
   domain, where a hysteretic spring ``k (1 + i eta)`` has no exact counterpart. When
   some mount is hysteretic, every axis of every elastomer mount gets the equivalent
   viscous dashpot ``c = k'(f_r) eta(f_r) / (2 pi f_r)``, which dissipates per cycle
   what the hysteretic spring does at ``f_r``: the frequency of the rigid-body mode
   (undamped, mass matrix averaged over a revolution, linearised mounts) in which that
   spring stores the largest share of the mode's strain energy. Below ``f_r`` the
   dashpot under-damps, above it over-damps. The time-domain stiffness stays the static
   (or tangent) one. The forced response by harmonic balance takes the stand-in out
   again and uses the complex stiffness.

Both are made once from the nominal parameters, before any analysis: the tangent
stiffness and ``f_r`` are data from then on, while ``c_eq`` is an expression of the
mount's ``stiffness`` and ``loss_factor`` parameters.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from enginemount.errors import ModelError
from enginemount.models.averaged import mean_matrices
from enginemount.plant.engine import Plant, Stiffness3
from enginemount.plant.mounts import mount_element
from enginemount.response.static import LoadCase, static_equilibrium

__all__ = ["needs_preparation", "prepare_mounts", "standin_frequencies"]


def _elastomers(plant: Plant):
    return [(i, m) for i, m in enumerate(plant.mount_list()) if hasattr(m, "curves")]


def needs_preparation(plant: Plant) -> bool:
    """Whether some mount has a curve or a hysteretic part."""
    return any(m.nonlinear or m.hysteretic for _, m in _elastomers(plant))


def standin_frequencies(M: np.ndarray, K: np.ndarray, mounts) -> dict:
    """``{(mount index, axis): f_r}``, Hz, for every axis of every elastomer mount: the
    rigid-body mode in which that axis's spring stores the largest share of the strain
    energy."""
    from scipy.linalg import eigh  # scipy only where hysteretic mounts are

    lam, phi = eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
    if lam.min() <= 0:
        raise ValueError("a rigid-body mode has no positive stiffness")
    f = np.sqrt(lam) / (2 * np.pi)
    energy = np.einsum("ir,ij,jr->r", phi, K, phi)
    out = {}
    for i, el in enumerate(mounts):
        if not hasattr(el, "standin_hz"):
            continue
        T = np.asarray(el.T(), dtype=float)
        k = np.array([float(x) for x in el.stiffness.as_list()])
        for a in range(3):
            share = k[a] * (T[a] @ phi) ** 2 / energy
            out[(i, a)] = float(f[int(np.argmax(share))])
    return out


def prepare_mounts(plant: Plant, model, case: LoadCase | None = None):
    """The plant with its mounts linearised at ``case`` and their stand-in dashpots.

    Parameters
    ----------
    plant : Plant
        Numeric, as read (curve axes at their tangent at 0).
    model : EngineModel
        Built from ``plant`` (for ``F_static``, ``K_mounts`` and the mean ``M``, ``K``).
    case : LoadCase, optional
        The operating point (default: gravity alone).

    Returns
    -------
    plant : Plant
    notes : tuple of str
        The warnings the run prints (the stand-in is an approximation).
    state : dict
        ``load_case``, ``q`` and per mount the tangent stiffness and stand-in dashpots,
        for the summary.
    """
    case = case or LoadCase("gravity")
    values = model.values()
    mounts = list(model.parameters.describe(values).mount_list())
    M_bar, K_bar = mean_matrices(model, values)
    K_old = np.array(model.functions["K_mounts"](values), dtype=float)
    state = {"load_case": case.name}
    if any(getattr(m, "nonlinear", False) for m in mounts):
        F_s = np.array(model.functions["F_static"](values), dtype=float).ravel()
        eq = static_equilibrium(case, K_old, F_s, M_bar, mounts)
        state["q"] = eq.q
        for i, m in enumerate(mounts):
            if getattr(m, "nonlinear", False):
                mounts[i] = replace(m, stiffness=Stiffness3(*m.tangent(eq.deflection[i])))
    K_new = sum(np.asarray(mount_element(m).K(), dtype=float) for m in mounts)
    notes = []
    if any(getattr(m, "hysteretic", False) for m in mounts):
        try:
            fr = standin_frequencies(M_bar, K_bar - K_old + K_new, mounts)
        except ValueError as exc:
            raise ModelError(f"no time-domain stand-in for the hysteretic mounts: {exc}") \
                from None
        parts = []
        for i, m in enumerate(mounts):
            if not hasattr(m, "standin_hz"):
                continue
            mounts[i] = replace(m, standin_hz=tuple(fr[(i, a)] for a in range(3)))
            c = [float(x) for x in mounts[i].equivalent_damping()]
            if any(c):
                parts.append(f"mounts[{i}] " + ", ".join(
                    f"{'xyz'[a]} {c[a]:.4g} N s/m at {fr[(i, a)]:.3g} Hz" for a in range(3)
                    if c[a] > 0))
        notes.append("hysteretic mounts (loss factor or dynamic tables) enter the "
                     "time-domain analyses (Floquet stability, time histories, the "
                     "optimiser, and the multipliers of a forced response) as equivalent "
                     "viscous dampers c = k eta / (2 pi f_r) at each spring's rigid-body "
                     "mode f_r, with the static stiffness: " + "; ".join(parts)
                     + " (the forced response by harmonic balance uses k (1 + i eta))")
    state["mounts"] = [{"index": i, "stiffness_N_per_m": [float(x) for x in
                                                         m.stiffness.as_list()],
                        "standin_hz": list(m.standin_hz),
                        "equivalent_damping_N_s_per_m": [float(x) for x in
                                                         m.equivalent_damping()]}
                       for i, m in enumerate(mounts) if hasattr(m, "curves")]
    return replace(plant, mounts=tuple(mounts)), tuple(notes), state
