"""Benchmark: Ipopt's limited-memory Hessian with one correction pair per design variable
(:func:`enginemount.design.nlp.lbfgs_memory`) against Ipopt's default of 6 pairs, on a
smooth, badly conditioned problem with as many variables as the mount designs.

    python benchmarks/ipopt_memory.py [--quick]

Printed per size: Ipopt's status and iterations with each memory, and the ratio of
iterations (default / one pair per variable). Iteration counts follow the floating-point
path (another BLAS kernel gives other counts), so they are measured here, not asserted in
the tests; the tests check that the solution with one pair per variable is the optimum.
"""

from __future__ import annotations

import sys

import casadi as ca
import numpy as np

IPOPT_DEFAULT_MEMORY = 6


def ill_conditioned_problem(n: int, condition: float = 1e6):
    """A convex problem in ``n`` variables: ``0.5 (x - t)^T H (x - t) + sum log(1 + e^x)``
    with the eigenvalues of ``H`` spanning ``condition`` (like log-damping beside
    log-stiffness directions), in the box ``[-3, 3]^n`` and under four two-sided linear
    constraints ``-1 <= A x <= 1``. Returns ``(H, t, A)`` (seeded, reproducible)."""
    rng = np.random.default_rng(0)
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    H = Q @ np.diag(np.logspace(0, np.log10(condition), n) / np.sqrt(condition)) @ Q.T
    target = 2 * rng.normal(size=n)
    A = rng.normal(size=(4, n))
    return H, target, A


def solve_with_ipopt(n: int, memory: int, max_iter: int = 200):
    """Ipopt (limited-memory Hessian with ``memory`` pairs) on
    :func:`ill_conditioned_problem`: ``(status, iterations, x)``."""
    H, target, A = ill_conditioned_problem(n)
    x = ca.SX.sym("x", n)
    f = 0.5 * ca.mtimes([(x - target).T, H, x - target]) + ca.sum1(ca.log(1 + ca.exp(x)))
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": max_iter,
            "ipopt.limited_memory_max_history": memory,
            "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6}
    solver = ca.nlpsol("ill", "ipopt", {"x": x, "f": f, "g": ca.mtimes(A, x)}, opts)
    sol = solver(x0=np.zeros(n), lbx=-3, ubx=3, lbg=-1, ubg=1)
    stats = solver.stats()
    return stats["return_status"], stats["iter_count"], np.asarray(sol["x"]).ravel()


def main(argv: list[str]) -> int:
    sizes = [12] if "--quick" in argv else [12, 24, 36]
    print(f"{'n':>3}  {'default (6 pairs)':>28}  {'one pair per variable':>28}  ratio")
    for n in sizes:
        s0, i0, _ = solve_with_ipopt(n, IPOPT_DEFAULT_MEMORY)
        s1, i1, _ = solve_with_ipopt(n, n)
        print(f"{n:>3}  {s0:>20} {i0:>5} it  {s1:>20} {i1:>5} it  {i0 / i1:5.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
