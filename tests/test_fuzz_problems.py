"""Property-based test: valid problems mutated at random never give an internal error.

Each example takes a bundled problem, applies a few random mutations (wrong types, sign
flips, zeros, huge or tiny numbers, NaN and infinity, empty and nested lists, dropped
and extra keys) and runs ``enginemount check`` on it; a few dozen run the analysis too.
Every outcome must be exit 0, 2 or 3 (never 1, an internal error), a user error is one
line, and a run that exits 2 writes nothing. The budget is fixed (``max_examples``,
``derandomize``) so that the suite stays within its minutes.
"""

import contextlib
import copy
import io
import math
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from enginemount.cli import main
from enginemount.problem import load_problem

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
#: Bases for ``check`` (all bundled problems) and for ``run`` (the quick ones).
CHECK_BASES = sorted(p.stem for p in PROBLEMS.glob("*.yaml"))
#: ``study/analysis``: that analysis of a study as a file of its own (its view).
RUN_BASES = ["table2-example1-study/table2-example1", "paper-engine-study/table2-example2",
             "v-twin-study/sweep"]

_SOURCES = {name: load_problem(PROBLEMS / f"{name}.yaml").source for name in CHECK_BASES}
_SOURCES |= {name: load_problem(PROBLEMS / f"{name.split('/')[0]}.yaml",
                                name.split("/")[1]).source
             for name in RUN_BASES if "/" in name}

ODD_VALUES = [None, True, "text", "1800 rpm", [], [[]], [1, [2]], {}, {"a": 1}, 0, 0.0, -1,
              1e300, -1e300, 1e-300, math.nan, math.inf, -math.inf, 10**30, "", "nan"]


def _paths(node, prefix=()):
    """Every key path in a nested mapping/list."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*prefix, i))


def _get(node, path):
    for p in path:
        node = node[p]
    return node


@st.composite
def mutated(draw, bases):
    base = draw(st.sampled_from(bases))
    data = copy.deepcopy(_SOURCES[base])
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(data) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = _get(data, path[:-1])
        key = path[-1]
        old = parent[key]
        action = draw(st.sampled_from(["odd", "flip", "scale", "drop", "extra", "wrap",
                                       "empty"]))
        if action == "odd":
            parent[key] = draw(st.sampled_from(ODD_VALUES))
        elif action == "flip" and isinstance(old, (int, float)) and not isinstance(old, bool):
            parent[key] = -old
        elif action == "scale" and isinstance(old, (int, float)) and not isinstance(old, bool):
            parent[key] = old * draw(st.sampled_from([0, 1e-12, 1e3, 1e12]))
        elif action == "drop":
            del parent[key]
        elif action == "extra" and isinstance(old, dict):
            old[draw(st.sampled_from(["extra_key", "mass", "kind", "x"]))] = 1.0
        elif action == "wrap":
            parent[key] = [old]
        elif action == "empty":
            parent[key] = draw(st.sampled_from([[], {}, ""]))
    return data


def _cli(args):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(args)
    return code, err.getvalue()


def _check_outcome(code, err):
    assert code in (0, 2, 3), f"exit {code}: {err}"
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), err


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=mutated(CHECK_BASES))
def test_mutated_problems_check_cleanly(tmp_path, data):
    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    _check_outcome(*_cli(["check", str(f)]))


@pytest.mark.slow
@settings(max_examples=25, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=mutated(RUN_BASES))
def test_mutated_problems_run_cleanly(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("run")
    f = tmp / "p.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    out = tmp / "out"
    code, err = _cli(["run", str(f), "--out", str(out), "--no-progress", "--workers", "1"])
    _check_outcome(code, err)
    if code == 2:
        assert not out.exists()
        assert sorted(p.name for p in tmp.iterdir()) == ["p.yaml"]
