"""Forces the mounts transmit to the ground, from a periodic response.

Mount ``m`` at frame point ``r_m`` moves by ``u_m = T(r_m) q``; it pushes on the ground
with ``f_m = k_m u_m + c_m u_m'`` (N, along e1, e2, e3). A hysteretic mount under a
harmonic-balance response pushes with ``sum_l (k*_m(f_l) + i w_l c_m) T(r_m) Q_l e^{i w_l
t}`` (its complex stiffness and viscous dashpot per harmonic, see
:meth:`~enginemount.plant.elastomer.ElastomerMount.harmonic_force`); without harmonics
(a time-domain response) its time-domain stand-in force. The total force on the ground
is ``sum f_m`` and the total moment about A's rest position ``sum r_m x f_m`` (N m).
Amplitudes by engine order come from the FFT of one period: one crank revolution, or the
two of a four-stroke cycle (then the FFT's bins are the half orders 0, 0.5, 1, ...).

Static and dynamic apart: order 0, the mean over the period, is the static part of a
force (the mounts' share of a constant load, such as the reaction of the mean gas torque
where no operating point holds it); it is not a vibration. The RMS and the peak of
:class:`TransmittedForces` are of the dynamic part, the orders > 0 (the signal minus its
mean: by Parseval ``RMS^2 = sum_{k>0} |A_k|^2 / 2``); the static part is
:attr:`TransmittedForces.mean` and :meth:`TransmittedForces.mean_total`, and ``RMS^2 +
mean^2`` is the mean square of the whole signal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.plant.mounts import mount_element
from enginemount.response.periodic import PeriodicResponse
from enginemount.response.static import LoadCase, static_equilibrium

__all__ = ["TransmittedForces", "transmitted_forces", "order_spectrum", "order_amplitudes",
           "order_phases_deg", "dynamic_part", "static_deflection"]


def order_spectrum(x: np.ndarray, orders: int, revolutions: int = 1) -> np.ndarray:
    """Complex amplitudes ``A_k`` of engine orders ``0, 1/r, 2/r, ..., orders`` (``r =
    revolutions``) of uniform samples over ``r`` revolutions (last axis), such that the
    signal is ``sum_k Re(A_k exp(i k gamma / r))``: order 0 is the mean."""
    X = np.fft.rfft(x, axis=-1) / x.shape[-1]
    A = 2 * X
    A[..., 0] = X[..., 0]
    k = min(orders * revolutions + 1, A.shape[-1])
    return A[..., :k]


def order_amplitudes(x: np.ndarray, orders: int, revolutions: int = 1) -> np.ndarray:
    """Amplitudes ``|A_k|`` of :func:`order_spectrum`: order 0 the mean, order ``k / r``
    the amplitude of ``cos(k gamma / r + .)``."""
    return np.abs(order_spectrum(x, orders, revolutions))


def order_phases_deg(x: np.ndarray, orders: int, revolutions: int = 1) -> np.ndarray:
    """Phases of :func:`order_spectrum`, deg: the signal's order ``k / r`` is
    ``|A_k| cos(k gamma / r + phase)`` (0 where the amplitude is 0)."""
    return np.degrees(np.angle(order_spectrum(x, orders, revolutions)))


@dataclass(frozen=True)
class TransmittedForces:
    """Mount forces over one period.

    Attributes
    ----------
    t : ndarray, shape (m,)
        s.
    mount_force : ndarray, shape (n_mounts, 3, m)
        Force of each mount on the ground, N.
    total_force, total_moment : ndarray, shape (3, m)
        N and N m (about A's rest position).
    orders : int
        Highest engine order of the tables.
    revolutions : int
        Crank revolutions of the period (2 for a four-stroke cycle).
    """

    t: np.ndarray
    mount_force: np.ndarray
    total_force: np.ndarray
    total_moment: np.ndarray
    orders: int = 12
    revolutions: int = 1

    @property
    def order_values(self) -> np.ndarray:
        """The engine orders of the tables: ``0, 1/r, ..., orders``."""
        return np.arange(self.orders * self.revolutions + 1) / self.revolutions

    @property
    def mean(self) -> np.ndarray:
        """The static part (order 0): the mean force per mount and axis over the period,
        N, shape (n_mounts, 3)."""
        return self.mount_force.mean(axis=-1)

    def mean_total(self) -> tuple[np.ndarray, np.ndarray]:
        """The static part (order 0) of the total force (N) and moment (N m), each (3,)."""
        return self.total_force.mean(axis=-1), self.total_moment.mean(axis=-1)

    @property
    def mount_force_dynamic(self) -> np.ndarray:
        """The dynamic part (orders > 0) of each mount's force, N, shape (n_mounts, 3, m):
        :attr:`mount_force` minus its mean."""
        return dynamic_part(self.mount_force)

    def dynamic_total(self) -> tuple[np.ndarray, np.ndarray]:
        """The dynamic parts (orders > 0) of the total force (N) and moment (N m), each
        (3, m)."""
        return dynamic_part(self.total_force), dynamic_part(self.total_moment)

    @property
    def rms(self) -> np.ndarray:
        """RMS of the dynamic part (orders > 0) per mount and axis, N, shape
        (n_mounts, 3)."""
        return np.sqrt(np.mean(self.mount_force_dynamic**2, axis=-1))

    @property
    def peak(self) -> np.ndarray:
        """Peak |force| of the dynamic part (orders > 0) per mount and axis, N, shape
        (n_mounts, 3): the largest deviation from the mean."""
        return np.abs(self.mount_force_dynamic).max(axis=-1)

    @property
    def mount_orders(self) -> np.ndarray:
        """Amplitude per mount, axis and order (:attr:`order_values`), N."""
        return order_amplitudes(self.mount_force, self.orders, self.revolutions)

    @property
    def mount_order_phases(self) -> np.ndarray:
        """Phase per mount, axis and order, deg (see :func:`order_phases_deg`)."""
        return order_phases_deg(self.mount_force, self.orders, self.revolutions)

    @property
    def total_orders(self) -> tuple[np.ndarray, np.ndarray]:
        """Amplitudes by order of the total force (N) and moment (N m)."""
        return (order_amplitudes(self.total_force, self.orders, self.revolutions),
                order_amplitudes(self.total_moment, self.orders, self.revolutions))

    def rms_total(self) -> tuple[np.ndarray, np.ndarray]:
        """RMS of the dynamic part (orders > 0) of the total force (N) and moment (N m),
        each (3,)."""
        return tuple(np.sqrt(np.mean(x**2, axis=-1)) for x in self.dynamic_total())

    def peak_total(self) -> tuple[np.ndarray, np.ndarray]:
        """Peak |.| of the dynamic part (orders > 0) of the total force (N) and moment
        (N m), each (3,)."""
        return tuple(np.abs(x).max(axis=-1) for x in self.dynamic_total())


def dynamic_part(x: np.ndarray) -> np.ndarray:
    """``x`` minus its mean over the last axis (uniform samples of one period): its
    orders > 0."""
    return x - x.mean(axis=-1, keepdims=True)


def transmitted_forces(mounts, response: PeriodicResponse, orders: int = 12,
                       revolutions: int = 1) -> TransmittedForces:
    """Mount forces from a periodic response.

    Parameters
    ----------
    mounts : sequence of mount descriptions or :class:`~enginemount.plant.mounts.MountElement`
        With numeric leaves (``Plant.mount_list()`` of a numeric plant).
    response : PeriodicResponse
    orders : int
        Highest engine order of the amplitude tables.
    revolutions : int
        Crank revolutions of the response's period.

    Returns
    -------
    TransmittedForces
        Each element's :meth:`~enginemount.plant.mounts.MountElement.force` over the
        period, their sum and the sum of their moments about A.
    """
    f = []
    moment = np.zeros((3, response.t.size))
    for m in mounts:
        el = mount_element(m)
        if getattr(el, "hysteretic", False) and response.harmonics is not None:
            fm = _harmonic_force(el, response)
        else:
            fm = el.force(response.q, response.qdot)
        f.append(fm)
        moment += el.moment(fm)
    f = np.array(f)
    return TransmittedForces(response.t, f, f.sum(axis=0), moment, orders, revolutions)


def _harmonic_force(el, response: PeriodicResponse) -> np.ndarray:
    """Force (3, m), N, of a hysteretic element from the response's harmonics."""
    Q = response.harmonics
    N = (Q.shape[1] - 1) // 2
    ls = np.arange(-N, N + 1)
    F = el.harmonic_force(Q, ls / response.period)
    return (F @ np.exp(2j * np.pi * np.outer(ls, response.t) / response.period)).real


def static_deflection(K: np.ndarray, F_static: np.ndarray, mounts):
    """Static equilibrium ``q_s = K^-1 F_static`` (6,) and each mount point's deflection,
    m, shape (n_mounts, 3): the gravity load case of :mod:`enginemount.response.static`
    (the one place where static loads are assembled); a
    :class:`~enginemount.errors.ModelError` when the mounts leave the engine free."""
    eq = static_equilibrium(LoadCase("gravity"), K, F_static, np.zeros((6, 6)), mounts)
    return eq.q, eq.deflection
