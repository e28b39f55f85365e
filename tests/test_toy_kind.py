"""Adding an analysis kind touches three places (issue 26, item 2; docs/architecture.md):
its spec class, its module with a Kind subclass, and its line in ANALYSIS_KINDS. This toy
kind is added here in exactly those three places (the registry line by monkeypatch) and
runs through the loader, the checks, the runner and the writer like any other."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
import pytest

import enginemount
from enginemount.analyses.base import AnalysisResult, Kind, header
from enginemount.errors import ProblemError
from enginemount.problem import parse_problem
from enginemount.problem.analysis import ANALYSIS_KINDS, AnalysisSpec
from enginemount.problem.context import SpecContext
from enginemount.problem.schema import Positive
from fixtures import study_view


# (1) the spec: what the user may write, and its checks against the problem
class ToySpec(AnalysisSpec):
    implementation: ClassVar[str] = "test_toy_kind:ToyKind"
    kind: Literal["toy"]
    speed_hz: Positive | None = None

    def check_against(self, ctx: SpecContext) -> None:
        super().check_against(ctx)
        self.require_speed(ctx)


# (2) the kind: its result class and its Kind
@dataclass(frozen=True)
class ToyResult(AnalysisResult):
    trace_of_M: float = 0.0

    def summary(self) -> dict:
        return self.head | {"trace_of_M_kg": self.trace_of_M}


class ToyKind(Kind):
    def run(self, problem, model, context):
        s = model.system(model.values({"speed_hz": problem.analysis.speed_hz}))
        return ToyResult(header(problem, model), float(np.trace(s.evaluate([0.0]).M[0])))


@pytest.fixture
def toy_registered(monkeypatch):
    # (3) the registry line
    monkeypatch.setitem(ANALYSIS_KINDS, "toy", ToySpec)


def _problem(**analysis):
    data = study_view("paper-engine-study", "table2-example2")
    data["analysis"] = {"kind": "toy", **analysis}
    return data


def test_a_toy_kind_runs_like_any_other(toy_registered, tmp_path):
    problem = parse_problem(_problem(speed_hz=5.0))
    result = enginemount.run(problem)
    trace = result.summary()["trace_of_M_kg"]
    assert trace > 0 and np.isfinite(trace)
    enginemount.write(result, tmp_path / "out")
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["kind"] == "toy"


def test_the_toy_spec_checks_itself_against_the_problem(toy_registered):
    with pytest.raises(ProblemError, match=r"analysis\.speed_hz: missing required key"):
        parse_problem(_problem())
    with pytest.raises(ProblemError, match=r"analysis\.speed: unknown key"):
        parse_problem(_problem(speed=5.0))
