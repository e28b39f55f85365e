"""Exact first derivatives of the outputs with respect to every parameter at once.

- **j at a speed.** ``j = max_i |b_i|`` of the monodromy ``X``. For a simple multiplier
  ``b`` with right and left eigenvectors ``v``, ``u`` (``X v = b v``, ``u^H X = b u^H``),
  ``d b = u^H dX v / (u^H v)`` and ``d|b| = Re(conj(b) d b) / |b|``, a linear function
  ``<G, dX>`` of ``dX`` (:func:`~enginemount.design.symbolic.moduli_jacobian`'s ``G``);
  its derivative with respect to all parameters is one reverse sweep through the
  Gauss-Legendre graph of ``X`` (:func:`~enginemount.uncertainty.graphs.
  monodromy_functions`), with 1.5 times the steps the adaptive Floquet engine needs
  (order 16, as the design NLP). ``j`` is the largest of several moduli where they
  coincide (beyond a complex pair, whose moduli are one): where two multipliers
  collide, ``j`` is the maximum of smooth functions and has a derivative only where
  theirs agree. So the derivative of every multiplier of largest modulus is taken, and
  where they differ (relatively, by more than :data:`AGREE`) the derivative of j is not
  defined: NaN, with a note. A defective multiplier (the edge of a tongue: ``u^H v``
  vanishes, condition above :data:`DEFECTIVE`) has no derivative either.
- **Modes.** ``d lambda_i = phi_i^T (dK - lambda_i dM) phi_i`` and the kinetic-energy
  fractions' derivatives of :func:`~enginemount.design.modal.merged_derivatives`, with
  ``dM_bar``, ``dK_bar`` from CasADi; ``f = sqrt(lambda) / 2 pi``. A mode within 1e-9
  (relatively) of another has no derivative of its shape.
- **Static deflections, forces.** The Jacobians of the graphs of
  :mod:`~enginemount.uncertainty.graphs`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from enginemount.design.modal import merged_derivatives
from enginemount.design.symbolic import eig_sorted
from enginemount.monodromy.driver import floquet
from enginemount.uncertainty.graphs import (
    force_function,
    mean_matrices_function,
    monodromy_functions,
    static_function,
)

__all__ = ["Derivative", "instability_derivatives", "mode_derivatives",
           "static_derivatives", "force_derivatives", "AGREE", "DEFECTIVE"]

#: Colliding multipliers' derivatives count as one where they differ by less than this,
#: relative to the largest of them (above a round-off floor: an elasticity of 1e-10).
AGREE = 1e-6
#: Eigenvector condition ``1 / |u^H v|`` (unit ``u``, ``v``) above which a multiplier is
#: taken as defective.
DEFECTIVE = 1e8


@dataclass(frozen=True)
class Derivative:
    """One output and its gradient with respect to every parameter.

    Attributes
    ----------
    output : str
    where : dict
        ``speed_hz``, ``mode``, or ``load_case``, ``mount`` (from 1), ``axis``.
    unit : str
        The output's unit.
    value : float
    gradient : ndarray, shape (n_p,)
        In output unit per parameter unit (SI); NaN where not defined.
    note : str
        Why a derivative is not defined, or what to know about it.
    """

    output: str
    where: dict
    unit: str
    value: float
    gradient: np.ndarray
    note: str = field(default="")


def _modulus_weight(b, u, v) -> np.ndarray:
    """``G`` with ``G_kl = d|b| / dX_kl``."""
    dB = np.outer(np.conj(u), v) / np.vdot(u, v)
    return np.real(np.conj(b) * dB) / abs(b)


def _top(w, tol) -> list[int]:
    """The multipliers of largest modulus, one of each complex pair."""
    mod = np.abs(w)
    group = [i for i in range(len(w)) if mod[i] >= mod[0] - tol]
    out = []
    for i in group:
        if w[i].imag < 0 and any(abs(w[k] - np.conj(w[i])) <= tol for k in group if k != i):
            continue
        out.append(i)
    return out


def instability_derivatives(model, values, speeds, accuracy: float = 1e-9) -> list[Derivative]:
    """``dj/dp`` at each speed (module docstring)."""
    cache: dict[int, tuple] = {}
    out = []
    for f in speeds:
        v = model.parameters.at(values, "speed_hz", f)
        fl = floquet(model.system(v), accuracy=accuracy, method="gauss16")
        steps = int(np.ceil(1.5 * fl.steps))
        if steps not in cache:
            cache[steps] = monodromy_functions(model, steps)
        mono, adjoint = cache[steps]
        X = np.array(mono(v), dtype=float)
        w, vl, vr = eig_sorted(X)
        tol = max(1e-12, 10 * fl.error_estimate) * max(1.0, abs(w[0]))
        top = _top(w, tol)
        cond = [1.0 / max(abs(np.vdot(vl[:, i], vr[:, i])), 1e-300) for i in top]
        grads = [np.array(adjoint(v, _modulus_weight(w[i], vl[:, i], vr[:, i])),
                          dtype=float).ravel() for i in top]
        note = ""
        grad = grads[0]
        if max(cond) > DEFECTIVE:
            grad = np.full_like(grad, np.nan)
            note = (f"a double multiplier (|b| = {abs(w[top[0]]):.9g}, eigenvector condition "
                    f"{max(cond):.2g}): the edge of a tongue, where j has no derivative")
        elif len(grads) > 1:
            G = np.array(grads)
            # agreement relative to the largest, above a round-off floor of 1e-10 of j
            # per the parameter's own size (an elasticity of 1e-10 is nothing)
            size = np.where(np.abs(v) > 0, np.abs(v), 1.0)
            floor = 1e-10 * abs(w[0]) / size
            agree = np.ptp(G, axis=0) <= AGREE * np.abs(G).max(axis=0) + floor
            grad = np.where(agree, G.max(axis=0), np.nan)
            note = (f"{len(top)} multipliers collide at the largest modulus |b| = "
                    f"{abs(w[0]):.9g}: the derivative of j is not defined where theirs "
                    f"differ ({int((~agree).sum())} parameters)")
        if abs(abs(w[0]) - fl.instability_factor) > max(10 * fl.error_estimate, 1e-8):
            note = (note + "; " if note else "") + (
                f"the graph's j {abs(w[0]):.10g} differs from the Floquet engine's "
                f"{fl.instability_factor:.10g}")
        out.append(Derivative("instability_factor", {"speed_hz": float(f)}, "1",
                              float(abs(w[0])), grad, note))
    return out


def mode_derivatives(model, values, names) -> list[Derivative]:
    """Each mode's frequency (Hz) and its kinetic-energy fraction in its dominant DOF
    (the decoupling), by ascending frequency, named by ``names`` (one per mode)."""
    M, K, dM, dK = (np.array(x, dtype=float) for x in mean_matrices_function(model)(values))
    n, n_p = M.shape[0], len(values)
    dM3, dK3 = (d.reshape((n, n, n_p), order="F") for d in (dM, dK))
    lam, E, dlK, dlM, dEK, dEM = merged_derivatives(K, M)[:6]
    dlam = np.einsum("iab,abj->ij", dlK, dK3) + np.einsum("iab,abj->ij", dlM, dM3)
    dE = np.einsum("ikab,abj->ikj", dEK, dK3) + np.einsum("ikab,abj->ikj", dEM, dM3)
    hz = np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)
    out = []
    for i in range(n):
        gap = np.min(np.abs(np.delete(lam, i) - lam[i])) / max(abs(lam[i]), 1e-300)
        note = "" if gap > 1e-9 else "a repeated natural frequency: no derivative"
        df = dlam[i] / (8 * np.pi ** 2 * hz[i]) if not note else np.full(n_p, np.nan)
        k = int(np.argmax(E[i]))
        de = dE[i, k] if not note else np.full(n_p, np.nan)
        out.append(Derivative("mode_frequency", {"mode": names[i]}, "Hz", float(hz[i]), df,
                              note))
        out.append(Derivative("mode_energy_fraction", {"mode": names[i]}, "1",
                              float(E[i, k]), de, note))
    return out


def static_derivatives(model, values, cases) -> list[Derivative]:
    """Every mount's static deflection per load case and axis (m), on the linear
    mounts."""
    d, J = (np.array(x, dtype=float) for x in static_function(model, cases)(values))
    d = d.ravel()
    n_m = len(d) // (3 * max(len(cases), 1))
    out = []
    for c, case in enumerate(cases):
        for m in range(n_m):
            for a, axis in enumerate("xyz"):
                r = (c * n_m + m) * 3 + a
                out.append(Derivative("static_deflection", {"load_case": case.name,
                                                             "mount": m + 1, "axis": axis},
                                      "m", float(d[r]), J[r]))
    return out


def force_derivatives(model, values, speeds, intervals: int, degree: int,
                      revolutions: int = 1) -> list[Derivative]:
    """The RMS of the dynamic total force (N) and moment (N m) at each speed."""
    fn = force_function(model, intervals, degree, revolutions)
    out = []
    for f in speeds:
        v = model.parameters.at(values, "speed_hz", f)
        fr, mr, dfr, dmr = (np.array(x, dtype=float) for x in fn(v))
        out.append(Derivative("force_rms", {"speed_hz": float(f)}, "N", fr.item(), dfr.ravel()))
        out.append(Derivative("moment_rms", {"speed_hz": float(f)}, "N m", mr.item(),
                              dmr.ravel()))
    return out
