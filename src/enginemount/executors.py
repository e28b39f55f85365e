"""Running many independent Floquet points: serially, on all local cores, or on a Dask
cluster. Points are grouped into chunks; each chunk is computed by the same function,
so results are identical whatever the executor (tested).

The model travels to the workers once (process initialiser, or scattered on Dask);
chunks finish in any order and are put back in order.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

from .floquet import floquet

__all__ = ["run_points", "default_workers"]

_WORKER_MODEL = None


def default_workers() -> int:
    """All local cores (``os.sched_getaffinity`` where available)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:      # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _init(model):
    global _WORKER_MODEL
    _WORKER_MODEL = model


def _chunk(model, values, accuracy, steps):
    return [floquet(model.system(v), accuracy=accuracy, steps=steps) for v in values]


def _chunk_in_worker(values, accuracy, steps):
    return _chunk(_WORKER_MODEL, values, accuracy, steps)


def _split(n: int, parts: int) -> list[slice]:
    edges = np.linspace(0, n, parts + 1).round().astype(int)
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def run_points(model, values: Sequence[np.ndarray], accuracy: float, steps: int | None,
               workers: int | None = None, scheduler: str | None = None, bar=None):
    """Floquet results for every parameter vector in ``values``, in order.

    Parameters
    ----------
    workers : int, optional
        Local processes (default: all cores; 1 runs in this process).
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); overrides ``workers``.
    bar : tqdm bar, optional
        Updated by the number of points as chunks finish.
    """
    values = [np.asarray(v, dtype=float) for v in values]
    n = len(values)
    if scheduler is not None:
        return _run_dask(model, values, accuracy, steps, scheduler, bar)
    workers = default_workers() if workers is None else int(workers)
    if workers <= 1 or n < 4:
        out = []
        for v in values:
            out.append(floquet(model.system(v), accuracy=accuracy, steps=steps))
            if bar is not None:
                bar.update(1)
        return out
    chunks = _split(n, min(n, 8 * workers))
    results: list = [None] * len(chunks)
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init,
                             initargs=(model,)) as pool:
        futures = {pool.submit(_chunk_in_worker, values[s], accuracy, steps): k
                   for k, s in enumerate(chunks)}
        for fut in as_completed(futures):
            k = futures[fut]
            results[k] = fut.result()
            if bar is not None:
                bar.update(chunks[k].stop - chunks[k].start)
    return [r for part in results for r in part]


def _run_dask(model, values, accuracy, steps, scheduler, bar):
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed
    except ImportError as exc:   # pragma: no cover - optional dependency
        from .errors import EngineMountError

        raise EngineMountError("a Dask scheduler was given but dask.distributed is not "
                               "installed (pip install 'enginemount[dask]')") from exc
    client = scheduler if hasattr(scheduler, "submit") else Client(scheduler)
    try:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        chunks = _split(len(values), min(len(values), 8 * n_workers))
        remote = client.scatter(model, broadcast=True)
        futures = [client.submit(_chunk, remote, values[s], accuracy, steps, pure=False)
                   for s in chunks]
        index = {f.key: k for k, f in enumerate(futures)}
        results: list = [None] * len(chunks)
        for fut in dask_completed(futures):
            k = index[fut.key]
            results[k] = fut.result()
            if bar is not None:
                bar.update(chunks[k].stop - chunks[k].start)
    finally:
        if not hasattr(scheduler, "submit"):
            client.close()
    return [r for part in results for r in part]
