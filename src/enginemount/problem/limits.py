"""Work and memory budgets, checked before anything is allocated.

A problem may raise them under ``limits:``; the defaults keep one run within about a
gigabyte and hours, not days, on a workstation. The estimates are counts from the
spec (grid sizes, series, formulations), made without building any grid.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from enginemount.errors import ProblemError
from enginemount.problem.schema import Spec

__all__ = ["LimitsSpec", "floquet_points", "check_points", "BYTES_PER_POINT"]

#: Memory of one Floquet point of a sweep or chart while it is computed and kept: its
#: parameter vector, multipliers and bookkeeping (an estimate, about 1 kB).
BYTES_PER_POINT = 1024


class LimitsSpec(Spec):
    """``limits:``: the budgets of one run.

    Attributes
    ----------
    max_points : int
        Floquet points of a sweep (speeds x series x formulations) or a chart
        (x.num x y.num), and speeds of compare and optimize. Default 1,000,000 (about
        1 GB and, at 1,500 points/s per core, a few minutes to hours).
    max_time_history_samples : int
        Time steps of a time history (each keeps the state: 2n numbers). Default
        2,000,000 (about 200 MB for 6 DOF).
    """

    max_points: Annotated[int, Field(ge=1)] = 1_000_000
    max_time_history_samples: Annotated[int, Field(ge=1)] = 2_000_000


def floquet_points(spec, n_formulations: int, where: str = "analysis") -> tuple[int, str]:
    """Number of Floquet points a spec asks for, and the key that sets it (the spec's
    :meth:`~enginemount.problem.spec_base.AnalysisSpec.points`)."""
    n, key = spec.points(n_formulations)
    return n, f"{where}.{key}" if key else where


def _count(n) -> str:
    """A count in full up to a billion, else as ``3e+09``."""
    return f"{int(n):d}" if n < 1e9 else f"{n:.4g}"


def check_points(spec, n_formulations: int, limits: LimitsSpec,
                 where: str = "analysis") -> None:
    """:class:`ProblemError` when the points exceed ``limits.max_points``."""
    n, key = floquet_points(spec, n_formulations, where)
    if n > limits.max_points:
        gb = n * BYTES_PER_POINT / 1e9
        raise ProblemError(key, f"asks for {_count(n)} points (about {gb:.3g} GB), over the "
                                f"limit of {_count(limits.max_points)} (limits.max_points); "
                                f"use a coarser grid, or raise limits.max_points")
