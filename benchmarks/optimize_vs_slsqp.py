"""Benchmark: Ipopt with exact CasADi derivatives against the baseline a user would
otherwise write, scipy.optimize.minimize (SLSQP, finite-difference gradients), on the
same objective and constraints, in one run. Prints the optimum reached, objective
evaluations and wall time, with ratios.

    python benchmarks/optimize_vs_slsqp.py

Problem: problems/optimize-paper-engine.yaml on a reduced grid (speeds 5.55-5.7 Hz in
0.05 Hz steps, collocation 8 x degree 3) so that the baseline finishes in minutes.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import yaml
from scipy.optimize import minimize

from enginemount.analyses.base import model_for
from enginemount.design.optimizer import (
    DesignProblem,
    DesignVariable,
    design_functions,
    optimize_mounts,
)
from enginemount.problem import parse_problem


def load():
    text = (Path(__file__).resolve().parents[1] / "problems" / "optimize-paper-engine.yaml") \
        .read_text().replace("e6", "e+6").replace("e5", "e+5").replace("e4", "e+4")
    data = yaml.safe_load(text)
    data["analysis"].update({"speeds_hz": {"start": 5.55, "stop": 5.7, "step": 0.05},
                             "intervals": 8, "degree": 3})
    problem = parse_problem(data)
    spec = problem.analysis
    dp = DesignProblem(tuple(DesignVariable(d.parameter, d.lower, d.upper, d.start)
                             for d in spec.design), tuple(float(f) for f in spec.speeds()),
                       rho_max=spec.rho_max, intervals=8, degree=3, max_iter=100)
    return model_for(problem), dp


def main():
    model, dp = load()
    t0 = time.perf_counter()
    res = optimize_mounts(model, dp, verify=False)
    t_ipopt = time.perf_counter() - t0     # includes building the NLP

    f, g, _, _, nlp = design_functions(model, dp)
    scale = nlp.scale
    count = {"f": 0, "g": 0}

    def fun(z):
        count["f"] += 1
        return float(f(z * scale)) / res.objective_initial

    def cons(z):
        count["g"] += 1
        return dp.rho_max - np.array(g(z * scale)).ravel()

    z0 = nlp.start / scale
    bounds = list(zip(nlp.lower / scale, nlp.upper / scale, strict=True))
    t0 = time.perf_counter()
    base = minimize(fun, z0, method="SLSQP", bounds=bounds,
                    constraints=[{"type": "ineq", "fun": cons}],
                    options={"maxiter": 200, "ftol": 1e-10})
    t_slsqp = time.perf_counter() - t0
    x_s = base.x * scale
    j_s = float(np.array(g(x_s)).max())
    f_s = float(f(x_s))

    print("mount design, 4 variables, 4 speeds (paper engine, eps = 1/3, consistent)")
    print(f"{'':34s} {'Ipopt + AD':>16s} {'SLSQP + FD':>16s} {'ratio':>8s}")
    print(f"{'objective at optimum (N^2)':34s} {res.objective_final:16.6g} {f_s:16.6g} "
          f"{f_s / res.objective_final:8.3f}")
    print(f"{'max |multiplier| at optimum':34s} {res.j_final.max():16.6f} {j_s:16.6f}")
    print(f"{'converged':34s} {str(res.success):>16s} {str(base.success):>16s}")
    print(f"{'objective evaluations':34s} {res.objective_evaluations:16d} {count['f']:16d} "
          f"{count['f'] / max(res.objective_evaluations, 1):8.1f}")
    print(f"{'constraint evaluations':34s} {'(with gradients)':>16s} {count['g']:16d}")
    print(f"{'wall time (s)':34s} {t_ipopt:16.2f} {t_slsqp:16.2f} {t_slsqp / t_ipopt:8.1f}")
    print("design:", dict(zip(nlp.names, np.round(res.optimum, 1), strict=True)), "vs",
          dict(zip(nlp.names, np.round(x_s, 1), strict=True)))


if __name__ == "__main__":
    main()
