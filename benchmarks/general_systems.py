"""Speed off the engine path (issue 27, item 5), each ratio measured in one run.

    python benchmarks/general_systems.py [--quick]

1. A family of 200 two-DOF systems (two coupled oscillators, both springs modulated,
   ``K = K0 + eps cos(w t) I``, a grid of 20 ``eps`` x 10 ``w``), its coefficient a
   Python callable of ``(t, p)``, traced once into CasADi; the points share it
   (``with_parameters``). ``floquet_many`` in one call and a loop of ``floquet`` at
   accuracy 1e-8, against DOP853 one point at a time: a hand-written numpy right-hand
   side (rtol 1e-10, atol 1e-12) and ``benchmarks/reference_adaptive.py`` (the same
   tolerances, ``P(t)`` from the system). Also 200 systems each built from its own CasADi
   expression (what a loop over ``PeriodicSystem(...)`` gives), construction included.
2. Spring chains of n = 10, 25, 50 and 100 unit masses (2n states), one spring
   modulated and all springs modulated: ``floquet`` at accuracy 1e-10, the first call on
   a new system against the best of three repeats, and DOP853 on the matrix equation at
   rtol 1e-10, 1e-12 and 2.3e-14 (its tightest). True errors against ``floquet`` at 40
   steps (Gauss-Legendre order 16, agreeing with DOP853 at its tightest to 1e-14).

Timings alternate the configurations and keep the fastest of several runs (this VM's
timings vary by up to a factor of two between minutes). ``--quick`` runs every part on a
few points, to check that the benchmark runs (the test suite does), not to measure.
"""

from __future__ import annotations

import sys
import time

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from enginemount import PeriodicSystem, floquet, floquet_many
from enginemount.examples import spring_chain_example
from reference_adaptive import monodromy_adaptive

W1, W2, KAPPA, C = 1.0, 1.7, 0.3, 0.01
K0_2 = np.array([[W1**2 + KAPPA, -KAPPA], [-KAPPA, W2**2 + KAPPA]])


def two_dof_stiffness(t, p):
    """``K(t)`` of the two-DOF family at ``p = (eps, w)``: numpy only, so it traces."""
    eps, w = p[0], p[1]
    k = eps * np.cos(w * t)
    return [[W1**2 + KAPPA + k, -KAPPA], [-KAPPA, W2**2 + KAPPA + k]]


def two_dof_dop853(eps, w, rtol):
    def rhs(t, x):
        X = x.reshape(4, 4)
        q, v = X[:2], X[2:]
        return np.vstack([v, -C * v - (K0_2 + eps * np.cos(w * t) * np.eye(2)) @ q]).ravel()

    sol = solve_ivp(rhs, (0.0, 2 * np.pi / w), np.eye(4).ravel(), method="DOP853",
                    rtol=rtol, atol=rtol * 1e-2)
    return sol.y[:, -1].reshape(4, 4)


#: Processor time (s) of the fastest run of each configuration, next to the wall-clock
#: times: on a machine shared with other jobs a short run and a long one lose different
#: shares of the wall clock to them, their processor times much less.
CPU: dict = {}


def _best(fn, runs: int, key: str | None = None):
    best, out = np.inf, None
    for _ in range(runs):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        best = min(best, time.perf_counter() - t0)
        if key is not None:
            CPU[key] = min(CPU.get(key, np.inf), time.process_time() - c0)
    return best, out


def _err(ref, b) -> float:
    ref, b = np.sort_complex(ref), np.sort_complex(b)
    return float(np.abs(ref - b).max())


def family(quick: bool):
    eps = np.linspace(0.05, 0.6, 4 if quick else 20)
    w = np.linspace(1.5, 4.0, 5 if quick else 10)
    grid = [(e, o) for e in eps for o in w]
    base = PeriodicSystem(M=np.eye(2), D=C * np.eye(2), K=two_dof_stiffness,
                          period=2 * np.pi / grid[0][1], parameter_values=grid[0])
    systems = [base.with_parameters(p, period=2 * np.pi / p[1]) for p in grid]
    floquet_many(systems[:3])                       # warm: imports, kernels, the twin
    t = ca.SX.sym("t")

    def naive():
        built = [PeriodicSystem(M=np.eye(2), D=C * np.eye(2), period=2 * np.pi / o, time=t,
                                K=ca.DM(K0_2) + e * ca.cos(o * t) * ca.DM.eye(2))
                 for e, o in grid]
        return floquet_many(built, accuracy=1e-8)

    times = {label: np.inf for label in ("many", "loop", "naive", "dop853")}
    for _ in range(2 if quick else 3):              # alternating, the fastest kept
        tm, many = _best(lambda: floquet_many(systems, accuracy=1e-8), 1, "many")
        tl, loop = _best(lambda: [floquet(s, accuracy=1e-8) for s in systems], 1, "loop")
        tn, _ = _best(naive, 1, "naive")
        td, dop = _best(lambda: [two_dof_dop853(e, o, 1e-10) for e, o in grid], 1,
                        "dop853")
        for key, value in (("many", tm), ("loop", tl), ("naive", tn), ("dop853", td)):
            times[key] = min(times[key], value)
    td = times["dop853"]
    ta, _ = _best(lambda: [monodromy_adaptive(s, rtol=1e-10, atol=1e-12) for s in systems], 1)
    ref = [np.linalg.eigvals(two_dof_dop853(e, o, 1e-13)) for e, o in grid]
    e_ours = max(_err(r, m.multipliers) for r, m in zip(ref, many, strict=True))
    e_dop = max(_err(r, np.linalg.eigvals(X)) for r, X in zip(ref, dop, strict=True))
    same = all(np.array_equal(a.multipliers, b.multipliers) for a, b in zip(many, loop,
                                                                           strict=True))
    g = len(grid)
    how = "its compiled twin (in the compile cache)" if base.sampler.rows is not None else \
        "CasADi's virtual machine (no twin compiled yet)"
    print(f"1. Family of {g} two-DOF systems (a traced Python K(t, p), shared), accuracy 1e-8;"
          f" K sampled by {how}")
    print(f"   DOP853 one at a time, numpy rhs:      {td:7.3f} s ({1e3 * td / g:.2f} ms a point)"
          f"   largest true error {e_dop:.1e}")
    print(f"   DOP853, reference_adaptive.py:        {ta:7.3f} s ({1e3 * ta / g:.2f} ms a point)")
    for label, key in (("floquet_many, one call", "many"), ("floquet, a loop", "loop"),
                       ("own systems built + floquet_many", "naive")):
        tt = times[key]
        print(f"   {label:34s} {tt:7.3f} s ({1e3 * tt / g:.3f} ms a point): {td / tt:6.1f}x"
              f" the numpy-rhs DOP853, {ta / tt:6.1f}x reference_adaptive (target 50x)")
    cd = CPU["dop853"]
    print(f"   processor time, fastest run: DOP853 {cd:.3f} s; floquet_many {CPU['many']:.4f} s:"
          f" {cd / CPU['many']:.1f}x; the loop {CPU['loop']:.3f} s: {cd / CPU['loop']:.1f}x;"
          f" own systems {CPU['naive']:.3f} s: {cd / CPU['naive']:.1f}x")
    print(f"   floquet_many against the loop: {times['loop'] / times['many']:.1f}x faster a point"
          f" (target >= 1), identical multipliers: {same}; largest true error {e_ours:.1e}")


