"""Which DOFs of a sampled system are coupled: the groups that can be stepped apart.

Two DOFs are coupled when an entry of ``M``, ``D`` or ``K`` joining them is more than
round-off at some sample (:func:`dof_groups`); the groups are the connected components of
that graph (:func:`components`, also used on monodromy matrices to take their spectra
block by block). The peaks per segment come from the compiled kernel when there is one.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from enginemount.native.floquet_kernels import peaks_kernel

__all__ = ["dof_groups", "segment_groups", "segment_peaks", "components"]


def dof_groups(rows: np.ndarray, n: int) -> tuple[tuple[int, ...], ...]:
    """Groups of DOFs whose equations do not involve each other on these samples.

    ``rows``: samples ``[M, D, K, ...]`` (flattened, row-major) of one system. Two DOFs
    are coupled when an entry of ``M``, ``D`` or ``K`` joining them exceeds, at any of
    the samples, the machine epsilon times the largest entry of that matrix there; the
    groups are the connected components. Entries below that are round-off (the model's
    formulas give 1e-18 relative where terms cancel, e.g. M[2, 4] of the paper model):
    setting them to zero perturbs the coefficients less than evaluating them did. At
    these nodes the stage system of the whole is then the groups' stage systems side by
    side, and stepping each group alone is the same Gauss-Legendre step at a fraction of
    the cost: the 6-DOF engine of Table 1 splits into {q1, q5, q6}, {q2, q4} and {q3},
    so its 48 x 48 stage solve becomes 24, 16 and 8 wide, a sixth of the flops. A model
    with every DOF coupled gets one group (all of them).
    """
    return segment_groups(rows, [len(rows)], n)[0]


def segment_peaks(flat: np.ndarray, rows, n: int) -> np.ndarray:
    """``max |entry|`` of ``M``, ``D``, ``K`` over each segment of ``flat`` (``rows[g]``
    consecutive samples of segment ``g``): shape (segments, 3 n^2), NaN where an entry
    is not finite (the compiled peaks when there is a compiler)."""
    rows = np.asarray(rows, dtype=np.intc)
    fast = peaks_kernel()
    if fast is not None:
        return fast(np.ascontiguousarray(flat), rows, 3 * n * n)
    return np.maximum.reduceat(np.abs(flat[:, :3 * n * n]),
                               np.r_[0, np.cumsum(rows)[:-1]], axis=0)


def segment_groups(flat: np.ndarray, rows, n: int,
                   peaks: np.ndarray | None = None) -> list[tuple[tuple[int, ...], ...]]:
    """:func:`dof_groups` of each segment of ``flat`` (``rows[g]`` consecutive samples of
    segment ``g``), in one pass; ``peaks``: :func:`segment_peaks` if the caller has
    them."""
    if peaks is None:
        peaks = segment_peaks(flat, rows, n)
    a = peaks.reshape(len(peaks), 3, n * n)
    # not (a <= threshold): a NaN couples everything (and the step then reports it)
    nz = ~(a <= np.finfo(float).eps * a.max(axis=2, keepdims=True))
    nz = nz.reshape(len(peaks), 3, n, n).any(axis=1)
    nz |= nz.transpose(0, 2, 1)
    keys = np.packbits(nz.reshape(len(peaks), -1), axis=1)
    if len(keys) and (keys == keys[0]).all():      # one pattern (most batches): one search
        return [components(nz[0])] * len(keys)
    out, seen = [], {}
    for k, key in enumerate(keys):
        kb = key.tobytes()
        groups = seen.get(kb)
        if groups is None:
            groups = seen[kb] = components(nz[k])
        out.append(groups)
    return out


def components(nz: np.ndarray) -> tuple[tuple[int, ...], ...]:
    """Connected components of the graph with symmetric boolean adjacency ``nz``, each
    sorted, in order of their smallest index (cached by pattern: by content)."""
    return _components(np.ascontiguousarray(nz, dtype=bool).tobytes(), nz.shape[0])


@cache
def _components(key: bytes, n: int) -> tuple[tuple[int, ...], ...]:
    """:func:`components` of the ``n`` x ``n`` pattern whose bytes are ``key``."""
    nz = np.frombuffer(key, dtype=bool).reshape(n, n)
    # label propagation with pointer jumping: each DOF takes the smallest label among its
    # neighbours (numpy, a few passes) until no label changes; a component's label is
    # then its smallest index
    labels = np.arange(n)
    while True:
        new = np.minimum(labels, np.where(nz, labels[None, :], n).min(axis=1))
        new = new[new]
        if np.array_equal(new, labels):
            break
        labels = new
    found: dict[int, list[int]] = {}
    for i, lab in enumerate(labels.tolist()):
        found.setdefault(lab, []).append(i)
    return tuple(tuple(g) for g in found.values())
