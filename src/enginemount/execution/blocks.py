"""Blocks of parameter vectors computed by any chunk function, on any executor, with
checkpoints: the Monte Carlo's stage (:mod:`enginemount.uncertainty.outputs`) beside
:func:`~enginemount.execution.points.run_points` (which returns Floquet results).

A chunk function ``compute(model, values, task) -> dict of arrays`` (each array's first
axis the block's rows) is a module-level function, so that it travels by name; the model
reaches a worker once, as for Floquet chunks (:mod:`~enginemount.execution.chunks`:
inherited by forked local workers, else pickled once per run and kept in the worker's
registry). A block's arrays do not depend on the process that computes it, so the
result is the same whatever the executor. With a checkpoint folder each block is saved
as it finishes (:meth:`~enginemount.execution.checkpoint.Checkpoint.save_arrays`) under a
key hashing the model's identity, the chunk function's name, the task and the block's
values, and found again by a later run with the same inputs (resume).
"""

from __future__ import annotations

import hashlib
import pickle
from concurrent.futures import Executor, as_completed

import numpy as np

from enginemount.execution.checkpoint import Checkpoint, model_identity
from enginemount.execution.chunks import PortableError, model_of, model_ref, result_of
from enginemount.execution.local import LocalExecutor, run_lanes

__all__ = ["run_blocks", "blocks_key", "compute_block_in_worker", "FORMAT"]

#: Version of the blocks' keys and contents: blocks of another version are never loaded.
FORMAT = 1


def blocks_key(compute, task, values: np.ndarray, identity: str) -> str:
    """The checkpoint name of a block: 32 hexadecimal digits of a SHA-256 of the format,
    the model's identity, the chunk function's qualified name, the task (its pickle:
    the same bytes for the same frozen dataclass of numbers, arrays and strings) and the
    block's values."""
    v = np.ascontiguousarray(values, dtype=float)
    h = hashlib.sha256()
    h.update(repr(("enginemount-blocks", FORMAT, identity, compute.__module__,
                   compute.__qualname__, v.shape)).encode())
    h.update(pickle.dumps(task, protocol=4))
    h.update(v.tobytes())
    return h.hexdigest()[:32]


def compute_block_in_worker(ref, compute, values, task) -> dict:
    """A block in a worker, its model from the registry."""
    try:
        return compute(model_of(ref), values, task)
    except Exception as exc:
        raise PortableError(exc) from None


def run_blocks(model, blocks, compute, task, executor: Executor | None = None, bar=None,
               checkpoint=None) -> list[dict]:
    """``compute(model, block, task)`` for every block, in order.

    Parameters
    ----------
    model : EngineModel
    blocks : list of ndarray, each (m_k, n_p)
    compute : callable
        A module-level function ``(model, values, task) -> dict of arrays``.
    task : frozen dataclass
        What every block computes.
    executor : concurrent.futures.Executor, optional
        None: in this process; a :class:`LocalExecutor` (its lanes, this process one of
        them); any other (a process pool, Dask's ``client.get_executor()``): every block
        submitted at once.
    bar : tqdm bar, optional
        Updated by the rows of each block as it finishes (or is loaded).
    checkpoint : str, Path or Checkpoint, optional
        Folder of finished blocks (module docstring).

    Returns
    -------
    list of dict
        One per block, the same arrays whatever the executor and checkpoint.
    """
    store = Checkpoint.of(checkpoint)
    done: dict[int, dict] = {}
    keys: list[str] = []
    if store is not None:
        identity = model_identity(model)
        keys = [blocks_key(compute, task, b, identity) for b in blocks]
        for k, key in enumerate(keys):
            arrays = store.load_arrays(key)
            if arrays is not None and all(len(a) == len(blocks[k]) for a in arrays.values()):
                done[k] = arrays
        if bar is not None and done:
            bar.update(sum(len(blocks[k]) for k in done))

    def finished(k, arrays):
        done[k] = arrays
        if store is not None:
            store.save_arrays(keys[k], arrays)
        if bar is not None:
            bar.update(len(blocks[k]))

    todo = [(k, blocks[k]) for k in range(len(blocks)) if k not in done]
    if todo:
        local = isinstance(executor, LocalExecutor)
        if executor is None or (local and executor.parent_lane and executor.workers <= 1):
            for k, vals in todo:
                finished(k, compute(model, vals, task))
        elif local:
            pool = executor.pool_for(model)
            ref = executor.reference(model)
            run_lanes(executor, pool, todo,
                      lambda vals: pool.submit(compute_block_in_worker, ref, compute, vals,
                                               task),
                      lambda vals: compute(model, vals, task), finished,
                      prefetch=executor.prefetch)
        else:
            _run_foreign(executor, model, todo, compute, task, finished)
    return [done[k] for k in range(len(blocks))]


def _run_foreign(executor: Executor, model, todo, compute, task, finished) -> None:
    ref = model_ref(model, payload=True)
    futures = {executor.submit(compute_block_in_worker, ref, compute, vals, task): k
               for k, vals in todo}
    try:
        for fut in as_completed(futures):
            finished(futures[fut], result_of(fut))
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
