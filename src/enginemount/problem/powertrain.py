"""Powertrain inputs whose checks need more than one key: crank counterweights (a balance
ratio, or a mass and a radius). The format is in ``docs/problem-format.md``, the physics
in :mod:`enginemount.models.consistent`.

A counterweight sits on the crank opposite its cylinder's crank pin. Given as a balance
ratio ``beta`` it balances the cylinder's rotating mass and ``beta`` of its
reciprocating mass at the crank radius ``l``::

    m_cw r_cw = (m1 + beta (m_piston + m2)) l

with ``m1``, ``m2`` the con-rod's crank-pin and piston shares (``m1 L1 = m2 L2``) and
``r_cw`` its ``radius`` (default ``l``). ``beta = 0.5`` is the classic single-cylinder
choice: half the first-order reciprocating force is left along the cylinder axis, half
turns across it. The ratio is turned into a mass when the file is read: a sweep of
``piston_mass`` does not move the counterweight (its parameters are
``engine.cylinders[i].counterweight.mass`` and ``.radius``).
"""

from __future__ import annotations

from enginemount.errors import ProblemError
from enginemount.plant.engine import Counterweight
from enginemount.problem.schema import CylinderSpec

__all__ = ["cylinder_counterweight"]


def cylinder_counterweight(cyl: CylinderSpec, i: int, crank_radius: float,
                           conrod_length: float) -> Counterweight | None:
    """The counterweight of cylinder ``i`` (module docstring), or None."""
    cw = cyl.counterweight
    if cw is None:
        return None
    where = f"engine.cylinders[{i}].counterweight"
    if (cw.balance_ratio is None) == (cw.mass is None):
        raise ProblemError(where, "give either balance_ratio (with an optional radius) or "
                                  "mass and radius")
    radius = crank_radius if cw.radius is None else cw.radius
    if cw.mass is not None and cw.radius is None:
        raise ProblemError(f"{where}.radius", "missing required key (the counterweight's "
                                              "distance from the crank axis, with its mass)")
    if not radius > 0:
        raise ProblemError(f"{where}.radius", f"must be > 0, got {radius:g}")
    if cw.mass is not None:
        if not cw.mass > 0:
            raise ProblemError(f"{where}.mass", f"must be > 0, got {cw.mass:g}")
        return Counterweight(cw.mass, radius)
    beta = cw.balance_ratio
    if not 0 <= beta <= 2:
        raise ProblemError(f"{where}.balance_ratio", f"must lie in [0, 2] (the share of the "
                                                     f"reciprocating mass balanced; 0.5 is "
                                                     f"usual), got {beta:g}")
    m2 = cyl.conrod_mass * cyl.conrod_cg / conrod_length
    m1 = cyl.conrod_mass - m2
    mass = (m1 + beta * (cyl.piston_mass + m2)) * crank_radius / radius
    if not mass > 0 and cyl.piston_mass > 0 and cyl.conrod_mass >= 0:
        # (with a bad piston or con-rod mass, the plant's checks name that key first)
        raise ProblemError(f"{where}.balance_ratio", "gives no counterweight: the cylinder "
                                                     "has no rotating con-rod mass to balance "
                                                     "at balance_ratio 0 (leave the "
                                                     "counterweight out)")
    return Counterweight(mass, radius)
