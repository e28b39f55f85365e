"""The global search of ``starts: auto``: the best basin of the design space, not the
one nearest the start.

For a design space (the problem's, or a sub-space of it):

1. a space-filling sample of the scaled box (a scrambled Sobol' sequence of
   :func:`sample_size` points, seeded: reproducible) is **screened**: one evaluation of
   the NLP's values per point (objective and constraints at every design speed), on the
   run's executor (``screen``);
2. the given start and the best :data:`POLISH` screened points (feasible first, by
   objective; then the least infeasible) are **polished**: one local Ipopt solve each,
   on the run's executor (``solve``);
3. every distinct local optimum is kept, best first.

Before that, the **nested sub-space** is searched the same way: where the design is per
mount (variables ``mounts[i].<field>.<axis>`` with equal bounds over several mounts), the
tied space with every mount equal (:func:`tied_space`). Its optima are points of the
full space (all mounts equal), so they join the full space's screened pool, and they
stay candidates themselves: the full space never ends worse than its sub-space's best
(:func:`~enginemount.design.optimizer.optimize_mounts` keeps the best design it knows).
The sub-space is evaluated through the full NLP (:class:`SubspaceNLP`: the same
Functions, step count and values; its gradient is the full gradient summed over each
tied group), so nothing is built twice. The sub-space carries the global part: its
box has a fraction of the dimensions, so a sample of a given size covers it far
better, and each of its local solves costs a fraction of one in the full space; the
full space then polishes the best of the pool (:data:`POLISH_AFTER_SUBSPACE`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

import numpy as np

from enginemount.design.ipopt import solve_starts_serially
from enginemount.design.problem import DesignProblem, DesignVariable
from enginemount.design.terms import design_map

__all__ = ["TiedSpace", "tied_space", "SubspaceNLP", "Candidate", "sample_size",
           "space_filling", "violation", "screen_serially", "SerialStarts", "SERIAL_STARTS",
           "Space", "distinct", "search_space", "kept", "POLISH", "POLISH_AFTER_SUBSPACE",
           "FEASIBLE_TOL", "SAME_DESIGN", "SAME_OBJECTIVE"]

#: Screened points polished by Ipopt besides the given start, in a space searched
#: without a sub-space (the sub-space itself, or a design that is not per mount).
POLISH = 3
#: ... in a space whose tied sub-space was searched first: its optima lead the pool.
POLISH_AFTER_SUBSPACE = 1
#: Largest constraint violation (the NLP's rows: stability aggregate in units of the
#: margin ``|log rho_max|``, static rows over their bound) of a feasible design.
FEASIBLE_TOL = 1e-6
#: Designs closer than this in every scaled variable, relative to the box, are one.
SAME_DESIGN = 1e-4
#: Relative objective difference within which two designs are equally good.
SAME_OBJECTIVE = 1e-3
_MOUNT = re.compile(r"mounts\[(\d+)\]\.(\w+)\.([xyz])")


def sample_size(n: int) -> int:
    """Points of the screened sample for ``n`` design variables: ``8 n``, at least 32 and
    at most 256, rounded up to a power of two (where a Sobol' sample keeps its balance)."""
    return int(2 ** np.ceil(np.log2(min(max(32, 8 * n), 256))))


def space_filling(lower, upper, count: int, seed: int = 0) -> np.ndarray:
    """``count`` points (rows) of a scrambled Sobol' sequence in the box
    ``[lower, upper]`` (:class:`scipy.stats.qmc.Sobol`, seeded)."""
    from scipy.stats import qmc  # scipy.stats on the search's path only

    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    u = qmc.Sobol(lower.size, scramble=True, rng=seed).random(count)
    return qmc.scale(u, lower, upper) if lower.size else u


@dataclass(frozen=True)
class TiedSpace:
    """A sub-space of a design: tied variable ``k`` sets every full variable in
    ``members[k]`` to its value (in the scaled design too: the members share bounds,
    hence scaling)."""

    problem: DesignProblem
    members: tuple

    def matrix(self, n_full: int) -> np.ndarray:
        """``A`` with ``x_full = A x_tied``, shape ``(n_full, len(members))``."""
        A = np.zeros((n_full, len(self.members)))
        for k, js in enumerate(self.members):
            A[list(js), k] = 1.0
        return A


def _tie_key(var: DesignVariable):
    """What a variable is per mount (``(field, axis, lower, upper)``), or None: every
    parameter a mount's ``<field>.<axis>`` other than its position, factors 1, a positive
    lower bound (log-scaled, as rates and dampers are)."""
    keys = set()
    for name, w in zip(var.parameters, var.weights, strict=True):
        m = _MOUNT.fullmatch(name)
        if m is None or m.group(2) == "position" or w != 1:
            return None
        keys.add((m.group(2), m.group(3)))
    if len(keys) != 1 or not var.lower > 0:
        return None
    return keys.pop() + (float(var.lower), float(var.upper))


def tied_space(problem: DesignProblem) -> TiedSpace | None:
    """The design with every mount equal: variables of the same mount field and axis and
    the same bounds (:func:`_tie_key`) become one, starting at the geometric mean of
    their starts; None if no two variables tie."""
    groups: dict = {}
    for j, var in enumerate(problem.design):
        key = _tie_key(var)
        groups.setdefault(("alone", j) if key is None else key, []).append(j)
    if all(len(js) == 1 for js in groups.values()):
        return None
    design = []
    for js in groups.values():
        vs = [problem.design[j] for j in js]
        if len(js) == 1:
            design.append(vs[0])
            continue
        start = float(np.exp(np.mean([np.log(v.start) for v in vs])))
        design.append(DesignVariable(tuple(p for v in vs for p in v.parameters),
                                     vs[0].lower, vs[0].upper,
                                     min(max(start, vs[0].lower), vs[0].upper)))
    return TiedSpace(replace(problem, design=tuple(design)),
                     tuple(tuple(js) for js in groups.values()))


class SubspaceNLP:
    """A :class:`~enginemount.design.nlp.DesignNLP` seen from a :class:`TiedSpace`:
    ``evaluate(x_tied)`` is the full NLP's at ``A x_tied`` (the same values, bit for
    bit), its gradients ``A^T df`` and ``dg A``. It serves
    :func:`~enginemount.design.optimizer.solve_round` as the full NLP does."""

    def __init__(self, nlp, space: TiedSpace, model):
        self.full = nlp
        self.space = space
        self.problem = space.problem
        self.dmap = design_map(model, space.problem)
        self.A = space.matrix(len(nlp.dmap.names))
        self.bounds = nlp.bounds
        self.steps = nlp.steps
        self.evaluations = nlp.evaluations
        self.rows_per_speed = nlp.rows_per_speed

    def to_full(self, x) -> np.ndarray:
        return self.A @ np.asarray(x, dtype=float)

    def evaluate(self, x, speeds, weights, gradients: bool = False):
        out = self.full.evaluate(self.to_full(x), speeds, weights, gradients)
        if not gradients:
            return out
        f, g, df, dg = out
        return f, g, self.A.T @ df, dg @ self.A

    def bounds_g(self, count: int):
        return self.full.bounds_g(count)

    def constraint_count(self, count: int) -> int:
        return self.full.constraint_count(count)


@dataclass(frozen=True)
class Candidate:
    """A design the search knows: ``x`` (scaled, of the space searched), its NLP
    ``objective`` and constraint ``violation`` on the speeds searched, the Ipopt
    ``status`` of the solve that ended there (``point``: a design no solve ended at),
    whether that solve ``converged``, and its ``source`` (``start 1``, ``sample 17``,
    ...). A point that was polished (a local solve started there) has that solve's
    ``status`` and ``stats`` and says so in ``kept``: where it ranks above where the
    solve ended, it is the better design (the solve ended higher), and nothing is gained
    by solving from it again."""

    x: np.ndarray
    objective: float
    violation: float
    status: str
    converged: bool
    source: str
    stats: dict = field(default_factory=dict, repr=False, compare=False)
    kept: str = ""

    @property
    def feasible(self) -> bool:
        return self.violation <= FEASIBLE_TOL

    def rank(self) -> tuple:
        """Feasible first by objective, then by violation; converged first on ties."""
        return ((0, self.objective) if self.feasible else (1, self.violation),
                not self.converged)


def violation(nlp, g, count: int) -> float:
    """Largest distance of the NLP's constraints ``g`` (``count`` speeds first) outside
    their bounds (0: feasible)."""
    lbg, ubg = nlp.bounds_g(count)
    g = np.asarray(g, dtype=float)
    return float(np.max(np.r_[0.0, g - ubg, lbg - g]))


def screen_serially(nlp, speeds, weights, points) -> list:
    """``(f, g)`` of the NLP's values at each row of ``points``, in this process."""
    out = []
    for x in points:
        f, g = nlp.evaluate(np.asarray(x, dtype=float), speeds, weights)
        out.append((float(f), np.asarray(g, dtype=float)))
    return out


class SerialStarts:
    """How the first round's work runs: its local solves (:meth:`solve`) and the
    screening of ``starts: auto`` (:meth:`screen`), here in this process, one after
    another (the default of :func:`~enginemount.design.optimizer.optimize_mounts`).
    :class:`~enginemount.design.starts.StartLanes` runs the same on an executor, with the
    same results."""

    def solve(self, nlp, speeds, weights, points, f0) -> list:
        """One ``(x, stats, status)`` of a local solve
        (:func:`~enginemount.design.ipopt.solve_round`) per row of ``points``, in order."""
        return solve_starts_serially(nlp, speeds, weights, points, f0)

    def screen(self, nlp, speeds, weights, points) -> list:
        """``(f, g)`` of the NLP's values at each row of ``points``, in order."""
        return screen_serially(nlp, speeds, weights, points)


#: The serial first round (:class:`SerialStarts`).
SERIAL_STARTS = SerialStarts()


@dataclass(frozen=True)
class Space:
    """A design space as the search sees it: its NLP (:class:`~enginemount.design.nlp.
    DesignNLP` or :class:`SubspaceNLP`), the speeds and objective weights searched on,
    the objective scale ``f0`` of the local solves and how they run (``starts``, a
    :class:`SerialStarts`)."""

    nlp: object
    speeds: np.ndarray
    weights: np.ndarray
    f0: float
    starts: SerialStarts = SERIAL_STARTS


def distinct(candidates, lower, upper) -> list:
    """The candidates, best first (:meth:`Candidate.rank`), without repeats (designs
    within :data:`SAME_DESIGN` of the box in every variable)."""
    span = np.maximum(np.asarray(upper) - np.asarray(lower), 1e-12)
    out = []
    for c in sorted(candidates, key=Candidate.rank):
        if not any(np.max(np.abs(c.x - o.x) / span) < SAME_DESIGN for o in out):
            out.append(c)
    return out


def kept(point: Candidate, polish: Candidate) -> Candidate:
    """``point`` after a local solve from it ended at ``polish``: marked as polished
    (:class:`Candidate`), with what that solve did."""
    if not polish.converged:
        how = f"did not converge ({polish.status})"
    elif not polish.feasible:
        how = f"ended infeasible ({polish.status})"
    else:
        how = f"ended higher ({polish.status})"
    return replace(point, status=polish.status, stats=polish.stats,
                   kept=f"; the design is {point.source} itself: Ipopt from it {how}")


def search_space(space: Space, x_first, *, polish=POLISH, pool=(), seed=0, label=""):
    """Steps 1-3 of the module docstring in one space.

    Parameters
    ----------
    space : Space
    x_first : ndarray
        The given start (scaled), always polished.
    polish : int
        Best screened points polished besides ``x_first``.
    pool : sequence of Candidate
        Designs of this space known before (a sub-space's optima), screened with the
        sample and kept as candidates themselves.
    seed : int
        Of the scrambled Sobol' sample.
    label : str
        Put before each candidate's source (``"sub-space "``).

    Returns
    -------
    candidates : list of Candidate
        Every polished optimum and every ``pool`` design, distinct, best first.
    record : dict
        ``variables``, ``sample``, ``feasible_in_sample``, ``polished``.
    runs : list of (str, dict, Candidate)
        The label, Ipopt statistics and end of each local solve, in order (the first
        from ``x_first``).
    """
    nlp, speeds, weights = space.nlp, space.speeds, space.weights
    dm = nlp.dmap
    lo, hi = dm.to_x(dm.lower), dm.to_x(dm.upper)
    count = sample_size(len(lo))
    sample = space_filling(lo, hi, count, seed)
    values = space.starts.screen(nlp, speeds, weights, sample)
    screened = [Candidate(x, f, violation(nlp, g, len(speeds)), "point", False,
                          f"{label}sample {k + 1}") for k, (x, (f, g)) in
                enumerate(zip(sample, values, strict=True))]
    ranked = sorted(list(pool) + screened, key=Candidate.rank)[:polish]
    chosen = [("start", np.asarray(x_first, float))] + [(c.source, c.x) for c in ranked]
    out = space.starts.solve(nlp, speeds, weights, [x for _, x in chosen], space.f0)
    found, runs = [], []
    for (source, _), (x, stats, status) in zip(chosen, out, strict=True):
        f, g = nlp.evaluate(np.clip(x, lo, hi), speeds, weights)
        found.append(Candidate(np.asarray(x, float), f, violation(nlp, g, len(speeds)),
                               status, bool(stats.get("success", False)),
                               f"{label}from {source}", stats))
        runs.append((f"{label}from {source}", stats, found[-1]))
    polished = {id(c): found[k + 1] for k, c in enumerate(ranked)}
    pool = [c if id(c) not in polished else kept(c, polished[id(c)]) for c in pool]
    record = {"variables": int(len(lo)), "sample": count,
              "feasible_in_sample": int(sum(c.feasible for c in screened)),
              "polished": len(chosen)}
    return distinct(found + list(pool), lo, hi), record, runs
