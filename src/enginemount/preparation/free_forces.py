"""The engine's free forces and moments on rigid supports, by engine order: the physics
of ``kind: balance``.

Held at ``q = 0`` (rigid supports), the engine pushes on its supports with the model's
forcing ``F(t)``: the generalised force of the bodies' motion relative to the frame
(``F = b - da/dt`` of the consistent formulation, :mod:`enginemount.models.consistent`:
pistons, con-rods, crankshaft, counterweights, rotors and their unbalances), plus the
reaction of the gas torque (:mod:`enginemount.models.gas`: no net force, a moment about
e1 only) and the problem's ``loads``. Its first three entries are the force (N), the last
three the moment about the frame's origin A (N m, frame axes e1, e2, e3: at ``q = 0`` the
Cardan rates are the angular velocity, so the generalised forces conjugate to them are
the moments about A). The supports' reactions are their negatives.

``F(t)`` is sampled at ``N`` crank angles ``gamma_j = 2 pi r j / N`` over the cycle of
``r`` revolutions (``N = samples * r``) and split by the FFT into complex amplitudes
``A_k``, order ``k / r``, with the component ``|A_k| cos(k gamma / r + arg A_k)`` (the
convention of ``loads:``). Order 0 (the mean) is kept apart: with gas forces it is the
reaction of the mean gas torque. The moment about the centre of mass ``c`` (the mean
over a revolution, from the mean mass matrix) is ``M_c = M_A - c x F`` per order.

The moment about e1 holds the reaction of the gas torque and the rate of change of the
moving parts' angular momentum about e1; it does not hold the reaction of the inertia
torque of the reciprocating masses, because the consistent formulation keeps the crank
speed constant inside the engine (``docs/formulations.md``, as in every forced response).
That torque is reported beside it, :attr:`FreeForces.inertia_torque`: the reaction
``tau = sum_i m_rec,i x_i'' dx_i/dgamma`` (N m about e1) that the frame would receive if
the load kept the crank speed constant, as it does for the gas torque (``m_rec`` the
piston and the con-rod's piston share, ``x`` the exact slider-crank travel).

Accuracy: the inertial forcing is a trigonometric series in the crank angle whose
coefficients fall like ``(r/l)^k``; the gas torque of a linearly interpolated pressure
table has kinks, so its coefficients fall like ``1/k^2``. The error estimate repeats the
FFT on every second sample (``N/2``) and reports the largest change of any amplitude,
order 0 included, relative to the largest amplitude (forces and moments apart, the
larger of the two). For the kinks of a pressure table the error falls like ``1/N^2``, so
the estimate, with ``N/2`` against ``N``, is about 4 times the error of ``N``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from enginemount.models.averaged import mean_matrices
from enginemount.models.consistent import piston_travel
from enginemount.preparation.axes import centre_of_mass
from enginemount.response.transmitted import order_spectrum

__all__ = ["FreeForces", "free_forces", "gross_scales", "ROUND_OFF"]

#: Amplitudes below this fraction of the gross scale (:func:`gross_scales`) are round-off.
ROUND_OFF = 1e-10


@dataclass(frozen=True)
class FreeForces:
    """Free forces and moments by order at each speed.

    Attributes
    ----------
    speeds_hz : ndarray, shape (s,)
    orders : ndarray, shape (k,)
        Engine orders ``1/r, 2/r, ..., orders`` (> 0).
    force, moment, moment_cm : ndarray, shape (s, k, 3), complex
        Amplitudes ``A`` (N; N m about the origin A; N m about the centre of mass): the
        component is ``|A| cos(order gamma + arg A)``.
    mean_force, mean_moment : ndarray, shape (s, 3)
        Order 0 (N; N m about A), the operating point's balanced drive torque added back.
    centre_of_mass_m : ndarray, shape (3,)
        Mean over a revolution, frame axes.
    error_estimate : float
        Relative (module docstring).
    floor_force_N, floor_moment_N_m : ndarray, shape (s,)
        :data:`ROUND_OFF` times the gross scales at each speed.
    inertia_torque : ndarray, shape (s, k), complex
        Amplitudes of the reaction of the reciprocating masses' inertia torque about e1,
        N m (module docstring); not part of ``moment``.
    """

    speeds_hz: np.ndarray
    orders: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    moment_cm: np.ndarray
    mean_force: np.ndarray
    mean_moment: np.ndarray
    centre_of_mass_m: np.ndarray
    error_estimate: float
    floor_force_N: np.ndarray
    floor_moment_N_m: np.ndarray
    inertia_torque: np.ndarray


def _spectrum(F: np.ndarray, orders: int, revolutions: int) -> np.ndarray:
    """``order_spectrum`` of samples ``F`` (6, N), order 0 (the mean) first: (6, k + 1)."""
    return order_spectrum(F, orders, revolutions)


def _change(a: np.ndarray, b: np.ndarray) -> float:
    top = np.abs(a).max() if a.size else 0.0
    return float(np.abs(a - b).max() / top) if top > 0 else 0.0


def free_forces(model, speeds_hz, orders: int, samples: int, revolutions: int,
                balanced_torque_Nm: float = 0.0) -> FreeForces:
    """The free forces and moments of ``model`` at each speed (module docstring).

    Parameters
    ----------
    model : EngineModel
    speeds_hz : sequence of float
    orders : int
        Highest engine order.
    samples : int
        Samples per revolution (the error estimate uses half as many).
    revolutions : int
        Revolutions of the engine cycle (2 for a four-stroke cycle).
    balanced_torque_Nm : float
        The drive torque that the model's forcing has taken out (the operating point's,
        :func:`~enginemount.analyses.base.balanced_forcing`), added back to order 0.
    """
    pv = model.parameters
    n = samples * revolutions
    F_of = model.functions["F"].map(n)
    gamma = 2 * np.pi * revolutions * np.arange(n) / n
    values0 = model.values()
    c = centre_of_mass(mean_matrices(model, values0)[0])
    out = {k: [] for k in ("f", "m", "mean", "floor", "tau")}
    shape = _torque_shape(pv.describe(values0), gamma)
    error = 0.0
    for f in np.asarray(speeds_hz, dtype=float):
        values = model.values({"speed_hz": f})
        phi0 = np.radians(values[pv.index("engine.crankshaft.initial_angle_deg")])
        F = np.array(F_of((gamma - phi0) / (2 * np.pi * f), values), dtype=float)  # (6, n)
        A = _spectrum(F, orders, revolutions)
        half = _spectrum(F[:, ::2], orders, revolutions)
        error = max(error, _change(A[:3], half[:3]), _change(A[3:], half[3:]))
        mean = A[:, 0].real
        mean[3] -= balanced_torque_Nm          # the frame's reaction -T, taken out of F
        out["f"].append(A[:3, 1:].T)
        out["m"].append(A[3:, 1:].T)
        out["mean"].append(mean)
        plant = pv.describe(values)
        out["floor"].append(ROUND_OFF * np.array(gross_scales(plant)))
        tau = (2 * np.pi * f) ** 2 * shape
        out["tau"].append(order_spectrum(np.asarray(tau, dtype=float).reshape(1, -1), orders,
                                         revolutions)[0, 1:])
    force, moment = np.array(out["f"]), np.array(out["m"])
    moment_cm = moment - np.cross(c, force)
    mean = np.array(out["mean"])
    floor = np.array(out["floor"])
    k = np.arange(1, orders * revolutions + 1) / revolutions
    return FreeForces(np.asarray(speeds_hz, dtype=float), k, force, moment, moment_cm,
                      mean[:, :3], mean[:, 3:], c, error, floor[:, 0], floor[:, 1],
                      np.array(out["tau"]))


def _torque_shape(plant, gamma: np.ndarray) -> np.ndarray:
    """``h(gamma) = sum_i m_rec,i x_i' x_i''`` (derivatives in the crank angle, kg m^2) at
    the crank angles ``gamma`` (rad): the inertia torque's reaction is ``omega^2 h``
    (module docstring)."""
    g = ca.SX.sym("gamma")
    h = 0
    for cyl in plant.engine.cylinders:
        _, x, _ = piston_travel(cyl, g)
        dx = ca.jacobian(x, g)
        h += (float(cyl.piston_mass) + float(cyl.rod_split()[1])) * dx * ca.jacobian(dx, g)
    fn = ca.Function("h", [g], [h]).map(gamma.size)
    return np.array(fn(gamma.reshape(1, -1)), dtype=float).ravel()


def _length(v) -> float:
    return float(np.linalg.norm([float(x) for x in v.as_list()]))


def gross_scales(plant) -> tuple[float, float]:
    """``(N, N m)``: what the parts' forces and moments would be if none cancelled
    another, at the plant's (numeric) speed. The force: the sum of ``m r w^2`` over the
    reciprocating and rotating masses (pistons and con-rods at their crank radius, the
    crank's and the rotors' unbalances, counterweights) and of the force loads; the
    moment: that force times the engine's size (the farthest part from the origin), plus
    the rotating bodies' products of inertia times ``w^2``, the gas torque's ``p_max A
    l`` and the moment loads. The round-off floor of :data:`ROUND_OFF` is relative to
    these."""
    e = plant.engine
    w2 = (2 * np.pi * float(plant.speed_hz)) ** 2
    cr = e.crankshaft
    s = _length(cr.axis_offset)
    force = float(cr.mass) * abs(float(cr.unbalance_radius)) * w2
    size = s + abs(float(cr.unbalance_radius))
    moment = _products(cr.inertia) * w2
    for c in e.cylinders:
        r, l2 = abs(float(c.crank_radius)), float(c.conrod_length)
        force += (float(c.piston_mass) + float(c.conrod_mass)) * r * w2
        cw = c.counterweight
        if cw is not None:
            force += float(cw.mass) * abs(float(cw.radius)) * w2
            r = max(r, abs(float(cw.radius)))
        size = max(size, s + abs(float(c.offset)) + r + l2)
        if c.gas is not None:
            moment += float(np.max(np.abs(c.gas.all_pressures()))) * float(c.gas.area()) * r
    for rot in e.rotors:
        n2 = float(rot.speed_ratio) ** 2
        moment += _products(rot.inertia) * n2 * w2
        reach = _length(rot.position)
        for u in rot.unbalances():
            force += float(u.mass) * abs(float(u.radius)) * n2 * w2
            reach = max(reach, _length(rot.position) + abs(float(u.radius))
                        + abs(float(u.axial)))
        size = max(size, reach)
    for ld in plant.loads:
        if hasattr(ld, "point"):
            force += abs(float(ld.amplitude))
            size = max(size, _length(ld.point))
        else:
            moment += abs(float(ld.amplitude))
    return force, moment + force * size


def _products(J) -> float:
    return float(abs(float(J.xy)) + abs(float(J.xz)) + abs(float(J.yz)))

