"""One local Ipopt solve of the mount-design NLP (:func:`solve_round`), and the
multi-start's local solves one after another in this process
(:func:`solve_starts_serially`, :class:`~enginemount.design.search.SerialStarts`; on an
executor: :mod:`enginemount.design.starts`)."""

from __future__ import annotations

from contextlib import nullcontext

import casadi as ca
import numpy as np

from enginemount.design.interrupt import SolveInterrupt
from enginemount.design.nlp import DesignNLP, NLPCallback, lbfgs_memory

__all__ = ["solve_round", "solve_starts_serially"]


def solve_round(nlp: DesignNLP, speeds, weights, x0, f0, max_iter, interruptible=True):
    """One Ipopt solve of ``nlp`` on ``speeds`` from the scaled start ``x0``.

    Parameters
    ----------
    nlp : DesignNLP or SubspaceNLP
        (:class:`~enginemount.design.search.SubspaceNLP`: a sub-space of one)
    speeds, weights : array_like, shape (s,)
        Speeds, Hz, and their objective weights (0: constraint only).
    x0 : ndarray, shape (n,)
    f0 : float
        Objective scale (Ipopt minimises ``log(f / f0)``).
    max_iter : int
        Ipopt's iteration limit.
    interruptible : bool
        SIGINT stops Ipopt at its next iteration and raises ``KeyboardInterrupt``
        (:mod:`enginemount.design.interrupt`). False in a worker process, which leaves
        Ctrl-C to its parent: the signal handler is not touched.

    Returns
    -------
    x : ndarray, shape (n,)
    stats : dict
        Ipopt's statistics (``success``, ``iter_count``, ``iterations``, ...).
    status : str
    """
    cb = NLPCallback(nlp, speeds, weights, f0)
    x = ca.MX.sym("x", cb.n)
    fx, gx = cb(x)
    stop = SolveInterrupt(cb.n, cb.m)
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.hessian_approximation": "limited-memory", "ipopt.max_iter": max_iter,
            "ipopt.limited_memory_max_history": lbfgs_memory(cb.n),
            "ipopt.tol": 1e-8, "ipopt.acceptable_tol": 1e-6, "iteration_callback": stop}
    solver = ca.nlpsol("mounts", "ipopt", {"x": x, "f": fx, "g": gx}, opts)
    lbg, ubg = nlp.bounds_g(len(speeds))
    dm = nlp.dmap
    with stop.installed() if interruptible else nullcontext():
        sol = solver(x0=x0, lbx=dm.to_x(dm.lower), ubx=dm.to_x(dm.upper), lbg=lbg, ubg=ubg)
    stats = solver.stats()
    status = str(stats.get("return_status", "unknown"))
    if stop.requested or status == "User_Requested_Stop":
        raise KeyboardInterrupt(f"mount optimisation interrupted after "
                                f"{int(stats.get('iter_count', 0))} Ipopt iterations")
    return np.array(sol["x"]).ravel(), stats, status


def solve_starts_serially(nlp: DesignNLP, speeds, weights, points, f0) -> list:
    """The multi-start's local solves in this process, one after another: one
    ``(x, stats, status)`` of :func:`solve_round` per row of ``points``, in order
    (:meth:`~enginemount.design.search.SerialStarts.solve`, the default of
    :func:`~enginemount.design.optimizer.optimize_mounts`)."""
    return [solve_round(nlp, speeds, weights, xi, f0, nlp.problem.max_iter)
            for xi in points]
