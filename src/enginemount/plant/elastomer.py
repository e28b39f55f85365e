"""The elastomer mount: per-axis springs and dashpots, a hysteretic loss factor, tables
of dynamic stiffness and loss factor over frequency, and a nonlinear force-deflection
curve per axis (``docs/mounts.md``).

One element (:class:`ElastomerMount`, mount type ``"elastomer"``) carries all of it:

* ``stiffness``: the storage stiffness at zero frequency, N/m: the static stiffness, or
  for an axis with a ``curve`` its tangent at the operating point (set by
  :mod:`enginemount.response.operating`);
* ``damping``: viscous dashpots, N s/m, as on a linear mount;
* ``loss_factor``: a constant loss factor ``eta`` per axis: the complex stiffness
  ``k (1 + i eta sign(w))`` at every harmonic ``w`` of a forced response (0 at zero
  frequency: the mean deflection meets only ``k``);
* ``dynamic``: a :class:`~enginemount.plant.curves.DynamicTable`, which replaces ``k`` by
  ``k'(f)`` and ``eta`` by ``eta(f)`` on the axes it tabulates, at ``f > 0``;
* ``curves``: a :class:`~enginemount.plant.curves.MountCurve` or None per axis, for the
  static load cases (``static_force``, ``tangent``);
* ``standin_hz``: per axis the frequency ``f_r`` (Hz, 0: none) of the time-domain
  stand-in of the hysteretic part, the dashpot ``c_eq = k'(f_r) eta(f_r) / (2 pi f_r)``
  (:meth:`equivalent_damping`; ``f_r`` is chosen by
  :mod:`enginemount.response.operating`). ``f_r`` is data; ``c_eq`` follows the
  parameters ``stiffness`` and ``loss_factor`` (on axes without tables), so a sweep,
  a chart or the optimiser that changes them changes the stand-in too.

In the time domain (``K``, ``C``, ``force``: the model's matrices, Floquet stability,
time histories, the optimiser) the element is a linear spring ``stiffness`` with the
dashpot ``damping + c_eq``. In the frequency domain (``complex_stiffness``,
``harmonic_force``: harmonic balance and its transmitted forces) it is the complex
stiffness plus the viscous dashpot alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.plant.engine import Damping3, Stiffness3, Vector3
from enginemount.plant.mounts import MountElement, register_mount
from enginemount.plant.parameters import fixed, quantity

__all__ = ["LossFactor3", "ElastomerMount"]


@dataclass(frozen=True)
class LossFactor3(Vector3):
    """Per-axis loss factors of a mount (dimensionless)."""

    x: object = quantity("1")
    y: object = quantity("1")
    z: object = quantity("1")


def _floats(v) -> np.ndarray:
    return np.array([float(x) for x in v.as_list()])


@register_mount
@dataclass(frozen=True)
class ElastomerMount(MountElement):
    """An elastomer mount at a frame point (see the module docstring).

    Examples
    --------
    >>> import numpy as np
    >>> from enginemount.plant.engine import Vector3
    >>> m = ElastomerMount(Vector3(0.0, 0.0, -0.1), Stiffness3(1e5, 1e5, 2e5),
    ...                    Damping3(0.0, 0.0, 0.0), LossFactor3(0.1, 0.1, 0.2))
    >>> m.complex_stiffness(np.array([-10.0, 0.0, 10.0]))[2].tolist()
    [(200000-40000j), (200000+0j), (200000+40000j)]
    """

    kind = "elastomer"

    position: Vector3
    stiffness: Stiffness3
    damping: Damping3
    loss_factor: LossFactor3
    dynamic: object = fixed(None)
    curves: tuple = fixed((None, None, None))
    standin_hz: tuple = fixed((0.0, 0.0, 0.0))

    def leaves(self) -> list:
        return [*self.position.as_list(), *self.stiffness.as_list(), *self.damping.as_list(),
                *self.loss_factor.as_list()]

    # ---------------------------------------------------------------- time domain
    def equivalent_damping(self) -> list:
        """The stand-in dashpots ``k'(f_r) eta(f_r) / (2 pi f_r)`` per axis, N s/m
        (numbers or CasADi expressions of ``stiffness`` and ``loss_factor``)."""
        out = []
        for a in range(3):
            f = float(self.standin_hz[a])
            if f <= 0:
                out.append(0.0)
                continue
            k, eta = self.stiffness.as_list()[a], self.loss_factor.as_list()[a]
            if self.dynamic is not None:
                ks, es = self.dynamic.storage(a, f), self.dynamic.loss(a, f)
                k = float(ks) if ks is not None else k
                eta = float(es) if es is not None else eta
            out.append(k * eta / (2 * np.pi * f))
        return out

    def _c(self, ops):
        return ops.vector([c + e for c, e in zip(self.damping.as_list(),
                                                 self.equivalent_damping(), strict=True)])

    def K(self, ops=None):
        ops = ops or self.ops()
        return ops.congruence(self.T(ops), ops.vector(self.stiffness.as_list()))

    def C(self, ops=None):
        """Viscous damping plus the equivalent damping of the hysteretic part."""
        ops = ops or self.ops()
        return ops.congruence(self.T(ops), self._c(ops))

    def force(self, q, qdot, ops=None):
        """Time-domain force on the ground (the stand-in): ``k T q + (c + c_eq) T q'``."""
        ops = ops or self.ops(q, qdot)
        T = self.T(ops)
        return (ops.scaled(ops.vector(self.stiffness.as_list()), T, q)
                + ops.scaled(self._c(ops), T, qdot))

    # ---------------------------------------------------------------- frequency domain
    @property
    def hysteretic(self) -> bool:
        """True if the mount has a loss factor or a dynamic table (numeric leaves)."""
        return self.dynamic is not None or bool(np.any(_floats(self.loss_factor) != 0))

    @property
    def nonlinear(self) -> bool:
        """True if some axis has a force-deflection curve."""
        return any(c is not None for c in self.curves)

    def viscous_damping(self) -> np.ndarray:
        """The dashpots alone (3,), N s/m, without the stand-in."""
        return _floats(self.damping)

    def storage_and_loss(self, f_hz) -> tuple[np.ndarray, np.ndarray]:
        """``k'(f)`` (N/m) and ``eta(f)``, each (3, L), at frequencies ``f_hz`` (L,), Hz
        (signed; the table is read at ``|f|``)."""
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        k = np.repeat(_floats(self.stiffness)[:, None], f.size, axis=1)
        eta = np.repeat(_floats(self.loss_factor)[:, None], f.size, axis=1)
        if self.dynamic is not None:
            for a in range(3):
                ka, ea = self.dynamic.storage(a, f), self.dynamic.loss(a, f)
                if ka is not None:
                    k[a] = np.where(f != 0, ka, k[a])
                if ea is not None:
                    eta[a] = ea
        return k, eta

    def complex_stiffness(self, f_hz) -> np.ndarray:
        """``k'(f) (1 + i eta(f) sign(f))`` per axis, (3, L) complex, N/m: at ``f = 0``
        the static stiffness; ``k(-f)`` is the conjugate of ``k(f)``."""
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        k, eta = self.storage_and_loss(f)
        return k * (1 + 1j * eta * np.sign(f)[None, :])

    def harmonic_force(self, Q: np.ndarray, f_hz) -> np.ndarray:
        """Complex force amplitudes on the ground, (3, L), N, of the displacement
        harmonics ``Q`` (6, L) at frequencies ``f_hz`` (L,): ``(k* + i w c) T Q``."""
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        u = np.asarray(self.T(), dtype=float) @ Q
        w = 2 * np.pi * f
        return (self.complex_stiffness(f) + 1j * w[None, :] * self.viscous_damping()[:, None]) * u

    # ---------------------------------------------------------------- static curves
    def static_force(self, deflection) -> np.ndarray:
        """Force on the support (3,), N, at a static deflection (3,), m: the curve on an
        axis that has one, ``k * deflection`` on the others."""
        d = np.asarray(deflection, dtype=float)
        k = _floats(self.stiffness)
        return np.array([float(c(d[a])) if c is not None else k[a] * d[a]
                         for a, c in enumerate(self.curves)])

    def tangent(self, deflection) -> np.ndarray:
        """Tangent stiffness (3,), N/m, at a static deflection (3,), m."""
        d = np.asarray(deflection, dtype=float)
        k = _floats(self.stiffness)
        return np.array([float(c.tangent(d[a])) if c is not None else k[a]
                         for a, c in enumerate(self.curves)])
