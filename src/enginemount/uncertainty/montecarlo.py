"""A Monte Carlo over tolerances: the samples of :mod:`~enginemount.uncertainty.sampling`
cut into blocks, each computed by :func:`~enginemount.uncertainty.outputs.
compute_samples` on the run's executor (:func:`~enginemount.execution.blocks.
run_blocks`), with a progress bar and checkpoints, and the blocks stacked back in
order."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from enginemount.execution.blocks import run_blocks
from enginemount.execution.context import RunContext
from enginemount.execution.points import executor_for
from enginemount.uncertainty.outputs import SampleTask, compute_samples
from enginemount.uncertainty.sampling import (
    SampleDesign,
    saltelli_rows,
    sobol_base,
    unit_points,
)

__all__ = ["MonteCarlo", "monte_carlo", "block_rows", "POINTS_PER_BLOCK", "RESPONSE_POINTS"]

#: Floquet points per block: a block is one batched Floquet call (256 points cost about
#: 6 % less per point than 64, :func:`~enginemount.execution.chunks.chunk_count`), and
#: with 50 speeds about 10 samples, whose modes and statics cost little beside them.
POINTS_PER_BLOCK = 512


@dataclass(frozen=True)
class MonteCarlo:
    """The samples and their outputs.

    Attributes
    ----------
    points : ndarray, shape (N, D)
        The Monte Carlo's unit-cube points (the inputs' draws).
    values : ndarray, shape (N, n_p)
        Their parameter vectors.
    outputs : dict of ndarray
        :func:`~enginemount.uncertainty.outputs.compute_samples` of the N samples.
    extra : dict of ndarray
        The same of the Saltelli rows of the Sobol' indices (N_s (D + 1) rows).
    sobol_samples : int
        ``N_s`` (0: no indices).
    """

    points: np.ndarray
    values: np.ndarray
    outputs: dict
    extra: dict
    sobol_samples: int


#: A forced response at one speed costs about this many Floquet points (0.1 s against
#: 1.5 ms on the 6-DOF inline-4, collocation on 32 intervals).
RESPONSE_POINTS = 70


def block_rows(task: SampleTask) -> int:
    """Samples per block: about :data:`POINTS_PER_BLOCK` Floquet points' worth of work
    (a forced response counted as :data:`RESPONSE_POINTS`), at least one sample. It does
    not depend on the executor, so a run resumes from another's checkpoint."""
    cost = 1 + (len(task.speeds_hz) if "instability_factor" in task.outputs else 0) + (
        RESPONSE_POINTS * len(task.response_speeds_hz)
        if "transmitted_forces" in task.outputs else 0)
    return max(1, int(round(POINTS_PER_BLOCK / cost)))


def monte_carlo(model, design: SampleDesign, samples: int, seed: int,
                sobol_samples: int | None, task: SampleTask,
                context: RunContext | None = None) -> MonteCarlo:
    """The Monte Carlo of ``samples`` scrambled Sobol' points seeded by ``seed`` (and the
    Saltelli rows of ``sobol_samples`` of them, default
    :func:`~enginemount.uncertainty.sampling.default_sobol`), on ``context``'s executor
    (default: in this process), with its progress bar and checkpoint folder."""
    context = RunContext() if context is None else context
    D = design.dimension
    n_s = sobol_base(samples, D, sobol_samples)
    pts = unit_points(samples, D, seed)
    u = np.vstack([pts[:, :D], saltelli_rows(pts, n_s)])
    values = design.values(u)
    size = block_rows(task)
    blocks = [values[i:i + size] for i in range(0, len(values), size)]
    bar = tqdm(total=len(values), desc="samples", unit="sample",
               disable=None if context.progress is None else not context.progress,
               leave=False)
    own = context.executor is None
    ex = executor_for(context.workers, context.scheduler) if own else context.executor
    try:
        parts = run_blocks(model, blocks, compute_samples, task, ex, bar, context.checkpoint)
    finally:
        bar.close()
        if own:
            ex.shutdown()
    stacked = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return MonteCarlo(pts[:, :D], values[:samples], {k: v[:samples] for k, v in stacked.items()},
                      {k: v[samples:] for k, v in stacked.items()}, n_s)
