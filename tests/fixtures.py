"""The suite's shared example engines and systems, in one module (as ROSS's
``*_example()`` factories): a test takes them from here, never from another test module.

What a benchmark or the docs share with the tests lives in the package,
:mod:`enginemount.examples` (the spring chain, the paper's engine); this module holds the
rest, each with the test module that checks it named in its docstring or comment.
"""

from __future__ import annotations

import copy
import os
import signal
from pathlib import Path

import casadi as ca
import numpy as np
import yaml
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from enginemount import PeriodicSystem
from enginemount.design import aggregate
from enginemount.design.problem import DesignProblem, DesignVariable
from enginemount.examples import paper_engine_example, spring_chain_example  # noqa: F401
from enginemount.execution.checkpoint import RESULT_FIELDS

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"

# -- textbook systems (tests/test_error_bounds.py, test_first_order.py) --------------------

T_MEISSNER = np.pi


def meissner(a: float, b: float, d: float, breakpoints=None, callable_k: bool = False):
    """``x'' + K(t) x = 0``, ``K = a + b`` for ``t mod T < d T``, ``a - b`` after."""
    T = T_MEISSNER
    if callable_k:
        def K(t):
            return a + b if np.mod(t, T) < d * T else a - b

        return PeriodicSystem(M=1.0, D=0.0, K=K, period=T, breakpoints=breakpoints)
    t = ca.SX.sym("t")
    K = ca.if_else(ca.fmod(t, T) < d * T, a + b, a - b)
    return PeriodicSystem(M=1.0, D=0.0, K=K, period=T, time=t, breakpoints=breakpoints)


def meissner_exact(a: float, b: float, d: float) -> np.ndarray:
    """The monodromy as the product of the two pieces' ``expm``."""
    A1 = np.array([[0.0, 1.0], [-(a + b), 0.0]])
    A2 = np.array([[0.0, 1.0], [-(a - b), 0.0]])
    return expm(A2 * (1 - d) * T_MEISSNER) @ expm(A1 * d * T_MEISSNER)


#: The Markus-Yamabe matrix: eigenvalues with negative real parts at every t, yet
#: unstable (closed-form monodromy in tests/test_first_order.py).
def markus_yamabe(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[-1 + 1.5 * c * c, 1 - 1.5 * s * c], [-1 - 1.5 * s * c, -1 + 1.5 * s * s]])


# -- the spring chain (tests/test_native_memory.py) -----------------------------------------

OMEGA, DAMPING = 2.6, 0.002


def chain(n: int, eps: float = 0.3):
    """:func:`enginemount.examples.spring_chain_example` (the first spring periodic) as
    ``(system, K0, K1)``."""
    c = spring_chain_example(n, eps, omega=OMEGA, damping=DAMPING)
    return c.system, c.K0, c.K1


def dop853_monodromy(n: int, K0, K1, eps: float) -> np.ndarray:
    def rhs(t, x):
        X = x.reshape(2 * n, 2 * n)
        q, v = X[:n], X[n:]
        K = K0 + eps * np.cos(OMEGA * t) * K1
        return np.vstack([v, -DAMPING * v - K @ q]).ravel()

    sol = solve_ivp(rhs, (0.0, 2 * np.pi / OMEGA), np.eye(2 * n).ravel(), method="DOP853",
                    rtol=1e-12, atol=1e-13)
    assert sol.success
    return sol.y[:, -1].reshape(2 * n, 2 * n)


# -- a principal-axis engine on four mounts (tests/test_mount_models.py) -------------------

#: the bilinear curve of tests/test_mount_models.py: N/m, N/m, m.
K1, K2, KINK = 2e5, 4e5, -0.0005       # bilinear: soft near rest, progressive beyond the kink
NODES = [-0.003, -0.002, -0.0012, -0.0007, KINK, 0.0, 0.001]


def bilinear(u):
    """The bilinear curve written out, N: K1 above the kink, K2 below."""
    return np.where(u >= KINK, K1 * u, K1 * KINK + K2 * (u - KINK))


def engine(mounts, kind="modes", **top):
    """A principal-axis engine (crank on the CoM line, pistons symmetric): gravity is a
    vertical force on the e3 axis, so on symmetric mounts it only heaves."""
    return {
        "name": "mm", "formulation": "consistent",
        "engine": {"frame": {"mass": 100.0, "inertia": [[4.0, 0, 0], [0, 7.0, 0], [0, 0, 6.0]]},
                   "crankshaft": {"mass": 10.0,
                                  "inertia": [[0.02, 0, 0], [0, 0.2, 0], [0, 0, 0.2]]},
                   "crank_radius": 0.04, "conrod_length": 0.14,
                   "cylinders": [{"piston_mass": 0.4, "offset": 0.1, "phase_deg": 0},
                                 {"piston_mass": 0.4, "offset": -0.1, "phase_deg": 180}]},
        "mounts": mounts, "analysis": {"kind": kind}, **top}


