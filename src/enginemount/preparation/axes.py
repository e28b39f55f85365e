"""The torque-roll axis as a line and the elastic centre of the mounts: where an engine
turns under a torque about its crank, and where a force moves it without turning it.

Both come from the 6 x 6 matrices about the frame's origin in the documented Cardan
chart, linearised about q = 0 (``q = [u, phi]``: the origin's translation and the small
rotation vector):

- **Torque-roll axis.** A free rigid body under a pure torque ``tau = e1`` (about the
  crank axis) takes the accelerations ``M^-1 [0; e1] = [a_O; alpha]``. Its angular
  acceleration ``alpha = J_G^-1 e1`` (``J_G`` the inertia tensor about the centre of mass:
  the principal axes' response to the torque) does not depend on the reference point, and
  the points that do not accelerate form the line through the centre of mass ``G`` along
  ``alpha``. ``G`` is read from the mean mass matrix: ``M_ut = -m [c]x`` (the coupling of
  the origin's translation with the rotation) gives ``c``. The line is reported as
  ``G`` (m), the unit direction of ``alpha`` and its angle to the crank axis e1 (deg).
- **Elastic centre.** A force ``F`` applied at a point ``r`` is the load ``[F; r x F]``
  about the origin; the compliance ``C = K^-1`` turns it into ``[u; phi]`` with
  ``phi = (C_pu + C_pp [r]x) F``. The elastic centre is where that rotation vanishes for
  every ``F``: ``[r]x = X`` with ``X = -C_pp^-1 C_pu``. It exists exactly when ``X`` is
  skew-symmetric (a symmetric layout, or mounts whose stiffnesses are proportional); in
  general the point is the axial vector of ``X``'s skew part (the closest ``[r]x`` to
  ``X`` in the Frobenius norm), and the symmetric part ``S`` that remains is a length: a
  force at that point turns the engine as a moment ``-S F`` would, i.e. as if applied up
  to ``max |eig S|`` away. That length is reported beside the point (0 for an exact
  elastic centre).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["TorqueRollAxis", "ElasticCentre", "torque_roll_line", "elastic_centre", "skew",
           "centre_of_mass"]


def skew(r) -> np.ndarray:
    """``[r]x``, the matrix of ``v -> r x v``."""
    x, y, z = np.asarray(r, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True)
class TorqueRollAxis:
    """The torque-roll axis: the line through ``point_m`` along ``direction``.

    Attributes
    ----------
    point_m : ndarray, shape (3,)
        The centre of mass (averaged over a revolution), frame axes, m.
    direction : ndarray, shape (3,)
        Unit vector ``J_G^-1 e1 / |J_G^-1 e1|`` (its e1 component >= 0).
    angle_to_crank_deg : float
        Angle between the axis and the crank axis e1, deg.
    """

    point_m: np.ndarray
    direction: np.ndarray
    angle_to_crank_deg: float


@dataclass(frozen=True)
class ElasticCentre:
    """The elastic centre of the mounts and how exact it is.

    Attributes
    ----------
    point_m : ndarray, shape (3,)
        Frame axes, m.
    residual_m : float
        ``max |eig S|`` (module docstring), m: 0 for an exact elastic centre.
    """

    point_m: np.ndarray
    residual_m: float


def torque_roll_line(M: np.ndarray) -> TorqueRollAxis:
    """The torque-roll axis of the (mean) mass matrix ``M`` (6, 6) about the origin."""
    M = 0.5 * (M + M.T)
    a = np.linalg.solve(M, np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0]))
    alpha = a[3:] / np.linalg.norm(a[3:])
    if alpha[0] < 0:
        alpha = -alpha
    c = centre_of_mass(M)
    angle = float(np.degrees(np.arccos(np.clip(alpha[0], -1.0, 1.0))))
    return TorqueRollAxis(c, alpha, angle)


def centre_of_mass(M: np.ndarray) -> np.ndarray:
    """The centre of mass (3,), m, of the (mean) mass matrix ``M`` (6, 6) about the
    origin: ``M_ut = -m [c]x`` (module docstring), ``m`` the mean of ``M_uu``'s
    diagonal."""
    M = 0.5 * (M + M.T)
    m = float(np.trace(M[:3, :3]) / 3)
    C = -M[:3, 3:] / m                           # [c]x
    return np.array([C[2, 1] - C[1, 2], C[0, 2] - C[2, 0], C[1, 0] - C[0, 1]]) / 2


def elastic_centre(K: np.ndarray) -> ElasticCentre | None:
    """The elastic centre of the mount stiffness ``K`` (6, 6) about the origin; None when
    ``K`` is singular (the engine is not held in some direction)."""
    K = 0.5 * (K + K.T)
    try:
        C = np.linalg.inv(K)
        X = -np.linalg.solve(C[3:, 3:], C[3:, :3])
    except np.linalg.LinAlgError:
        return None
    A = 0.5 * (X - X.T)
    S = 0.5 * (X + X.T)
    r = np.array([A[2, 1], A[0, 2], A[1, 0]])
    return ElasticCentre(r, float(np.abs(np.linalg.eigvalsh(S)).max()))
