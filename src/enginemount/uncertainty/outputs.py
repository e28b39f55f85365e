"""What one chunk of Monte Carlo samples computes: for each parameter vector, the
instability factor at every speed, the rigid-body modes (tracked to the nominal ones),
the static deflections of the load cases and the transmitted forces at the response
speeds (:func:`compute_samples`, run on any executor by
:func:`~enginemount.execution.blocks.run_blocks`).

The Floquet points of a chunk (its samples times the speeds) are one batched call
(:func:`~enginemount.monodromy.driver.floquet_many`), whose results do not depend on the
other points of the batch, so a sample's numbers do not depend on its chunk. A sample
that cannot be analysed (its draw leaves the engine unheld, a mass matrix singular, an
equilibrium off a mount's curve) is a result, not an error: its row is NaN, ``failed``
is set and ``message`` says why.

Modes are tracked by shape, not by rank: sample mode ``j`` is nominal mode ``i`` under
the one-to-one assignment that maximises the sum of the modal assurance criteria
``(phi_i^T M phi_j)^2`` (M-normalised shapes, the sample's mean mass matrix), so that a
bounce mode that drops below the pitch mode in some draw stays the bounce mode. Its
decoupling is its kinetic-energy fraction in the nominal mode's dominant DOF.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.design.modal import modal_energy
from enginemount.errors import EngineMountError
from enginemount.models.averaged import mean_matrices
from enginemount.monodromy.driver import floquet_many
from enginemount.response.forced import forced_response
from enginemount.response.static import static_equilibrium

__all__ = ["SampleTask", "compute_samples", "floquet_parts", "grid_arrays", "mode_reference",
           "mode_names", "FAILURES"]

#: What a failed sample may raise (a CasADi evaluation error is a RuntimeError).
FAILURES = (EngineMountError, ArithmeticError, ValueError, RuntimeError,
            np.linalg.LinAlgError)


@dataclass(frozen=True)
class SampleTask:
    """What every chunk computes.

    Attributes
    ----------
    outputs : tuple of str
        Of :data:`~enginemount.problem.spec_robust.OUTPUTS`.
    speeds_hz : tuple of float
        Speeds of the instability factor.
    accuracy : float
    method : str
        Floquet integrator.
    load_cases : tuple of LoadCase
    reference : ndarray, shape (n, n), or None
        The nominal mode shapes (columns, M-normalised), for the tracking.
    dominant : tuple of int
        The nominal modes' dominant DOFs.
    response_speeds_hz : tuple of float
    response : tuple of (str, object)
        ``forced_response``'s method, orders, revolutions and solver options, as items.
    """

    outputs: tuple
    speeds_hz: tuple
    accuracy: float
    method: str
    load_cases: tuple = ()
    reference: np.ndarray | None = None
    dominant: tuple = ()
    response_speeds_hz: tuple = ()
    response: tuple = ()


def mode_reference(model, values) -> tuple[np.ndarray, np.ndarray, tuple]:
    """``(frequencies Hz, shapes (columns, M-normalised), dominant DOFs)`` of the
    time-averaged system at ``values``: the modes samples are tracked to."""
    M, K = mean_matrices(model, values)
    lam, Phi, E = modal_energy(K, M)
    return _hz(lam), Phi, tuple(int(k) for k in np.argmax(E, axis=1))


def mode_names(dof_names, dominant) -> tuple[str, ...]:
    """Modes named by their dominant DOF, a second mode of the same DOF numbered
    (``u3``, ``u3 (2)``)."""
    out: list[str] = []
    for k in dominant:
        n = dof_names[k]
        count = sum(1 for m in out if m.split(" (")[0] == n)
        out.append(n if count == 0 else f"{n} ({count + 1})")
    return tuple(out)


def _hz(lam):
    return np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * np.pi)


def _modes(model, v, task: SampleTask):
    from scipy.optimize import linear_sum_assignment  # scipy where it is needed

    M, K = mean_matrices(model, v)
    lam, Phi, E = modal_energy(K, M)
    mac = (task.reference.T @ (0.5 * (M + M.T)) @ Phi) ** 2
    rows, cols = linear_sum_assignment(-mac)
    order = cols[np.argsort(rows)]
    frac = np.array([E[j, k] for j, k in zip(order, task.dominant, strict=True)])
    return _hz(lam[order]), frac


def _static(model, v, task: SampleTask) -> np.ndarray:
    M, _ = mean_matrices(model, v)
    K = np.array(model.functions["K_mounts"](v), dtype=float)
    Fs = np.array(model.functions["F_static"](v), dtype=float).ravel()
    mounts = model.parameters.describe(v).mount_list()
    return np.array([static_equilibrium(c, K, Fs, M, mounts).deflection
                     for c in task.load_cases])


def _forces(model, v, task: SampleTask) -> tuple[np.ndarray, np.ndarray]:
    opts = dict(task.response)
    method, orders, revolutions = opts.pop("method"), opts.pop("orders"), opts.pop(
        "revolutions")
    f_rms, m_rms = [], []
    for f in task.response_speeds_hz:
        r = forced_response(model, model.parameters.at(v, "speed_hz", f), method, orders,
                            task.accuracy, revolutions=revolutions, **opts)
        F, Mo = r.forces.rms_total()
        f_rms.append(float(np.sqrt(np.sum(F ** 2))))
        m_rms.append(float(np.sqrt(np.sum(Mo ** 2))))
    return np.array(f_rms), np.array(m_rms)


def floquet_parts(model, values, task) -> tuple[list, list]:
    """Each sample's Floquet results at ``task.speeds_hz`` (a list per sample, None where
    it fails) and messages (``""`` where it did not), batched; one sample at a time where
    the batch fails. ``task``: anything with ``speeds_hz``, ``accuracy`` and ``method``."""
    m, s = len(values), len(task.speeds_hz)
    pts = [model.parameters.at(v, "speed_hz", f) for v in values for f in task.speeds_hz]
    try:
        res = floquet_many([model.system(p) for p in pts], task.accuracy,
                           method=task.method, keep_monodromy=False)
        return [res[i * s:(i + 1) * s] for i in range(m)], [""] * m
    except FAILURES:
        parts, messages = [], []
    for i in range(m):
        try:
            parts.append(floquet_many([model.system(p) for p in pts[i * s:(i + 1) * s]],
                                      task.accuracy, method=task.method,
                                      keep_monodromy=False))
            messages.append("")
        except FAILURES as exc:
            parts.append(None)
            messages.append(f"Floquet: {exc}")
    return parts, messages


def grid_arrays(parts, s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(j, error, converged)`` arrays (m, s) of :func:`floquet_parts`' results, NaN
    (and not converged) where a sample failed."""
    m = len(parts)
    j, err = np.full((m, s), np.nan), np.full((m, s), np.nan)
    conv = np.zeros((m, s), dtype=bool)
    for i, part in enumerate(parts):
        if part is not None:
            j[i] = [r.instability_factor for r in part]
            err[i] = [r.error_estimate for r in part]
            conv[i] = [r.converged for r in part]
    return j, err, conv


