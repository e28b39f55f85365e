"""Benchmark: Ipopt with exact derivatives (enginemount's NLP: one reverse sweep per
speed) against the baseline a user would otherwise write, scipy.optimize.minimize
(SLSQP, finite-difference gradients), on the same NLP (objective, stability aggregate
per speed, bounds), at 4, 12, 14 and 24 design variables, in one run. Both optima go
through the same independent verification (adaptive Floquet engine on the 4x denser
grid, objective by shooting).

    python benchmarks/optimize_vs_slsqp.py [--quick | --multistart | --as-issued]

``--quick`` (the suite's check that the script runs) solves the 4-variable case only,
with Ipopt alone.

``--as-issued`` runs Ipopt alone on the cases as the issue measured them, before the
paper-engine problem got its 30 mm sag limit (the ``static_limits`` entry dropped), and
compares each optimum with the 4-variable one.

Problems: the analysis ``optimize`` of problems/paper-engine-design-study.yaml (until
the bundled studies the file optimize-paper-engine.yaml; without the study's tolerances,
which only its robust analysis reads) on a reduced grid (speeds 5.55-5.7 Hz in
0.05 Hz steps, collocation 8 x degree 3) with

* 4 variables: the bundled problem (symmetric k_z, k_y, c_z, c_y);
* 12 variables: the same mounts made individual, stiffness per mount and axis, damping
  fixed at its start (1000 N s/m): this space does not contain the 4-variable optimum;
* 14 variables: the 4-variable problem with its stiffness made individual: stiffness per
  mount and axis, and the group's c_z and c_y tied across the four mounts as in the
  4-variable problem (a space that contains the 4-variable one);
* 24 variables: stiffness and damping per mount and axis.

Both solvers start from the same design and stop at their own tolerances (Ipopt
tol 1e-8; SLSQP ftol 1e-10, maxiter 200). Ipopt is run with one round (the outer loop
off), as SLSQP has none. Printed: wall time, evaluations, the verified optimum, and the
Jacobian cost in units of one evaluation of the NLP's values, against the number of
variables, and the optimum of the symmetric design problem inside each space (an
optimum of the larger problem should be no worse than it).

The SLSQP baseline gets the NLP's constraints with their bounds, as Ipopt does
(``lbg <= g <= ubg``; before 2026-12-16 it got ``g <= 0`` for every row, which left the
static rows' lower bound, the sag limit, unenforced).
"""

from __future__ import annotations

import copy
import functools
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from enginemount.design.nlp import DesignNLP
from enginemount.design.optimizer import optimize_mounts
from enginemount.design.result import OptimizationResult
from enginemount.design.spec import design_problem
from enginemount.design.stability_test import StabilityTest
from enginemount.design.verdict import verify_optimum
from enginemount.preparation.model import model_for
from enginemount.problem import load_problem, parse_problem

ROOT = Path(__file__).resolve().parents[1]
#: Numbers of design variables of the cases (problem_data)
CASES = (4, 12, 14, 24)


def problem_data(n_vars: int, sag_limit: bool = True) -> dict:
    """The ``n_vars``-variable case (module docstring); without the bundled problem's
    ``static_limits`` if not ``sag_limit``."""
    data = copy.deepcopy(load_problem(ROOT / "problems" / "paper-engine-design-study.yaml",
                                      "optimize").source)
    data.pop("tolerances", None)        # the robust analysis' (of the symmetric mounts)
    data["analysis"].update({"speeds_hz": {"start": 5.55, "stop": 5.7, "step": 0.05},
                             "intervals": 8, "degree": 3, "max_iter": 200, "rounds": 1,
                             "starts": 1})       # local solves: as SLSQP's
    if not sag_limit:
        data["analysis"].pop("static_limits")
    if n_vars == 4:
        return data
    if n_vars not in (12, 14, 24):
        raise ValueError(f"no {n_vars}-variable case (4, 12, 14, 24)")
    sym = data["mounts"]["symmetric"]
    A2, A1, H = sym["half_length"], sym["half_width"], sym["height"]
    data["mounts"] = [{"position": [sx * A2, sy * A1, -H], "stiffness": dict(sym["stiffness"]),
                       "damping": dict(sym["damping"])} for sx in (1, -1) for sy in (1, -1)]
    design = []
    for i in range(4):
        design += [{"parameter": f"mounts[{i}].stiffness.{a}", "lower": 5.0e5, "upper": 6.0e6,
                    "start": 2.06e6} for a in "xyz"]
        if n_vars == 24:
            design += [{"parameter": f"mounts[{i}].damping.{a}", "lower": 100.0,
                        "upper": 2.0e4, "start": 1000.0} for a in "xyz"]
    if n_vars == 14:
        design += [{"parameter": [f"mounts[{i}].damping.{a}" for i in range(4)],
                    "lower": 100.0, "upper": 2.0e4, "start": 1000.0} for a in "zy"]
    data["analysis"]["design"] = design
    return data


