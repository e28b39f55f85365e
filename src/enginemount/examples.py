"""Example systems shared by the docs, the tests and the benchmarks (as ROSS's
``*_example()`` factories): one definition of each, so that a test and a benchmark of
the same system cannot drift apart.

Each factory builds its system from scratch; the references a test checks it against
(DOP853, closed forms) stay in the test, computed from the plain numbers the example
also returns (:class:`SpringChain`'s ``K0``, ``K1``, ``eps``, ``omega``, ``damping``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from enginemount.models import PaperFormulation, build_model
from enginemount.periodic.system import PeriodicSystem
from enginemount.plant.engine import table1_plant

__all__ = ["SpringChain", "paper_engine_example", "spring_chain_example"]


def paper_engine_example(jb33: float = 8500.0, formulation=None):
    """The paper's Table 1 engine on its four symmetric mounts, as an engine model.

    Parameters
    ----------
    jb33 : float
        The crankshaft's inertia about its own axis ``J_b33``, kg m^2 (the paper's
        Figures 6 to 8 use 5666.667 and 8500).
    formulation : formulation object, optional
        Default: the paper's closed forms (:class:`~enginemount.models.PaperFormulation`).

    Returns
    -------
    EngineModel

    Examples
    --------
    >>> model = paper_engine_example(5666.667)
    >>> model.system(model.values({"speed_hz": 5.5})).n
    6
    """
    return build_model(table1_plant(jb33), formulation or PaperFormulation())


@dataclass(frozen=True)
class SpringChain:
    """A chain of ``n`` unit masses between fixed ends, ``M = I``, ``D = damping I``,
    ``K(t) = K0 + eps cos(omega t) K1`` (:func:`spring_chain_example`).

    ``K0`` is the chain's stiffness matrix (2 on the diagonal, -1 beside it), ``K1``
    the modulated part: ``e1 e1^T`` (the first spring) or ``K0`` (every spring).
    ``forcing`` is ``cos(omega t) e1`` or None.
    """

    system: PeriodicSystem
    K0: np.ndarray
    K1: np.ndarray
    eps: float
    omega: float
    damping: float
    forced: bool

    def stiffness(self, t: float) -> np.ndarray:
        """``K(t)`` as plain numbers, for a reference that does not use the system."""
        return self.K0 + self.eps * np.cos(self.omega * t) * self.K1


def spring_chain_example(n: int, eps: float = 0.3, *, every: bool = False,
                         omega: float = 2.6, damping: float = 0.002,
                         forced: bool = False) -> SpringChain:
    """A spring chain of any size with a periodic spring (issue 23's reproduction of the
    freed-memory write used n = 8; docs/general-systems.md, "A chain").

    Parameters
    ----------
    n : int
        Masses (the system has ``2 n`` states).
    eps : float
        Relative modulation of the periodic spring(s).
    every : bool
        False: only the first spring (``K1 = e1 e1^T``); True: every spring (``K1 = K0``).
    omega : float
        Modulation frequency, rad/s; the period is ``2 pi / omega``.
    damping : float
        ``D = damping I``, N s/m.
    forced : bool
        With ``F = cos(omega t) e1``.

    Returns
    -------
    SpringChain

    Examples
    --------
    >>> c = spring_chain_example(8)
    >>> c.system.n, c.system.states
    (8, 16)
    """
    t = ca.SX.sym("t")
    K0 = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K1 = K0.copy() if every else np.outer(np.eye(n)[0], np.eye(n)[0])
    K = ca.DM(K0) + eps * ca.cos(omega * t) * ca.DM(K1)
    F = ca.vertcat(ca.cos(omega * t), ca.DM.zeros(n - 1, 1)) if forced else None
    system = PeriodicSystem(M=np.eye(n), D=damping * np.eye(n), K=K, F=F,
                            period=2 * np.pi / omega, time=t)
    return SpringChain(system, K0, K1, float(eps), float(omega), float(damping), forced)
