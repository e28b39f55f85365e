"""The problem file's ``analysis`` part: one pydantic spec per analysis kind, chosen by
``analysis.kind`` (:data:`ANALYSIS_KINDS`, the one registry of kinds). The numerics that
run a kind live in :mod:`enginemount.analyses`, named by the spec's ``implementation``; a
spec only says what the user may write (the base :class:`~enginemount.problem.spec_base.
AnalysisSpec` and its hooks are in :mod:`enginemount.problem.spec_base`).

Adding a kind is three edits: (1) its spec class (a subclass of ``AnalysisSpec``, in one
of the ``spec_*`` modules or a new one), (2) its module in :mod:`enginemount.analyses`
with a subclass of :class:`enginemount.analyses.base.Kind`, (3) its line in
:data:`ANALYSIS_KINDS`. See ``docs/architecture.md``.
"""

from __future__ import annotations

from enginemount.problem.spec_balance import BalanceSpec
from enginemount.problem.spec_base import (
    AnalysisSpec,
    Integrator,
    LoadCaseSpec,
    RangeSpec,
    SeriesSpec,
    SpeedGrid,
    SpeedOrGrid,
    Speeds,
)
from enginemount.problem.spec_design import (
    AxesLimitSpec,
    DesignSpec,
    FrequencyBoundsSpec,
    ModeWindowSpec,
    OptimizeSpec,
    RatioSpec,
    Starts,
    StaticLimitSpec,
)
from enginemount.problem.spec_floquet import (
    AxisSpec,
    ChartSpec,
    InitialSpec,
    MultipliersSpec,
    SweepSpec,
    TimeHistorySpec,
)
from enginemount.problem.spec_forced import CompareSpec, ResponseOptions, ResponseSpec
from enginemount.problem.spec_robust import RobustnessSpec, SensitivitySpec, ToleranceSpec
from enginemount.problem.spec_static import ModesSpec, StaticSpec

__all__ = ["AnalysisSpec", "Integrator", "RangeSpec", "Speeds", "SpeedGrid", "SeriesSpec",
           "MultipliersSpec", "SweepSpec", "AxisSpec", "ChartSpec", "InitialSpec",
           "TimeHistorySpec", "ResponseOptions", "SpeedOrGrid", "ResponseSpec", "CompareSpec",
           "DesignSpec", "AxesLimitSpec", "StaticLimitSpec", "RatioSpec", "ModeWindowSpec",
           "FrequencyBoundsSpec", "OptimizeSpec", "ModesSpec", "LoadCaseSpec", "StaticSpec",
           "Starts", "BalanceSpec", "RobustnessSpec", "SensitivitySpec", "ToleranceSpec",
           "ANALYSIS_KINDS"]

#: Analysis kind (``analysis.kind``) -> its spec (which names the kind's implementation).
ANALYSIS_KINDS = {"multipliers": MultipliersSpec, "sweep": SweepSpec, "chart": ChartSpec,
                  "time_history": TimeHistorySpec, "response": ResponseSpec,
                  "compare": CompareSpec, "optimize": OptimizeSpec, "modes": ModesSpec,
                  "static": StaticSpec, "balance": BalanceSpec,
                  "robustness": RobustnessSpec, "sensitivity": SensitivitySpec}
