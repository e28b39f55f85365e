"""A family of periodic systems at many parameter values: :func:`family_systems`.

A family is either

* a :class:`~enginemount.periodic.system.PeriodicSystem` whose coefficients depend on a
  parameter vector ``p`` (CasADi symbols left free as ``parameters=``, Functions of
  ``(t, p)``, Python callables of ``(t, p)``, which trace once): every point shares its
  coefficient Function (:meth:`~enginemount.periodic.system.PeriodicSystem.
  with_parameters`), so :func:`~enginemount.monodromy.driver.floquet_many` samples and
  steps them together;
* or a callable of named parameters returning a system (``lambda a, q: ...``), called
  at each point: each point builds its own coefficients (about 2 to 5 ms each, and no
  batching across points).

This is the seam of the sweeps and charts of a user's family (issue 27, item 3): they
turn a family and a grid of values into systems here, and run them where the run says.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from enginemount.periodic.system import PeriodicSystem

__all__ = ["family_systems"]


def _periods(period, count: int, values) -> list | None:
    if period is None:
        return None
    if callable(period):
        return [period(v) for v in values]
    periods = np.broadcast_to(np.asarray(period, dtype=float), (count,))
    return [float(T) for T in periods]


def _points(values) -> list[dict]:
    """Named values as one dict per point: a mapping of equal-length sequences (or
    scalars), or a sequence of mappings."""
    if isinstance(values, Mapping):
        arrays = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in values.items()}
        sizes = {a.size for a in arrays.values()} - {1}
        if len(sizes) > 1:
            raise ValueError(f"`values` must hold sequences of one length (or scalars), "
                             f"got lengths {sorted(a.size for a in arrays.values())}")
        count = sizes.pop() if sizes else 1
        return [{k: float(a[i] if a.size > 1 else a[0]) for k, a in arrays.items()}
                for i in range(count)]
    points = list(values)
    if not all(isinstance(p, Mapping) for p in points):
        raise TypeError("`values` of a callable family must be a mapping of names to "
                        "sequences, or a sequence of mappings")
    return [dict(p) for p in points]


def family_systems(family, values, period=None) -> list[PeriodicSystem]:
    """The systems of ``family`` at ``values``.

    Parameters
    ----------
    family : PeriodicSystem or callable
        A system with parameters (its parameter vector is replaced point by point), or a
        callable of named parameters returning a :class:`PeriodicSystem`.
    values : array_like or mapping
        For a system: parameter vectors, shape (points, n_p). For a callable: a mapping
        of parameter names to sequences of one length (scalars repeat), or a sequence of
        mappings.
    period : float, sequence or callable, optional
        For a system: the period of each point, s (a number, one per point, or a callable
        of the parameter vector); default the system's own.

    Returns
    -------
    list of PeriodicSystem

    Examples
    --------
    Mathieu's equation ``x'' + (a - 2 q cos 2t) x = 0`` at three ``(a, q)``:

    >>> import numpy as np
    >>> base = PeriodicSystem(M=1.0, D=0.0, K=lambda t, p: p[0] - 2 * p[1] * np.cos(2 * t),
    ...                       period=np.pi, parameter_values=[1.0, 0.0])
    >>> systems = family_systems(base, [[1.0, 0.1], [2.0, 0.5], [3.0, 1.0]])
    >>> len(systems), systems[2].parameter_values.tolist()
    (3, [3.0, 1.0])
    >>> systems[0].coefficients is systems[2].coefficients
    True
    """
    if isinstance(family, PeriodicSystem):
        P = np.asarray(values, dtype=float)
        P = P.reshape(-1, 1) if P.ndim == 1 and family.parameter_values.size == 1 else \
            np.atleast_2d(P)
        if P.shape[1] != family.parameter_values.size:
            raise ValueError(f"`values` must have {family.parameter_values.size} columns "
                             f"(the family's parameters), got {P.shape[1]}")
        periods = _periods(period, len(P), P)
        return [family.with_parameters(p, None if periods is None else periods[i])
                for i, p in enumerate(P)]
    if not callable(family):
        raise TypeError(f"`family` must be a PeriodicSystem or a callable returning one, got "
                        f"{type(family).__name__}")
    if period is not None:
        raise ValueError("`period` applies to a system family; a callable family gives "
                         "each system its own")
    out = []
    for point in _points(values):
        system = family(**point)
        if not isinstance(system, PeriodicSystem):
            raise TypeError(f"`family` must return a PeriodicSystem, got "
                            f"{type(system).__name__} at {point}")
        out.append(system)
    return out