def jacobian_cost(nlp: DesignNLP, x, speeds, weights, repeat: int = 5) -> tuple:
    """(values time, gradients time) of one NLP evaluation over ``speeds``, s: best of
    ``repeat``, caches bypassed."""
    tv, tg = [], []
    for k in range(repeat):
        xk = x * (1 + 1e-9 * (k + 1))
        nlp._cache.clear()
        t0 = time.perf_counter()
        nlp.evaluate(xk, speeds, weights)
        tv.append(time.perf_counter() - t0)
        nlp._cache.clear()
        t0 = time.perf_counter()
        nlp.evaluate(xk, speeds, weights, gradients=True)
        tg.append(time.perf_counter() - t0)
    return min(tv), min(tg)


def slsqp(model, dp, accuracy=1e-9):
    nlp = DesignNLP(model, dp)
    dm = nlp.dmap
    speeds, weights = nlp.grid()
    x0 = dm.to_x(dm.start)
    f0 = nlp.evaluate(x0, speeds, weights)[0]
    count = {"f": 0, "g": 0}

    def fun(z):
        count["f"] += 1
        return float(np.log(nlp.evaluate(z, speeds, weights)[0] / f0))

    lbg, ubg = nlp.bounds_g(len(speeds))       # the NLP's constraint bounds, as Ipopt's
    upper, lower = np.isfinite(ubg), np.isfinite(lbg)

    def cons(z):                                # SLSQP: every entry >= 0
        count["g"] += 1
        g = nlp.evaluate(z, speeds, weights)[1]
        return np.r_[ubg[upper] - g[upper], g[lower] - lbg[lower]]

    t0 = time.perf_counter()
    base = minimize(fun, x0, method="SLSQP", bounds=list(zip(dm.to_x(dm.lower),
                                                               dm.to_x(dm.upper),
                                                               strict=True)),
                    constraints=[{"type": "ineq", "fun": cons}],
                    options={"maxiter": 200, "ftol": 1e-10})
    wall = time.perf_counter() - t0
    d = np.clip(dm.to_d(base.x), dm.lower, dm.upper)
    f = nlp.evaluate(dm.to_x(d), speeds, weights)[0]
    j1 = nlp.instability_factors(dm.to_x(d), dp.speeds_hz)
    res = OptimizationResult(bool(base.success), "SLSQP: " + str(base.message),
                             str(base.message), int(base.nit), wall, dm.names, dm.start, d,
                             f0, f, (), j1, j1, None, count["f"], accuracy=accuracy)
    check = StabilityTest(model, dp, accuracy, refine=False)    # optimize_mounts' default
    return verify_optimum(model, dp, res, nlp, check, None), count


def main(quick: bool = False):
    rows = []
    for n in CASES[:1] if quick else CASES:      # --quick: the smallest case, every step
        problem = parse_problem(problem_data(n))
        model = model_for(problem)
        dp = design_problem(problem.analysis)
        t0 = time.perf_counter()
        res = optimize_mounts(model, dp)
        t_ipopt = time.perf_counter() - t0            # building the NLP included
        nlp = DesignNLP(model, dp)
        sp, w = nlp.grid()
        tv, tg = jacobian_cost(nlp, nlp.dmap.to_x(nlp.dmap.start), sp, w)
        if quick:
            base, count, t_slsqp = None, None, float("nan")
        else:
            t0 = time.perf_counter()
            base, count = slsqp(model, dp)
            t_slsqp = time.perf_counter() - t0
        rows.append((n, res, t_ipopt, tg / tv, base, count, t_slsqp))
        print_case(rows[-1])
    print("\nJacobian cost (one evaluation with all gradients / one evaluation of the values):")
    print(f"{'variables':>10s} {'exact (reverse)':>16s} {'forward FD':>12s} {'central FD':>12s}")
    for n, _, _, ratio, *_ in rows:
        print(f"{n:10d} {ratio:16.2f} {n + 1:12d} {2 * n:12d}")
    if quick:
        return
    print("\nAgainst the symmetric design inside each space (Ipopt; a global optimum of the "
          "larger problem would be no worse):")
    print(f"{'variables':>10s} {'symmetric sub-problem':>34s} {'its optimum (N^2)':>18s} "
          f"{'this optimum (N^2)':>19s} {'no worse':>9s}")
    for n, res, *_ in rows:
        label, ref = symmetric_reference(n)
        ok = res.objective_final <= ref * (1 + 1e-9)
        print(f"{n:10d} {label:>34s} {ref:18.10g} {res.objective_final:19.10g} {str(ok):>9s}")
    four = rows[0][1].objective_final
    print(f"\nAgainst the 4-variable optimum, {four:.10g} N^2 (contained in the 14- and "
          "24-variable spaces, not in the 12-variable one):")
    for n, res, *_ in rows[1:]:
        print(f"{n:10d} {res.objective_final:19.10g} N^2 {res.objective_final / four - 1:+10.2%}")