def _floquet(model, values, task: SampleTask):
    """``(j, error, converged)`` arrays (m, s) of :func:`floquet_parts`, and the
    messages."""
    parts, messages = floquet_parts(model, values, task)
    return (*grid_arrays(parts, len(task.speeds_hz)), messages)


def _shape(key: str, model, task: SampleTask) -> tuple:
    """The shape of one sample's ``key`` (so that a failed sample's NaN row fits)."""
    if key.startswith("mode"):
        return (len(task.dominant),)
    if key == "static_m":
        return (len(task.load_cases), len(model.parameters.template.mount_list()), 3)
    return (len(task.response_speeds_hz),)


def compute_samples(model, values: np.ndarray, task: SampleTask) -> dict[str, np.ndarray]:
    """The outputs of the samples ``values`` (m, n_p), as arrays whose first axis is the
    sample (module docstring): ``j``, ``error``, ``converged`` (m, s); ``mode_hz``,
    ``mode_fraction`` (m, n); ``static_m`` (m, cases, mounts, 3); ``force_rms_N``,
    ``moment_rms_Nm`` (m, r); ``failed`` (m,) and ``message`` (m,) text."""
    values = np.atleast_2d(np.asarray(values, dtype=float))
    m = len(values)
    out: dict[str, np.ndarray] = {}
    messages = [""] * m
    if "instability_factor" in task.outputs:
        out["j"], out["error"], out["converged"], messages = _floquet(model, values, task)
    kinds = [("modes", _modes, ("mode_hz", "mode_fraction")),
             ("static_deflection", _static, ("static_m",)),
             ("transmitted_forces", _forces, ("force_rms_N", "moment_rms_Nm"))]
    for output, fn, keys in kinds:
        if output not in task.outputs:
            continue
        rows = []
        for i, v in enumerate(values):
            try:
                got = fn(model, v, task)
                rows.append(got if isinstance(got, tuple) else (got,))
            except FAILURES as exc:
                rows.append(None)
                messages[i] = messages[i] or f"{output}: {exc}"
        for k, key in enumerate(keys):
            shape = _shape(key, model, task)
            out[key] = np.stack([np.full(shape, np.nan) if r is None else r[k] for r in rows])
    out["failed"] = np.array([bool(msg) for msg in messages])
    out["message"] = np.array(messages, dtype=str)
    return out
