"""Forced periodic steady state of ``M(t) q'' + D(t) q' + K(t) q = F(t)``, or of a
first-order system ``x' = A(t) x + f(t)``.

In first-order form ``x' = P(t) x + g(t)``, ``x = [q; q']``, ``g = [0; M^-1 F]`` (or
``x`` itself, ``P = A``, ``g = f``), the ``T``-periodic solution solves a linear
problem. Two methods, behind one name each:

* ``"collocation"``: orthogonal collocation (Gauss-Legendre or Radau IIA points of a
  given degree, from ``casadi.collocation_points``) on equal intervals, with continuity
  between intervals and ``x(0) = x(T)``; the coefficients come from the model's CasADi
  Functions, and the whole problem is one sparse linear solve (scipy's SuperLU). The
  error is estimated by solving again on twice as many intervals.
* ``"shooting"``: the RK4 affine step maps ``x_{k+1} = Phi_k x_k + psi_k`` over a period
  give ``x(T) = X x(0) + x_p(T)``; periodicity gives ``x0 = (I - X)^-1 x_p(T)``. The
  error is estimated by step doubling.

Where the homogeneous system has a multiplier at or near 1, ``I - X`` is (nearly)
singular and the periodic solution is not unique or ill-conditioned: the result says so.
Where it is unstable, the periodic solution still exists but is not reached in practice:
the result says that too.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sps
from scipy.sparse.linalg import splu

from enginemount.errors import ModelError
from enginemount.monodromy.driver import floquet
from enginemount.monodromy.integrators.rk4 import step_matrices
from enginemount.monodromy.ladder import initial_steps
from enginemount.periodic.checks import check_mass
from enginemount.periodic.coefficients import forcing_terms, state_matrices
from enginemount.periodic.system import PeriodicSystem, check_system
from enginemount.periodic.validation import check_forced
from enginemount.response.collocation import collocation_weights, lagrange_coefficients
from enginemount.response.periodic_result import PeriodicResponse

__all__ = ["PeriodicResponse", "periodic_response", "verdicts", "METHODS"]

#: |1 - b| below this for some multiplier b: the periodic problem is called singular.
NEAR_ONE = 1e-6


def _uniform(period: float, samples: int) -> np.ndarray:
    return np.arange(samples) * (period / samples)


# ------------------------------------------------------------------ collocation
def _polyvals(coeffs: np.ndarray, s) -> np.ndarray:
    """Every row of ``coeffs`` (polynomials, highest power first) at ``s``: shape
    ``(rows,) + shape(s)``; Horner's scheme, the arithmetic of ``numpy.polyval``."""
    s = np.asarray(s, dtype=float)
    y = np.zeros((coeffs.shape[0],) + s.shape)
    for c in coeffs.T:
        y = y * s + c.reshape((-1,) + (1,) * s.ndim)
    return y


def _collocation_matrix(N: int, degree: int, n2: int, C, end, hP):
    """The collocation system's matrix, CSC: per interval ``k`` the ``degree``
    collocation equations ``sum_r C[r, j] x_kr - h P_kj x_kj`` and the continuity
    ``sum_r end[r] x_kr - x_(k+1)0``; ``hP`` is ``-h P`` at the collocation points,
    shape (N, degree, n2, n2). One set of index arrays, no per-block Python call."""
    d1 = degree + 1
    diag = np.arange(n2)
    k = np.arange(N)[:, None, None, None]
    j = np.arange(1, d1)[None, :, None, None]
    r = np.arange(d1)[None, None, :, None]
    eq = k * d1 + j - 1                                    # collocation equations
    shape = (N, degree, d1, n2)
    rows = [np.broadcast_to(eq * n2 + diag, shape).ravel()]
    cols = [np.broadcast_to((k * d1 + r) * n2 + diag, shape).ravel()]
    vals = [np.broadcast_to(C[:, 1:].T[None, :, :, None], shape).ravel()]
    ii, jj = np.meshgrid(diag, diag, indexing="ij")
    eqb = (k * d1 + j - 1)[..., None]                       # (N, d, 1, 1, 1)
    rows.append(np.broadcast_to(eqb * n2 + ii, (N, degree, 1, n2, n2)).ravel())
    cols.append(np.broadcast_to((k * d1 + j)[..., None] * n2 + jj,
                                (N, degree, 1, n2, n2)).ravel())
    vals.append(hP.ravel())
    kc = np.arange(N)[:, None, None]
    eqc = kc * d1 + degree                                 # continuity equations
    rc = np.arange(d1)[None, :, None]
    rows.append(np.broadcast_to(eqc * n2 + diag, (N, d1, n2)).ravel())
    cols.append(np.broadcast_to((kc * d1 + rc) * n2 + diag, (N, d1, n2)).ravel())
    vals.append(np.broadcast_to(np.asarray(end)[None, :, None], (N, d1, n2)).ravel())
    rows.append(np.broadcast_to(eqc[:, 0] * n2 + diag, (N, n2)).ravel())
    cols.append(np.broadcast_to(((kc[:, 0] + 1) % N) * d1 * n2 + diag, (N, n2)).ravel())
    vals.append(np.full(N * n2, -1.0))
    size = N * d1 * n2
    return sps.csc_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                  np.concatenate(cols))), shape=(size, size))


