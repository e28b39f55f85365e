"""The sample design of a Monte Carlo over tolerances: scrambled Sobol' points in the
unit cube of the independent inputs, mapped to parameter vectors.

Each tolerance (:class:`~enginemount.problem.tolerances.Tolerance`) draws from one input
``u`` in (0, 1); the rows of one group share an input, so the cube has one dimension per
independent input, ``D``. The points are the first ``N`` of a scrambled Sobol' sequence
in ``2 D`` dimensions (:class:`scipy.stats.qmc.Sobol`, seeded): the Monte Carlo takes
their first ``D`` coordinates (matrix ``A``). The Sobol' indices use the Saltelli design
on the first ``N_s`` of them, ``B`` the last ``D`` coordinates and ``AB_k`` the rows of
``A`` with column ``k`` from ``B`` (the design of :func:`SALib.sample.sobol.sample`
without second-order terms, so that its ``A`` rows are the Monte Carlo's own and cost
nothing more). Everything follows from the seed: the same points whatever the executor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SampleDesign", "sample_design", "unit_points", "saltelli_rows", "default_sobol",
           "sobol_base"]


@dataclass(frozen=True)
class SampleDesign:
    """How unit-cube points become parameter vectors.

    Attributes
    ----------
    tolerances : tuple of Tolerance
    inputs : tuple of str
        The independent inputs (a group's name, or a parameter's), in the order of
        their first tolerance: the cube's columns.
    column : ndarray of int, shape (t,)
        The input of each tolerance.
    index : ndarray of int, shape (t,)
        Each tolerance's parameter in the model's vector.
    base : ndarray, shape (n_p,)
        The nominal parameter values.
    """

    tolerances: tuple
    inputs: tuple
    column: np.ndarray
    index: np.ndarray
    base: np.ndarray

    @property
    def dimension(self) -> int:
        return len(self.inputs)

    def values(self, u: np.ndarray) -> np.ndarray:
        """Parameter vectors (m, n_p) of unit-cube points ``u`` (m, D), each coordinate in
        (0, 1) (module docstring of :mod:`enginemount.problem.tolerances`)."""
        from scipy.special import ndtri  # scipy where the numbers are drawn

        u = np.atleast_2d(np.asarray(u, dtype=float))
        out = np.repeat(self.base[None, :], u.shape[0], axis=0)
        for t, col, i in zip(self.tolerances, self.column, self.index, strict=True):
            x = u[:, col]
            if t.distribution == "uniform":
                out[:, i] = t.nominal + t.half_width * (2 * x - 1)
            elif t.distribution == "normal":
                out[:, i] = t.nominal + t.half_width / 3 * ndtri(x)
            else:
                s = np.log1p(t.half_width / abs(t.nominal))
                out[:, i] = t.nominal * np.exp(s / 3 * ndtri(x))
        return out


def sample_design(model, tolerances) -> SampleDesign:
    """The :class:`SampleDesign` of ``tolerances`` on ``model``'s parameters (its nominal
    values the model's own)."""
    inputs: list[str] = []
    for t in tolerances:
        if t.input not in inputs:
            inputs.append(t.input)
    column = np.array([inputs.index(t.input) for t in tolerances], dtype=int)
    index = np.array([model.parameters.index(t.parameter) for t in tolerances], dtype=int)
    return SampleDesign(tuple(tolerances), tuple(inputs), column, index, model.values())


def unit_points(samples: int, dimension: int, seed: int) -> np.ndarray:
    """The first ``samples`` points of the scrambled Sobol' sequence in ``2 dimension``
    dimensions seeded by ``seed``, shape (samples, 2 dimension); made as the next power
    of 2 (the sequence's own balanced size) and cut."""
    from scipy.stats import qmc  # scipy where the numbers are drawn

    m = int(np.ceil(np.log2(max(samples, 2))))
    pts = qmc.Sobol(d=2 * dimension, scramble=True, rng=seed).random_base2(m)
    return pts[:samples]


def saltelli_rows(points: np.ndarray, count: int) -> np.ndarray:
    """The rows the Sobol' indices need beyond the Monte Carlo's: for each of the first
    ``count`` points, ``AB_1 .. AB_D`` and ``B`` (module docstring), shape
    (count (D + 1), D), in that order."""
    D = points.shape[1] // 2
    A, B = points[:count, :D], points[:count, D:]
    rows = np.empty((count, D + 1, D))
    for k in range(D):
        rows[:, k] = A
        rows[:, k, k] = B[:, k]
    rows[:, D] = B
    return rows.reshape(count * (D + 1), D)


def default_sobol(samples: int, dimension: int) -> int:
    """Base samples of the Sobol' indices by default: the largest power of 2 whose
    ``N_s (D + 1)`` extra rows cost no more than the ``samples`` of the Monte Carlo (so
    the indices at most double the run), and at most ``samples``; 0 (none) below 8."""
    n = samples // (dimension + 1)
    if n < 8:
        return 0
    return min(2 ** int(np.floor(np.log2(n))), samples)


def sobol_base(samples: int, dimension: int, sobol_samples: int | None) -> int:
    """The base samples of the Sobol' indices of a run: ``sobol_samples`` as given, else
    :func:`default_sobol`'s."""
    return default_sobol(samples, dimension) if sobol_samples is None else int(sobol_samples)