def chain(n: int, every: bool, eps: float = 0.3, omega: float = 2.6):
    """The spring chain of :func:`enginemount.examples.spring_chain_example` (the tests'
    chain), its first spring (or every spring) modulated."""
    c = spring_chain_example(n, eps, every=every, omega=omega)
    return c.system, c.K0, c.K1


def chain_dop853(n, K0, K1, rtol, eps=0.3, omega=2.6):
    def rhs(t, x):
        X = x.reshape(2 * n, 2 * n)
        q, v = X[:n], X[n:]
        return np.vstack([v, -0.002 * v - (K0 + eps * np.cos(omega * t) * K1) @ q]).ravel()

    sol = solve_ivp(rhs, (0.0, 2 * np.pi / omega), np.eye(2 * n).ravel(), method="DOP853",
                    rtol=rtol, atol=rtol * 1e-2)
    return sol.y[:, -1].reshape(2 * n, 2 * n)


def cpu_ratios(n: int, every: bool) -> str:
    """DOP853's processor time at each tolerance over ours (fastest runs)."""
    ours = CPU[f"ours{n}{every}"]
    return ", ".join(f"{CPU[f'dop{n}{every}{rtol}'] / ours:.1f}x"
                     for rtol in (1e-10, 1e-12, 2.3e-14))


def chains(quick: bool):
    floquet(chain(3, False)[0])                     # imports and kernels, not the point
    print("2. Spring chains: floquet at accuracy 1e-10 (monodromy, multipliers, error estimate)"
          " against DOP853 on the matrix equation (the monodromy only); errors max |X - X_ref|"
          " / max |X_ref| against floquet at 40 steps (DOP853 cannot reach it: rtol 2.3e-14 is"
          " its tightest)")
    print("     n  modulated   floquet: first   repeat   first/repeat | DOP853 rtol 1e-10,"
          " 1e-12, 2.3e-14 | ratio to each (target 3x) | errors: ours; DOP853 at each |"
          " the ratios in processor time")
    for n in ((10,) if quick else (10, 25, 50, 100)):
        for every in (False, True):
            s, K0, K1 = chain(n, every)
            t_first, r = _best(lambda s=s: floquet(s, accuracy=1e-10), 1)
            t_rep, r = _best(lambda s=s: floquet(s, accuracy=1e-10), 3, f"ours{n}{every}")
            ref = floquet(s, steps=40).monodromy
            scale = np.abs(ref).max()
            td, ed = [], []
            for rtol in (1e-10, 1e-12, 2.3e-14):
                tt, X = _best(lambda n=n, K0=K0, K1=K1, rtol=rtol:
                              chain_dop853(n, K0, K1, rtol), 1 if n >= 50 else 2,
                              f"dop{n}{every}{rtol}")
                td.append(tt)
                ed.append(np.abs(X - ref).max() / scale)
            e0 = np.abs(r.monodromy - ref).max() / scale
            label = "all" if every else "one"
            print(f"   {n:3d}  {label:9s}   {1e3 * t_first:8.1f} ms {1e3 * t_rep:7.1f} ms   "
                  f"{t_first / t_rep:4.2f} (<= 3) | {1e3 * td[0]:6.1f}, {1e3 * td[1]:6.1f}, "
                  f"{1e3 * td[2]:6.1f} ms | {td[0] / t_rep:4.1f}x, {td[1] / t_rep:4.1f}x, "
                  f"{td[2] / t_rep:4.1f}x | {e0:.0e}; {ed[0]:.0e}, {ed[1]:.0e}, {ed[2]:.0e}"
                  f" | processor time: {cpu_ratios(n, every)}")


def main(argv):
    quick = "--quick" in argv
    print(f"machine: numpy {np.__version__}; {'quick path: nothing is measured' if quick else ''}")
    family(quick)
    chains(quick)


if __name__ == "__main__":
    main(sys.argv[1:])