def _collocate(system: PeriodicSystem, intervals: int, degree: int, scheme: str,
               samples: int):
    tau, C, _ = collocation_weights(degree, scheme)
    coeffs = lagrange_coefficients(degree, scheme)
    end = _polyvals(coeffs, 1.0)
    N, d1, n2 = intervals, degree + 1, system.states
    h = system.period / N
    tk = (np.arange(N)[:, None] + tau[None, 1:]) * h          # (N, d) collocation times
    c = system.evaluate(tk.ravel())
    check_mass(c)
    P = state_matrices(c, system.order).reshape(N, degree, n2, n2)
    g = forcing_terms(c, system.order).reshape(N, degree, n2)
    b = np.zeros((N, d1, n2))
    b[:, :degree] = h * g
    A = _collocation_matrix(N, degree, n2, C, end, -h * P)
    try:
        w = splu(A).solve(b.ravel())
    except RuntimeError as exc:
        raise ModelError(f"collocation system is singular ({exc}): the homogeneous system "
                         f"has a multiplier at 1, so the periodic solution is not unique") \
            from None
    X = w.reshape(N, d1, n2)
    t = _uniform(system.period, samples)
    k = np.minimum((t / h).astype(int), N - 1)
    s = t / h - k
    basis = _polyvals(coeffs, s)                               # (d1, m)
    x = np.einsum("rm,mrn->mn", basis, X[k])
    return t, x


# ------------------------------------------------------------------ shooting
def _half_steps(system: PeriodicSystem, steps: int):
    """``P`` and ``g`` at the nodes ``k h / 2``, ``k = 0..2 steps``, of ``steps`` RK4
    steps per period. Every other node is a node of ``steps / 2`` steps (the same
    floating-point times), so one sampling serves both solutions of the step doubling
    and the Hermite interpolation."""
    h = system.period / steps
    c = system.evaluate(np.arange(2 * steps + 1) * (h / 2))
    check_mass(c)
    return state_matrices(c, system.order), forcing_terms(c, system.order)


def _every_other(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a[::2])


