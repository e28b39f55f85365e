"""Ipopt's limited-memory Hessian keeps one correction pair per design variable
(:func:`enginemount.design.nlp.lbfgs_memory`): why (Ipopt's default of 6 pairs stalls on
a badly conditioned problem with as many variables as the 24-variable mount design), and
that the optimiser passes it to Ipopt."""

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import Bounds, LinearConstraint, minimize

from enginemount.design import optimizer
from enginemount.design.nlp import IPOPT_DEFAULT_MEMORY, lbfgs_memory
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from fixtures import design_problem, small_problem
from ipopt_memory import ill_conditioned_problem, solve_with_ipopt


def test_memory_is_the_default_below_seven_variables_and_one_pair_per_variable_above():
    assert IPOPT_DEFAULT_MEMORY == 6
    assert [lbfgs_memory(n) for n in (1, 4, 6, 7, 24, 36)] == [6, 6, 6, 7, 24, 36]


@pytest.mark.parametrize("n", [12, 24])
def test_one_pair_per_variable_reaches_the_optimum(n):
    """With one pair per variable Ipopt solves the badly conditioned problem (to its
    tolerance, or to its acceptable tolerance 1e-6), to the optimum that scipy's
    trust-constr finds independently (a convex problem: one optimum).
    That Ipopt's default memory needs more iterations (or hits its limit) is measured by
    ``benchmarks/ipopt_memory.py``: iteration counts follow the floating-point path."""
    status, _, x = solve_with_ipopt(n, lbfgs_memory(n))
    assert status in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    H, target, A = ill_conditioned_problem(n)

    def f(z):
        return 0.5 * (z - target) @ H @ (z - target) + np.logaddexp(0.0, z).sum()

    def grad(z):
        return H @ (z - target) + 1.0 / (1.0 + np.exp(-z))

    ref = minimize(f, np.zeros(n), jac=grad, method="trust-constr",
                   hess=lambda z: H + np.diag(np.exp(-np.logaddexp(0.0, z)
                                                     - np.logaddexp(0.0, -z))),
                   bounds=Bounds(-3, 3), constraints=[LinearConstraint(A, -1, 1)],
                   options={"gtol": 1e-12, "xtol": 1e-14, "maxiter": 5000})
    # the objective is convex and its minimum unique: compare values and points
    assert f(x) <= f(ref.x) + 1e-7 * (1 + abs(f(ref.x)))
    assert np.abs(x - ref.x).max() <= 1e-4


def test_the_optimiser_gives_ipopt_one_pair_per_design_variable(monkeypatch):
    """Eight design variables (individual mounts: stiffness z and y of four mounts)."""
    data = small_problem(n_design=1, max_iter=1)
    sym = data["mounts"].pop("symmetric")
    A2, A1, H = sym["half_length"], sym["half_width"], sym["height"]
    data["mounts"] = [{"position": [sx * A2, sy * A1, -H], "stiffness": dict(sym["stiffness"]),
                       "damping": dict(sym["damping"])} for sx in (1, -1) for sy in (1, -1)]
    k = sym["stiffness"]["z"]
    data["analysis"]["design"] = [
        {"parameter": f"mounts[{i}].stiffness.{ax}", "lower": 0.5 * k, "upper": 2 * k,
         "start": k} for i in range(4) for ax in "zy"]
    problem = parse_problem(data)
    seen = []
    real = ca.nlpsol

    def spy(name, plugin, nlp, opts):
        seen.append(opts["ipopt.limited_memory_max_history"])
        return real(name, plugin, nlp, opts)

    monkeypatch.setattr(ca, "nlpsol", spy)           # casadi itself: where Ipopt is built
    optimizer.optimize_mounts(model_for(problem), design_problem(problem), verify=False)
    assert seen == [8]
