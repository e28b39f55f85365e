"""Robust mount optimisation (``analysis.robust`` of ``kind: optimize``): the stability,
the static limits, the mode windows and the natural-frequency bounds hold across the
tolerance set, not only at the nominal design.

The method is **scenarios with an exchange loop**, the outer loop over speeds carried
over to the tolerances:

1. the nominal optimum (the plain ``kind: optimize``, verified) is the first design;
2. the design's realisations at a fixed scrambled Sobol' sample of the tolerances (the
   *exchange sample*, ``exchange_samples`` points, ``seed``) are checked
   (:mod:`enginemount.uncertainty.violations`: the optimiser's own verification checks,
   ``j`` on the verification's dense grid and the speeds added);
3. if some break a constraint, the ``scenarios_per_round`` worst (largest score; the
   worst of each broken family first) become scenarios, each with the speed where its
   ``j`` was largest, and the NLP with every scenario's constraints
   (:class:`~enginemount.uncertainty.scenarios.ScenarioNLP`) is solved again from the
   last design, with the outer loop over speeds on the nominal design;
4. until no realisation of the exchange sample breaks a constraint, or ``rounds`` robust
   solves have run; the design kept is the one of the fewest broken realisations of the
   exchange sample, then of the lowest objective, of all the loop checked (the nominal
   optimum included: a robust solve that ended worse, Ipopt at its iteration limit, is
   not taken).

A first-order worst-case margin from the sensitivities was not chosen: near a tongue
``j`` is far from linear in the rates (a tongue edge is a square-root branch point) and
the derivative of ``j`` is undefined where multipliers collide, so a linear margin is
neither safe nor conservative there; scenarios need no derivative beyond the NLP's own.

The **verification** is a Monte Carlo of ``samples`` realisations at an independent
scrambled Sobol' sample (seed ``seed + 1``) of the robust optimum and, for comparison, of
the nominal optimum, with the probability of a violation and its Clopper-Pearson
interval at ``confidence``: ``met`` where the interval's upper end is at most
``probability``, ``not_demonstrated`` where only the estimate is, ``not_met`` otherwise.
Only ``met`` is a success.

With ``objective: mean`` the objective is the mean over ``mean_samples`` realisations
(a third Sobol' sample, seed ``seed + 2``), which are scenarios too (their constraints
hold); with ``nominal`` (default) the nominal design's.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace

import numpy as np
from tqdm import tqdm

from enginemount.design.between import REFINE_BUDGET
from enginemount.design.nlp import DesignNLP
from enginemount.design.optimizer import assemble
from enginemount.design.problem import DesignProblem
from enginemount.design.rounds import Run, first_round, settle
from enginemount.design.verdict import verify_optimum
from enginemount.design.verify import verification_speeds
from enginemount.execution.blocks import run_blocks
from enginemount.execution.context import RunContext
from enginemount.quantities import unit_of_parameter
from enginemount.uncertainty.sampling import sample_design, unit_points
from enginemount.uncertainty.scenarios import Scenario, ScenarioNLP, perturbations, realisations
from enginemount.uncertainty.statistics import probability
from enginemount.uncertainty.violations import FAMILIES, ViolationTask, compute_violations

__all__ = ["RobustSettings", "ViolationCheck", "Draws", "ExchangeRound", "RobustRecord",
           "check_realisations", "robust_optimum"]

#: Realisations per block of the checks.
BLOCK = 16


@dataclass(frozen=True)
class RobustSettings:
    """``analysis.robust`` (problem/spec_design.py's ``RobustSpec``), SI."""

    probability: float
    objective: str = "nominal"
    samples: int = 1024
    exchange_samples: int = 256
    scenarios_per_round: int = 2
    rounds: int = 4
    mean_samples: int = 8
    seed: int = 0
    confidence: float = 0.95
    accuracy: float = 1e-6

    @classmethod
    def of(cls, spec) -> RobustSettings:
        return cls(**{k: getattr(spec, k) for k in cls.__dataclass_fields__})


@dataclass(frozen=True)
class ViolationCheck:
    """The check of a design's realisations (:func:`check_realisations`): ``values``
    (m, n_p) the realisations, the arrays of
    :func:`~enginemount.uncertainty.violations.compute_violations` (``j``, ``error`` at
    the speeds; ``j_between``, ``error_between``, ``speed_between_hz`` the largest ``j``
    found between them, its error and speed, NaN where none), and the speeds."""

    design: str
    seed: int
    speeds_hz: tuple
    values: np.ndarray = field(repr=False)
    j: np.ndarray = field(repr=False)
    error: np.ndarray = field(repr=False)
    broken: np.ndarray = field(repr=False)
    score: np.ndarray = field(repr=False)
    worst_speed_hz: np.ndarray = field(repr=False)
    failed: np.ndarray = field(repr=False)
    j_between: np.ndarray = field(repr=False)
    error_between: np.ndarray = field(repr=False)
    speed_between_hz: np.ndarray = field(repr=False)
    beyond_between: np.ndarray = field(repr=False)
    refine_skipped: np.ndarray = field(repr=False)
    messages: tuple = field(default=(), repr=False)

    @property
    def violated(self) -> np.ndarray:
        return np.any(self.broken, axis=1)

    def summary(self, confidence: float) -> dict:
        j = np.c_[self.j, self.j_between]
        err = np.maximum(np.nan_to_num(np.c_[self.error, self.error_between]), 1e-10)
        unstable = np.any(j > 1 + err, axis=1)
        return {"design": self.design, "samples": int(len(self.values)), "seed": self.seed,
                "speeds_hz": list(self.speeds_hz),
                "probability_violation": probability(self.violated, confidence).as_dict(),
                "probability_by_constraint": {
                    name: probability(self.broken[:, k], confidence).as_dict()
                    for k, name in enumerate(FAMILIES)},
                "probability_unstable": probability(unstable | self.failed,
                                                    confidence).as_dict(),
                "max_instability_factor": float(np.nanmax(j)) if self.j.size else None,
                "beyond_rho_max_between_speeds": int(self.beyond_between.sum()),
                "refinement_candidates_skipped": int(self.refine_skipped.sum()),
                "failed_samples": int(self.failed.sum()),
                "first_failure": next((m for m in self.messages if m), None)}


@dataclass(frozen=True)
class Draws:
    """The perturbations ``a``, ``b`` (m, n_p) of a scrambled Sobol' sample of the
    tolerances (:func:`~enginemount.uncertainty.scenarios.perturbations`) and its seed."""

    a: np.ndarray = field(repr=False)
    b: np.ndarray = field(repr=False)
    seed: int = 0

    @classmethod
    def of(cls, design, samples: int, seed: int) -> Draws:
        """The first ``samples`` points of the sequence seeded by ``seed``."""
        D = design.dimension
        a, b = perturbations(design, unit_points(samples, D, seed)[:, :D])
        return cls(a, b, int(seed))


def check_realisations(model, problem: DesignProblem, values, draws: Draws, speeds, *,
                       accuracy: float, design: str, executor=None,
                       context: RunContext | None = None) -> ViolationCheck:
    """The realisations ``a * values + b`` of the design ``values`` checked against the
    problem's constraints on ``speeds`` (:mod:`enginemount.uncertainty.violations`), in
    blocks of :data:`BLOCK` on ``executor`` (None: this process), with a progress bar
    over the realisations as the Monte Carlo of ``kind: robustness`` has (shown as
    ``context.progress`` says: None, on a terminal; the bar of
    :func:`~enginemount.execution.blocks.run_blocks`)."""
    vals = realisations(values, draws.a, draws.b)
    task = ViolationTask(problem, tuple(float(f) for f in speeds), float(accuracy))
    progress = None if context is None else context.progress
    bar = tqdm(total=len(vals), desc=f"realisations ({design})", unit="realisation",
               disable=None if progress is None else not progress, leave=False)
    try:
        parts = run_blocks(model, [vals[i:i + BLOCK] for i in range(0, len(vals), BLOCK)],
                           compute_violations, task, executor, bar)
    finally:
        bar.close()
    got = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return ViolationCheck(design, draws.seed, task.speeds_hz, vals, got["j"], got["error"],
                          got["broken"], got["score"], got["worst_speed_hz"], got["failed"],
                          got["j_between"], got["error_between"], got["speed_between_hz"],
                          got["beyond_between"], got["refine_skipped"],
                          tuple(str(m) for m in got["message"]))


@dataclass(frozen=True)
class ExchangeRound:
    """One check of the exchange loop: the design's objective (N^2 or N, the NLP's),
    how many of the exchange sample broke a constraint, and the scenarios then added
    (``(sample, worst speed Hz or None)``)."""

    round: int
    objective: float
    violations: int
    samples: int
    added: tuple = ()

    def summary(self) -> dict:
        return {"round": self.round, "objective": self.objective,
                "violations": self.violations, "samples": self.samples,
                "scenarios_added": [{"sample": int(i), "speed_hz": s} for i, s in self.added]}


@dataclass(frozen=True)
class RobustRecord:
    """What a robust optimisation adds to ``kind: optimize``'s result."""

    settings: RobustSettings
    tolerances: tuple
    rounds: tuple
    scenarios: int
    check: ViolationCheck
    nominal_check: ViolationCheck
    nominal: object                       # the non-robust optimum (OptimizationResult)
    mean_objective: float | None = None
    chosen_round: int = 0
    units: tuple = ()           # per tolerance (unit, factor from SI); empty: SI

    def tolerance_rows(self) -> list[dict]:
        """The tolerances, each ``half_width`` in :attr:`units` (the unit typed at the
        parameter's key, given by ``kind: optimize``), else in SI."""
        units = self.units or tuple(_si_unit(t.parameter) for t in self.tolerances)
        return [{"parameter": t.parameter, "distribution": t.distribution,
                 "relative": t.relative, "half_width": c * t.half_width, "unit": u,
                 "group": t.input} for t, (u, c) in zip(self.tolerances, units, strict=True)]

    def warnings(self) -> list[str]:
        """A check whose refinement between speeds ran out of points, in words."""
        out = []
        for chk in (self.check, self.nominal_check):
            skipped = int(chk.refine_skipped.sum())
            if skipped:
                out.append(f"robust check of the {chk.design}: {skipped} collision candidates "
                           f"between its speeds were left unchecked ({REFINE_BUDGET} points "
                           f"a realisation); give the design finer speeds_hz")
        return out

    @property
    def estimate(self):
        return probability(self.check.violated, self.settings.confidence)

    @property
    def met(self) -> str:
        """``met``, ``not_demonstrated`` or ``not_met`` (module docstring)."""
        p, target = self.estimate, self.settings.probability
        if p.high <= target:
            return "met"
        return "not_demonstrated" if p.value <= target else "not_met"

    def summary(self) -> dict:
        s, c = self.settings, self.settings.confidence
        return {"method": "scenarios with an exchange loop", "objective": s.objective,
                "probability": s.probability, "probability_met": self.met,
                "probability_violation": self.estimate.as_dict(),
                "confidence": c, "tolerances": self.tolerance_rows(),
                "exchange_rounds": [r.summary() for r in self.rounds],
                "scenarios": self.scenarios, "chosen_round": self.chosen_round,
                "mean_objective": self.mean_objective,
                "monte_carlo": self.check.summary(c),
                "monte_carlo_nominal_optimum": self.nominal_check.summary(c),
                "nominal_optimum": {"design": list(map(float, self.nominal.optimum)),
                                    "objective_final": self.nominal.objective_final,
                                    "success": self.nominal.success}}

    def lines(self, unit: str) -> list[str]:
        p, q = self.estimate, probability(self.nominal_check.violated, self.settings.confidence)
        word = {"met": "MET", "not_demonstrated": "NOT DEMONSTRATED (the estimate is within "
                "it, the confidence interval is not: more samples)",
                "not_met": "NOT MET"}[self.met]
        return [f"  robust: probability of a violation {p.value:.4g} ({100 * p.confidence:g} "
                f"% interval {p.low:.4g}-{p.high:.4g}, {p.count} of {p.samples} "
                f"realisations) against {self.settings.probability:g}: {word}",
                f"  robust: the non-robust optimum (objective "
                f"{self.nominal.objective_final:.6g} {unit}) breaks a constraint in "
                f"{q.value:.4g} ({q.count} of {q.samples}); {self.scenarios} scenarios, "
                f"{len(self.rounds) - 1} exchange round(s)"]


def _si_unit(name: str) -> tuple[str, float]:
    u = unit_of_parameter(name)
    return ("1" if u is None else u[0].replace(" ", "")), 1.0


class _ScenarioRun(Run):
    """The Run of a :class:`ScenarioNLP`: the switch to every candidate mode keeps the
    scenarios."""

    def switch_windows(self) -> None:
        counts = dict(self.nlp.evaluations)
        nominal = DesignNLP(self.model, replace(self.nlp.problem, window_candidates=True),
                            threads=self.threads)
        self.nlp = ScenarioNLP(self.model, nominal, self.nlp.scenarios, self.nlp.mean)
        for key, v in counts.items():
            self.nlp.evaluations[key] += v
        self.label = "windows on every candidate mode"


def _pick(chk: ViolationCheck, count: int, taken: set) -> list[int]:
    """The worst broken realisation of each broken family, then the worst others, at most
    ``count``, none already a scenario."""
    order = [int(i) for i in np.argsort(-chk.score, kind="stable")
             if chk.violated[i] and int(i) not in taken]
    out = []
    for k in range(chk.broken.shape[1]):
        first = next((i for i in order if chk.broken[i, k] and i not in out), None)
        if first is not None and len(out) < count:
            out.append(first)
    return out + [i for i in order if i not in out][:count - len(out)]


def _solve(model, problem, nlp, x, stability, threads):
    """One robust solve from ``x`` with the outer loop: ``(run, best)``."""
    run = _ScenarioRun(model, problem, nlp, threads=threads, stability=stability)
    candidates, _, _ = first_round(run, x)
    best, _ = settle(run, candidates)
    return run, best


def robust_optimum(model, dp: DesignProblem, settings: RobustSettings, tolerances,
                   nominal, stability, *, threads: int = 1, executor=None,
                   context: RunContext | None = None):
    """The exchange loop from the verified nominal optimum ``nominal`` (module
    docstring): ``(result, record)``, the robust optimum verified as ``kind: optimize``
    verifies (``success`` also needs the probability ``met``) and its
    :class:`RobustRecord`. Each check of realisations shows a progress bar as
    ``context.progress`` says (:func:`check_realisations`)."""
    design = sample_design(model, tolerances)
    ex = Draws.of(design, settings.exchange_samples, settings.seed)
    ver = Draws.of(design, settings.samples, settings.seed + 1)
    mean = settings.objective == "mean"
    scenarios = []
    if mean:
        m = Draws.of(design, settings.mean_samples, settings.seed + 2)
        scenarios = [Scenario(a, b, (), f"mean sample {k}", True)
                     for k, (a, b) in enumerate(zip(m.a, m.b, strict=True))]
    lean = replace(dp, starts=1, lti_presolve=False)
    snlp = ScenarioNLP(model, DesignNLP(model, lean, threads=threads), scenarios, mean)
    dm = snlp.dmap
    x, result, run, best = dm.to_x(nominal.optimum), nominal, None, None
    speeds = sorted(set(map(float, verification_speeds(dp))) | set(nominal.added_speeds_hz))
    taken: set = set()
    rounds, seen = [], []
    while True:
        chk = check_realisations(model, dp, dm.values(result.optimum), ex, speeds,
                                 accuracy=settings.accuracy, design="exchange",
                                 executor=executor, context=context)
        seen.append((int(chk.violated.sum()), float(result.objective_final), len(seen),
                     result, x, run))
        done = not chk.violated.any() and not (mean and run is None)
        if done or len(rounds) >= settings.rounds:
            rounds.append(ExchangeRound(len(rounds), float(result.objective_final),
                                        int(chk.violated.sum()), len(chk.values)))
            break
        new = _pick(chk, settings.scenarios_per_round, taken)
        taken |= set(new)
        scenarios += [Scenario(ex.a[i], ex.b[i], () if np.isnan(chk.worst_speed_hz[i])
                               else (float(chk.worst_speed_hz[i]),),
                               f"exchange sample {i}") for i in new]
        rounds.append(ExchangeRound(len(rounds), float(result.objective_final),
                                    int(chk.violated.sum()), len(chk.values),
                                    tuple((i, None if np.isnan(chk.worst_speed_hz[i])
                                           else float(chk.worst_speed_hz[i])) for i in new)))
        run, best = _solve(model, lean, snlp.with_scenarios(scenarios), x, stability,
                           threads)
        x = best.x
        result = _verified(model, dp, run, best, nominal, stability)
        speeds = sorted(set(speeds) | set(result.added_speeds_hz))
    # the design of the fewest broken realisations of the exchange sample, then the
    # lowest objective: a robust solve that ended worse (Ipopt at its limit) is not taken
    kept = min((s for s in seen if s[5] is not None or not mean), key=lambda s: s[:3])
    chosen, result, x, run = kept[2], kept[3], kept[4], kept[5]
    mean_objective = None if not mean or run is None else float(run.measure(x)[0])
    check = check_realisations(model, dp, dm.values(result.optimum), ver, speeds,
                               accuracy=settings.accuracy, design="robust optimum",
                               executor=executor, context=context)
    nominal_check = check_realisations(model, dp, dm.values(nominal.optimum), ver, speeds,
                                       accuracy=settings.accuracy, design="nominal optimum",
                                       executor=executor, context=context)
    record = RobustRecord(settings, tuple(tolerances), tuple(rounds), len(scenarios), check,
                          nominal_check, nominal, mean_objective, chosen)
    note = {"met": "; robust: the probability of a violation is met",
            "not_demonstrated": "; robust: the probability of a violation is NOT "
                                "demonstrated (only its estimate is within it)",
            "not_met": "; robust: the probability of a violation is NOT met"}[record.met]
    return replace(result, success=bool(result.success and record.met == "met"),
                   message=result.message + note, better_known=()), record


def _verified(model, dp, run, best, nominal, stability):
    """The robust solve's design as an :class:`~enginemount.design.result.
    OptimizationResult` in the nominal NLP's terms (its objective the nominal design's),
    verified as ``kind: optimize`` verifies."""
    view = copy.copy(run)
    view.nlp = run.nlp.nominal
    result = assemble(view, best, nominal.accuracy, None, (), None)
    return verify_optimum(model, dp, result, run.nlp.nominal, stability, best.check)