def _affine_steps(P: np.ndarray, g: np.ndarray, h: float):
    P1, P2, P4 = P[0:-1:2], P[1::2], P[2::2]
    g1, g2, g4 = g[0:-1:2], g[1::2], g[2::2]
    Phi = step_matrices(P1, P2, P4, h)
    k1 = g1
    k2 = np.einsum("kij,kj->ki", P2, 0.5 * h * k1) + g2
    k3 = np.einsum("kij,kj->ki", P2, 0.5 * h * k2) + g2
    k4 = np.einsum("kij,kj->ki", P4, h * k3) + g4
    psi = (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return Phi, psi


def _periodic_states(Phi: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """The states ``x_0 .. x_N`` of the periodic solution of ``x_(k+1) = Phi_k x_k +
    psi_k``, ``x_N = x_0``, shape (N + 1, n).

    The ``N`` steps are cut into about ``sqrt(N)`` blocks of ``L`` steps: the blocks'
    affine maps are composed side by side (``L`` batched products), the period's map
    from them (one per block), ``x_0 = (I - X)^-1 x_p``, the blocks' first states from
    the block maps, and the states inside all blocks side by side again. About
    ``4 sqrt(N)`` Python-level steps instead of ``3 N``; the same recurrences, the
    round-off of the composed maps aside.
    """
    steps, n2 = psi.shape
    L = max(1, int(np.ceil(np.sqrt(steps))))
    B = -(-steps // L)
    pad = B * L - steps                   # identity steps after the last: exact no-ops
    if pad:
        Phi = np.concatenate([Phi, np.broadcast_to(np.eye(n2), (pad, n2, n2))])
        psi = np.concatenate([psi, np.zeros((pad, n2))])
    Pb, qb = Phi.reshape(B, L, n2, n2), psi.reshape(B, L, n2)
    G, c = np.broadcast_to(np.eye(n2), (B, n2, n2)), np.zeros((B, n2))
    for j in range(L):                    # each block's map x -> G x + c
        G = Pb[:, j] @ G
        c = np.einsum("bij,bj->bi", Pb[:, j], c) + qb[:, j]
    X, xp = np.eye(n2), np.zeros(n2)
    for b in range(B):
        X = G[b] @ X
        xp = G[b] @ xp + c[b]
    y = np.empty((B, n2))
    y[0] = np.linalg.solve(np.eye(n2) - X, xp)
    for b in range(B - 1):
        y[b + 1] = G[b] @ y[b] + c[b]
    xs = np.empty((steps + 1, n2))
    xs[0] = y[0]
    inner = np.empty((B, L, n2))
    for j in range(L):
        y = np.einsum("bij,bj->bi", Pb[:, j], y) + qb[:, j]
        inner[:, j] = y
    xs[1:] = inner.reshape(B * L, n2)[:steps]
    return xs


def _shoot(period: float, P: np.ndarray, g: np.ndarray, samples: int):
    """The periodic solution by RK4 shooting from ``P``, ``g`` of :func:`_half_steps`."""
    steps = (P.shape[0] - 1) // 2
    xs = _periodic_states(*_affine_steps(P, g, period / steps))
    t = _uniform(period, samples)
    tn = np.arange(steps + 1) * (period / steps)
    # RK4 nodes -> uniform grid by cubic Hermite interpolation with x' = P x + g.
    from scipy.interpolate import CubicHermiteSpline

    dx = np.einsum("kij,kj->ki", _every_other(P), xs) + _every_other(g)
    x = CubicHermiteSpline(tn, xs, dx, axis=0)(t)
    return t, x


def _rel_diff(a: np.ndarray, b: np.ndarray) -> float:
    scale = max(np.abs(b).max(), 1e-300)
    return float(np.abs(a - b).max() / scale)


def verdicts(multipliers) -> tuple[np.ndarray, float, bool, list[str]]:
    """The multipliers, ``min |1 - b|``, stability and the warnings of a periodic
    response; a :class:`~enginemount.errors.ModelError` when a multiplier is at 1 (the
    periodic response is not unique)."""
    multipliers = np.asarray(multipliers)
    cond = float(np.min(np.abs(1 - multipliers)))
    warnings = []
    if cond < NEAR_ONE:
        raise ModelError(f"the homogeneous system has a Floquet multiplier at 1 "
                         f"(|1 - b| = {cond:.2e}): the periodic response is not unique "
                         f"(a free rigid-body mode, or a resonance of an undamped system)")
    if cond < 1e-3:
        warnings.append(f"a Floquet multiplier is near 1 (|1 - b| = {cond:.2e}): the periodic "
                        f"response is ill-conditioned (near resonance, little damping)")
    stable = bool(np.abs(multipliers).max() <= 1 + 1e-9)
    if not stable:
        warnings.append(f"the homogeneous system is unstable (j = "
                        f"{np.abs(multipliers).max():.6g}): this periodic solution exists but "
                        f"is not reached in practice; free vibrations grow instead")
    return multipliers, cond, stable, warnings


#: Each method's own options and their defaults (``**options`` of
#: :func:`periodic_response`, as ``scipy.integrate.solve_ivp`` takes a method's options).
METHOD_OPTIONS = {"collocation": {"intervals": 64, "degree": 4, "scheme": "legendre"},
                  "shooting": {"steps": None}}


def _method_options(method: str, options: dict) -> dict:
    """``options`` over the defaults of ``method``; TypeError naming an option that the
    method does not take."""
    if method not in METHODS:
        raise ValueError(f"`method` must be one of {sorted(METHODS)}, got {method!r}")
    known = METHOD_OPTIONS[method]
    for key in options:
        if key not in known:
            raise TypeError(f"periodic_response() got the option `{key}`, which method "
                            f"{method!r} does not take (its options: {', '.join(known)})")
    return {**known, **options}


def periodic_response(system: PeriodicSystem, method: str = "collocation", *,
                      samples: int = 256, multipliers: np.ndarray | None = None,
                      accuracy: float = 1e-8, estimate: bool = True,
                      **options) -> PeriodicResponse:
    """The ``T``-periodic forced response of ``system``.

    Parameters
    ----------
    system : PeriodicSystem
        With forcing ``F``.
    method : {"collocation", "shooting"}
    samples : int
        Points of the uniform output grid over one period.
    multipliers : array, optional
        Floquet multipliers if already known (else computed, for the verdicts).
    accuracy : float
        Requested accuracy of the adaptive Floquet engine when ``multipliers`` is not
        given (the verdicts ``stable``, ``condition`` and the warnings depend on them;
        the solution does not). Default 1e-8.
    estimate : bool
        Estimate the error by a second solution on the coarser mesh (half the intervals
        or steps). False: only the reported solution is computed (the same values) and
        ``error_estimate`` is NaN; for callers that do not use it (the verification of
        an optimum), a third to a half less work.
    **options
        The method's own options (:data:`METHOD_OPTIONS`; another is a TypeError).
        Collocation: ``intervals`` (64 equal intervals), ``degree`` (4) and ``scheme``
        (``"legendre"`` or ``"radau"`` points). Shooting: ``steps``, RK4 steps per period
        (default: from :func:`initial_steps` at 1e-10).

    Returns
    -------
    PeriodicResponse

    Examples
    --------
    A damped oscillator under ``cos t``: amplitude ``1 / |k - 1 + i c|``.

    >>> import numpy as np, casadi as ca
    >>> from enginemount import PeriodicSystem
    >>> t = ca.SX.sym("t")
    >>> s = PeriodicSystem(M=1.0, D=0.1, K=4.0, F=ca.cos(t), period=2 * np.pi, time=t)
    >>> r = periodic_response(s)
    >>> amplitude = 2 * abs(np.fft.rfft(r.q[0])[1]) / r.t.size
    >>> round(float(amplitude), 8), round(1 / abs(4 - 1 + 0.1j), 8)
    (0.3331483, 0.3331483)
    """
    check_system(system)
    check_forced(system)
    opts = _method_options(method, options)
    if multipliers is None:
        multipliers = floquet(system, accuracy=accuracy).multipliers
    multipliers, cond, stable, warnings = verdicts(multipliers)
    err = float("nan")
    if method == "collocation":
        intervals, degree, scheme = opts["intervals"], opts["degree"], opts["scheme"]
        if scheme not in ("legendre", "radau"):
            raise ValueError(f"`scheme` must be 'legendre' or 'radau', got {scheme!r}")
        t, x2 = _collocate(system, 2 * intervals, degree, scheme, samples)
        if estimate:
            _, x = _collocate(system, intervals, degree, scheme, samples)
            err = _rel_diff(x, x2)
        x = x2
        resolution = {"intervals": 2 * intervals, "degree": degree, "scheme": scheme}
    else:
        steps = opts["steps"]
        if steps is None:
            steps = initial_steps(system, 1e-10)
        P, g = _half_steps(system, 2 * steps)
        t, x2 = _shoot(system.period, P, g, samples)
        if estimate:
            _, x = _shoot(system.period, _every_other(P), _every_other(g), samples)
            err = _rel_diff(x, x2) / 15.0
        x = x2
        resolution = {"steps": 2 * steps}
    q, qdot = _split(system, t, x)
    return PeriodicResponse(t, q, qdot, method, err, system.period, resolution, multipliers,
                            stable, cond, tuple(warnings), order=system.order)


def _split(system: PeriodicSystem, t: np.ndarray, x: np.ndarray):
    """``q, qdot`` (n, m) of the states ``x`` (m, states) at the times ``t``: the halves
    of ``[q; q']``, or for a first-order system ``x`` and ``x' = A x + f``."""
    n = system.n
    if system.order == 2:
        return x[:, :n].T.copy(), x[:, n:].T.copy()
    c = system.evaluate(t)
    xdot = np.einsum("kij,kj->ki", state_matrices(c, 1), x) + forcing_terms(c, 1)
    return x.T.copy(), xdot.T.copy()


METHODS = ("collocation", "shooting")
