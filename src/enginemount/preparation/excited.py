"""Which engine orders the forcing excites, and the engine's mean piston speed: the
physics behind two plausibility warnings (:mod:`enginemount.preparation.plausibility`).

The forcing ``F(t)`` of the model (the generalised force on the frame held at q = 0:
the shaking forces and moments of the moving parts, the gas torque's reaction, the
problem's loads) is sampled over the forced period (``revolutions`` revolutions) and
split into harmonics by the FFT. Order ``k`` is excited when some component of its
harmonic is above :data:`EXCITED_RTOL` times the largest harmonic of the forcing, with
moments counted as forces at the mount layout's radius (the force a moment puts on the
mounts). An inline-6 thus excites no first or second order: its harmonics there are
round-off, 1e-14 of its largest.
"""

from __future__ import annotations

import numpy as np

__all__ = ["excited_orders", "mean_piston_speed", "EXCITED_RTOL", "SAMPLES_PER_REV"]

#: A harmonic below this fraction of the largest is not excitation (round-off is 1e-14).
EXCITED_RTOL = 1e-6
#: Samples of the forcing per revolution: orders up to 64 per revolution without
#: aliasing onto the low orders that the warnings look at.
SAMPLES_PER_REV = 256


def excited_orders(model, values, revolutions: int, radius_m: float) -> np.ndarray:
    """The engine orders (per revolution, ascending; half orders for a four-stroke
    cycle) whose harmonic in the model's forcing ``F(t)`` at ``values`` is above
    :data:`EXCITED_RTOL` of the largest, order 0 left out. Moments are divided by
    ``radius_m`` (m) to compare with forces."""
    from enginemount.response.forced import over_revolutions

    system = over_revolutions(model.system(values), revolutions)
    S = SAMPLES_PER_REV * revolutions
    F = system.evaluate(np.arange(S) * (system.period / S)).F       # (S, 6)
    F = np.asarray(F, dtype=float).reshape(S, -1).copy()
    F[:, 3:] /= max(radius_m, 1e-3)
    A = np.abs(np.fft.rfft(F, axis=0))[1:S // 4]        # harmonics 1 .. S/4 - 1
    top = A.max() if A.size else 0.0
    if not top > 0:
        return np.zeros(0)
    harmonics = np.nonzero((A > EXCITED_RTOL * top).any(axis=1))[0] + 1
    return harmonics / revolutions


def mean_piston_speed(plant, speed_hz: float) -> float:
    """The mean piston speed ``2 s n = 4 r n`` (m/s) of the cylinder with the longest
    stroke ``s = 2 r`` at ``speed_hz`` revolutions per second; 0 without cylinders."""
    radii = [float(c.crank_radius) for c in plant.engine.cylinders]
    return 4.0 * max(radii, default=0.0) * speed_hz