@functools.cache
def symmetric_reference(n_vars: int) -> tuple[str, float]:
    """The optimum of the symmetric design problem that lies inside the ``n_vars``-variable
    space: the bundled 4 variables (k_z, k_y, c_z, c_y of the group) inside 4, 14 and 24
    (where the group's damping is free); inside 12, where damping stays at its start, the
    group's k_z and k_y alone."""
    if n_vars in (14, 24):
        return symmetric_reference(4)
    data = problem_data(4)
    label = "k_z, k_y, c_z, c_y of the group"
    if n_vars == 12:
        data["analysis"]["design"] = data["analysis"]["design"][:2]
        label = "k_z, k_y of the group"
    problem = parse_problem(data)
    res = optimize_mounts(model_for(problem), design_problem(problem.analysis))
    return label, res.objective_final


def multistart(starts: int = 4):
    """Ipopt with ``starts`` local solves (the given start and a seeded Latin hypercube),
    at 4, 12, 14 and 24 variables: the verified optimum and the wall time."""
    print(f"\nIpopt + exact with multi-start ({starts} starts, the first the given one):")
    print(f"{'variables':>10s} {'objective (N^2)':>16s} {'verified':>9s} {'local optima':>13s} "
          f"{'wall time (s)':>14s}")
    for n in CASES:
        problem = parse_problem(problem_data(n))
        model = model_for(problem)
        dp = replace(design_problem(problem.analysis), starts=starts)
        t0 = time.perf_counter()
        res = optimize_mounts(model, dp)
        print(f"{n:10d} {res.objective_final:16.6g} {str(res.success):>9s} "
              f"{len(res.local_optima):13d} {time.perf_counter() - t0:14.1f}")


def as_issued():
    """Ipopt from the given start at 4, 12, 14 and 24 variables without the sag limit
    (the problems of the issue's table), each optimum against the 4-variable one."""
    print("\nIpopt + exact, the cases without the sag limit (as the issue measured them):")
    print(f"{'variables':>10s} {'status':>16s} {'objective (N^2)':>16s} {'verified':>9s} "
          f"{'vs 4 variables':>15s} {'wall time (s)':>14s}")
    four = None
    for n in CASES:
        problem = parse_problem(problem_data(n, sag_limit=False))
        t0 = time.perf_counter()
        res = optimize_mounts(model_for(problem), design_problem(problem.analysis))
        wall = time.perf_counter() - t0
        four = res.objective_final if four is None else four
        print(f"{n:10d} {res.solver_status:>16s} {res.objective_final:16.6g} "
              f"{str(res.success):>9s} {res.objective_final / four - 1:+15.2%} {wall:14.1f}")


def print_case(row):
    n, res, t_ipopt, ratio, base, count, t_slsqp = row
    ver = res.verification
    print(f"\nmount design, {n} variables, {len(res.j_initial)} speeds (paper engine, eps = 1/3, "
          f"consistent)")
    print(f"{'':36s} {'Ipopt + exact':>16s} {'SLSQP + FD':>16s} {'ratio':>8s}")

    def line(label, a, b, fmt, ratio_of=None):
        rb = "" if b is None else format(b, fmt)
        rr = "" if ratio_of is None or b is None else f"{ratio_of:8.2f}"
        print(f"{label:36s} {format(a, fmt):>16s} {rb:>16s} {rr}")

    vb = None if base is None else base.verification
    line("objective at optimum (N^2)", res.objective_final,
         None if base is None else base.objective_final, ".6g",
         None if base is None else base.objective_final / res.objective_final)
    line("objective by shooting (N^2)", ver.objective_by_shooting,
         None if vb is None else vb.objective_by_shooting, ".6g")
    line("max |multiplier|, 4x denser grid", ver.max_instability_factor,
         None if vb is None else vb.max_instability_factor, ".6f")
    print(f"{'verified (<= rho_max)':36s} {str(res.success):>16s} "
          f"{'' if base is None else str(base.success):>16s}")
    print(f"{'solver status':36s} {res.solver_status:>16s} "
          f"{'' if base is None else base.solver_status[:16]:>16s}")
    print(f"{'iterations (time-varying NLP)':36s} {res.iterations:16d} "
          f"{'' if base is None else str(base.iterations):>16s}")
    if res.lti is not None:
        print(f"{'  and of the LTI pre-solve':36s} {res.lti.iterations:16d}")
    evals = res.evaluations.total
    print(f"{'NLP evaluations (per speed; no LTI)':36s} {evals:16d} "
          f"{'' if count is None else str((count['f'] + count['g']) * len(res.j_initial)):>16s}")
    line("wall time (s)", t_ipopt, None if base is None else t_slsqp, ".1f",
         None if base is None else t_slsqp / t_ipopt)
    print(f"{'Jacobian cost (values evaluations)':36s} {ratio:16.2f} {n + 1:16d}")


if __name__ == "__main__":
    if "--multistart" in sys.argv:
        multistart()
    elif "--as-issued" in sys.argv:
        as_issued()
    else:
        main(quick="--quick" in sys.argv)