def mount_list(**extra):
    return [{"position": [sx * 0.3, sy * 0.2, -0.1], "stiffness": {"x": 1e5, "y": 1e5,
                                                                  "z": 2e5}, **extra}
            for sx in (1, -1) for sy in (1, -1)]


# -- the paper engine's small design problem (tests/test_optimize.py) ----------------------

def paper_design(analysis: str = "optimize") -> dict:
    """Analysis ``analysis`` of ``problems/paper-engine-design-study.yaml`` (the paper
    engine, eps = 1/3, lightly damped) as a file of its own, without the study's
    ``tolerances``, which only its ``optimize-robust`` reads: the nominal ``optimize`` is
    what ``optimize-paper-engine.yaml`` held."""
    return study_view("paper-engine-design-study", analysis, drop=("tolerances",))


def small_problem(n_design=2, formulation="paper", **analysis):
    """The paper engine (eps = 1/3), lightly damped, on a small grid and mesh."""
    data = paper_design()
    data["formulation"] = formulation
    data["analysis"].update({"speeds_hz": [5.35, 5.45], "intervals": 8, "degree": 3,
                             "max_iter": 40, "starts": 1, **analysis})   # local by default
    data["analysis"]["design"] = data["analysis"]["design"][:n_design]
    for key in ("lti_presolve", "static_limits"):      # the bundled problem's extras
        if key not in analysis:
            data["analysis"].pop(key, None)
    return data


def design_problem(problem, **kw):
    spec = problem.analysis
    return DesignProblem(tuple(DesignVariable(d.parameter, d.lower, d.upper, d.start)
                               for d in spec.design), tuple(spec.speeds()),
                         intervals=spec.intervals, degree=spec.degree, max_iter=spec.max_iter,
                         **kw)


def sigint_inside_solve(monkeypatch, evaluations_before):
    """Send SIGINT to this process from inside a multiplier evaluation of Ipopt's solve
    (the model's Python callback: where a KeyboardInterrupt used to be swallowed)."""
    calls = {"n": 0}
    original = aggregate.StabilityAggregate.eval

    def eval_then_interrupt(self, arg):
        calls["n"] += 1
        if calls["n"] == evaluations_before + 1:
            os.kill(os.getpid(), signal.SIGINT)
        return original(self, arg)

    monkeypatch.setattr(aggregate.StabilityAggregate, "eval", eval_then_interrupt)
    return calls


# -- Floquet points on executors (tests/test_executors.py) ---------------------------------

def points(model, speeds):
    return [model.values({"speed_hz": f}) for f in speeds]


def assert_same(a, b, monodromy=True):
    """Every field of every result the same, bit for bit (and of the same type)."""
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        for f in RESULT_FIELDS + ("accuracy",):
            if f == "monodromy" and not monodromy:
                continue
            u, v = getattr(x, f), getattr(y, f)
            assert np.array_equal(u, v), f
            if u is not None:
                assert type(np.asarray(u).item(0)) is type(np.asarray(v).item(0)), f


# -- a cylinder-pressure table (tests/test_powertrain.py, test_study.py) --------------------


def pressure_table(peak):
    """A plausible four-stroke table (peak ``peak`` Pa a little after firing TDC) on
    a 2 deg grid near TDC."""
    a = np.r_[np.arange(0, 62, 2), np.arange(70, 720, 30), np.arange(660, 722, 2)]
    a = np.unique(a)
    p = 1e5 + (peak - 1e5) * np.exp(-(((a + 360) % 720 - 375) / 25.0) ** 2)
    return {"crank_angle_deg": a.tolist(), "pressure_Pa": p.tolist()}


# -- the bundled studies' analyses as files of their own (docs/problem-format.md) ---------

def study_view(study: str, analysis: str, drop=()) -> dict:
    """Analysis ``analysis`` of ``problems/<study>.yaml`` as a single-analysis mapping (its
    view: the study's keys with ``analysis:`` set to that entry, what its results folder's
    ``problem.yaml`` holds), a fresh copy without the top-level keys ``drop``."""
    from enginemount.problem import load_problem

    data = copy.deepcopy(load_problem(PROBLEMS / f"{study}.yaml", analysis).source)
    for key in drop:
        data.pop(key, None)
    return data


def study_file(tmp_path: Path, study: str, analysis: str, edit=None, drop=()) -> Path:
    """:func:`study_view`, edited in place by ``edit(data)``, written to ``tmp_path``."""
    data = study_view(study, analysis, drop)
    if edit is not None:
        edit(data)
    path = tmp_path / f"{study}-{analysis}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def inline4(analysis: str = "modes") -> dict:
    """The physical inline-4 of ``problems/inline4-study.yaml`` (engine, mounts, no gas)
    without the study's second-order roll torque (``loads``) and load cases: the bare
    engine on its mounts that the tests build on (a study's analysis ``analysis``)."""
    return study_view("inline4-study", analysis, drop=("loads", "load_cases"))
