"""Ipopt's limited-memory Hessian keeps one correction pair per design variable
(:func:`enginemount.design.nlp.lbfgs_memory`): why (Ipopt's default of 6 pairs stalls on
a badly conditioned problem with as many variables as the 24-variable mount design), and
that the optimiser passes it to Ipopt."""

import casadi as ca
import numpy as np
import pytest

from enginemount.analyses.base import model_for
from enginemount.design import optimizer
from enginemount.design.nlp import IPOPT_DEFAULT_MEMORY, lbfgs_memory
from enginemount.problem import parse_problem
from test_optimize import _design_problem, small_problem


def _ill_conditioned(n, memory, condition=1e6, max_iter=200):
    """A smooth, non-quadratic problem in ``n`` variables whose Hessian's eigenvalues
    span ``condition`` (like log-damping beside log-stiffness directions), in a box and
    under four two-sided linear constraints. Returns Ipopt's status and iterations."""
    rng = np.random.default_rng(0)
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    H = Q @ np.diag(np.logspace(0, np.log10(condition), n) / np.sqrt(condition)) @ Q.T
    target = 2 * rng.normal(size=n)
    x = ca.SX.sym("x", n)
    f = 0.5 * ca.mtimes([(x - target).T, H, x - target]) + ca.sum1(ca.log(1 + ca.exp(x)))
    A = rng.normal(size=(4, n))
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": max_iter,
            "ipopt.limited_memory_max_history": memory,
            "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6}
    solver = ca.nlpsol("ill", "ipopt", {"x": x, "f": f, "g": ca.mtimes(A, x)}, opts)
    solver(x0=np.zeros(n), lbx=-3, ubx=3, lbg=-1, ubg=1)
    stats = solver.stats()
    return stats["return_status"], stats["iter_count"]


def test_memory_is_the_default_below_seven_variables_and_one_pair_per_variable_above():
    assert IPOPT_DEFAULT_MEMORY == 6
    assert [lbfgs_memory(n) for n in (1, 4, 6, 7, 24, 36)] == [6, 6, 6, 7, 24, 36]


@pytest.mark.parametrize("n", [12, 24])
def test_one_pair_per_variable_converges_in_fewer_iterations_than_the_default(n):
    """With Ipopt 3.14 (CasADi 3.8's) the default memory hits the iteration limit here;
    what the test asks is version-proof: one pair per variable converges, and in fewer
    iterations than the default memory needs (or than its limit)."""
    status_default, iterations_default = _ill_conditioned(n, IPOPT_DEFAULT_MEMORY)
    status, iterations = _ill_conditioned(n, lbfgs_memory(n))
    assert status == "Solve_Succeeded" and iterations < 100
    assert status_default != "Solve_Succeeded" or iterations_default > iterations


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
    optimizer.optimize_mounts(model_for(problem), _design_problem(problem), verify=False)
    assert seen == [8]
