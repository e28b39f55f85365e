"""Running many independent Floquet points: in this process, on the local cores
(:class:`~enginemount.execution.local.LocalExecutor`) or on any
:class:`concurrent.futures.Executor` (a ``ProcessPoolExecutor``, Dask's
``client.get_executor()``).

Points are grouped into chunks; each chunk is computed by the same function
(:func:`~enginemount.monodromy.driver.floquet_many`, batched), and a point's result does
not depend on the chunk it is in nor on the process computing it, so results are
identical whatever the executor (tested). Chunks finish in any order and are put back in
order. With a checkpoint folder (:mod:`~enginemount.execution.checkpoint`) each chunk is
saved as it finishes and found again by a later run with the same inputs, whatever its
executor (the chunks do not depend on it). How the model reaches the workers:
:mod:`~enginemount.execution.chunks`.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import Executor, as_completed

import numpy as np

from enginemount.errors import EngineMountError
from enginemount.execution.checkpoint import Checkpoint, block_key, model_identity, unpack_results
from enginemount.execution.chunks import (
    Task,
    chunk_count,
    compute_chunk,
    compute_in_worker,
    model_ref,
    result_of,
    split_chunks,
)
from enginemount.execution.local import LocalExecutor, default_workers, run_on_local

__all__ = ["run_points", "executor_for", "LocalExecutor", "Checkpoint", "Task", "default_workers"]


def run_points(model, values: Sequence[np.ndarray], task: Task | float, *,
               executor: Executor | None = None, bar=None, checkpoint=None) -> list:
    """Floquet results for every parameter vector in ``values``, in order.

    Parameters
    ----------
    model : EngineModel or SdofModel
        Its ``system(v)`` is analysed at each ``v``.
    values : sequence of ndarray, each shape (n_p,)
    task : Task or float
        What every point computes (:class:`~enginemount.execution.chunks.Task`: the
        requested accuracy of the multipliers, fixed steps or the automatic selection,
        the integrator, whether the monodromy is kept: sweeps and charts need only the
        multipliers, and a chart of 40,000 points would otherwise keep 46 MB of matrices
        and ship them from the workers); a float is ``Task(accuracy)``.
    executor : concurrent.futures.Executor, optional
        None: in this process. A :class:`LocalExecutor` (see :func:`executor_for`), or
        any executor whose workers can import enginemount: a ``ProcessPoolExecutor``,
        Dask's ``client.get_executor()``. The caller owns it (and shuts it down); a
        failed or interrupted run cancels its own queued chunks, and ends the workers of
        a :class:`LocalExecutor`.
    bar : tqdm bar, optional
        Updated by the number of points as chunks finish (and by the points loaded).
    checkpoint : str, Path or Checkpoint, optional
        Folder where finished chunks are saved, and found again by a later call with
        the same inputs (resume); created with the first chunk saved, so
        ``Checkpoint(folder).files()`` names only blocks that exist.

    Returns
    -------
    list of FloquetResult
        The same values, bit for bit, whatever the executor and checkpoint.

    Examples
    --------
    >>> from enginemount.models.sdof import SdofModel
    >>> m = SdofModel.build(0.3, 0.4)
    >>> res = run_points(m, [m.values({"delta": d}) for d in (0.3, 0.8)], 1e-8)
    >>> [r.stable for r in res]
    [True, False]
    """
    values = [np.asarray(v, dtype=float) for v in values]
    n = len(values)
    if n == 0:
        return []
    task = task if isinstance(task, Task) else Task(float(task))
    store = Checkpoint.of(checkpoint)
    blocks = [np.stack(values[c]) for c in _chunks_of(n, store, executor)]
    keys = [] if store is None else [
        block_key(b, task.accuracy, task.steps, task.method, task.keep_monodromy,
                  model_identity(model)) for b in blocks]
    done = _loaded(store, keys, blocks, bar)

    def finished(k, res):
        done[k] = res
        if store is not None:
            store.save(keys[k], res)
        if bar is not None:
            bar.update(len(res))

    tasks = [(k, blocks[k]) for k in range(len(blocks)) if k not in done]
    if tasks:
        if executor is None or (isinstance(executor, LocalExecutor) and executor.parent_lane
                                and (executor.workers <= 1 or n < 4)):
            for k, vals in tasks:
                finished(k, compute_chunk(model, vals, task))
        elif isinstance(executor, LocalExecutor):
            run_on_local(executor, model, tasks, task, finished)
        else:
            _run_foreign(executor, model, tasks, task, finished)
    return [r for k in range(len(blocks)) for r in done[k]]


def _chunks_of(n: int, store, executor) -> list[slice]:
    """The chunks of ``n`` points: for another executor (a cluster, maybe large) and no
    checkpoint, up to 256 chunks of >= 16 points, balanced by its scheduler, never fewer
    than a local run has; for local runs and checkpoint blocks the same chunks whatever
    the executor and its number of workers (a run resumes with any)."""
    local = executor is None or isinstance(executor, LocalExecutor)
    if store is None and not local:
        return split_chunks(n, max(chunk_count(n, default_workers()), min(256, n // 16)))
    return split_chunks(n, chunk_count(n, default_workers()))


def _loaded(store, keys, blocks, bar) -> dict[int, list]:
    """The blocks a checkpoint already holds, by chunk index (the bar updated)."""
    done: dict[int, list] = {}
    if store is None:
        return done
    for k, (key, b) in enumerate(zip(keys, blocks, strict=True)):
        loaded = store.load(key, len(b))
        if loaded is not None:
            done[k] = loaded
    if bar is not None and done:
        bar.update(sum(len(r) for r in done.values()))
    return done


def _run_foreign(executor: Executor, model, tasks, task: Task, finished) -> None:
    """Every chunk submitted at once (the executor balances them), collected as they
    finish; on a failure or an interrupt the chunks not started are cancelled."""
    ref = model_ref(model, payload=True)
    futures = {executor.submit(compute_in_worker, ref, vals, task): k for k, vals in tasks}
    try:
        for fut in as_completed(futures):
            finished(futures[fut], unpack_results(result_of(fut)))
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise


def executor_for(workers: int | None = None, scheduler=None) -> Executor:
    """The executor of the command line's ``--workers N`` / ``--scheduler ADDRESS``.

    Parameters
    ----------
    workers : int, optional
        Local lanes (default: all cores; 1: this process only), see
        :class:`LocalExecutor`. Ignored with ``scheduler``.
    scheduler : str or dask.distributed.Client, optional
        Address of a Dask scheduler (``tcp://host:8786``): its client's executor,
        closing the client when shut down; or a Client (its executor, the client left
        open).

    Returns
    -------
    concurrent.futures.Executor
        To be used as a context manager, or shut down by the caller.

    Raises
    ------
    EngineMountError
        dask.distributed is not installed, or the scheduler cannot be reached.
    """
    if scheduler is None:
        return LocalExecutor(workers)
    if hasattr(scheduler, "get_executor"):
        return scheduler.get_executor()
    try:
        from dask.distributed import Client
    except ImportError as exc:
        raise EngineMountError("`scheduler`: a Dask scheduler was given but dask.distributed "
                               "is not installed (pip install 'enginemount[dask]')") from exc
    try:
        client = Client(scheduler)
    except (OSError, TimeoutError, ValueError) as exc:
        raise EngineMountError(f"`scheduler`: cannot connect to {scheduler!r}: {exc}") from exc
    return _DaskExecutor(client)


class _DaskExecutor(Executor):
    """``client.get_executor()`` that closes its client when shut down."""

    def __init__(self, client):
        self.client = client
        self._inner = client.get_executor()

    def submit(self, fn, /, *args, **kwargs):
        return self._inner.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        try:
            self._inner.shutdown(wait=wait and not cancel_futures)
        finally:
            self.client.close()

    def __exit__(self, exc_type, exc, tb):
        self.shutdown(wait=exc_type is None)
        return False
