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

from .floquet import DEFAULT_METHOD, floquet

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


def _chunk(model, values, accuracy, steps, method=DEFAULT_METHOD):
    return [floquet(model.system(v), accuracy=accuracy, steps=steps, method=method)
            for v in values]


def _chunk_in_worker(values, accuracy, steps, method=DEFAULT_METHOD):
    return _chunk(_WORKER_MODEL, values, accuracy, steps, method)


def _split(n: int, parts: int) -> list[slice]:
    edges = np.linspace(0, n, parts + 1).round().astype(int)
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def _key(values, accuracy, steps, coefficients, method=DEFAULT_METHOD) -> str:
    import hashlib

    h = hashlib.sha256()
    h.update(np.ascontiguousarray(np.array(values)).tobytes())
    h.update(repr((accuracy, steps, method, coefficients.n_instructions(),
                   coefficients.name())).encode())
    return h.hexdigest()[:20]


def _save(path, results) -> None:
    from pathlib import Path

    arrays = {f: np.array([getattr(r, f) for r in results]) for f in _FIELDS}
    arrays["accuracy"] = np.array([np.nan if r.accuracy is None else r.accuracy
                                   for r in results])
    tmp = Path(str(path) + ".tmp.npz")
    np.savez(tmp, **arrays)
    tmp.rename(path)


def _load(path):
    from .floquet import FloquetResult

    with np.load(path) as z:
        n = z["steps"].size
        return [FloquetResult(**{f: (z[f][i].item() if z[f][i].ndim == 0 else z[f][i])
                                 for f in _FIELDS},
                              accuracy=None if np.isnan(z["accuracy"][i]) else
                              float(z["accuracy"][i])) for i in range(n)]


_FIELDS = ("multipliers", "monodromy", "period", "steps", "error_estimate",
           "liouville_residual", "trace_integral", "converged", "method")


def run_points(model, values: Sequence[np.ndarray], accuracy: float, steps: int | None,
               workers: int | None = None, scheduler: str | None = None, bar=None,
               checkpoint=None, method: str = DEFAULT_METHOD):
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
    if checkpoint is not None:
        return _run_resumable(model, values, accuracy, steps, workers, scheduler, bar,
                              checkpoint, method)
    if scheduler is not None:
        return _run_dask(model, values, accuracy, steps, scheduler, bar, method)
    workers = default_workers() if workers is None else int(workers)
    if workers <= 1 or n < 4:
        out = []
        for v in values:
            out.append(floquet(model.system(v), accuracy=accuracy, steps=steps, method=method))
            if bar is not None:
                bar.update(1)
        return out
    chunks = _split(n, min(n, 8 * workers))
    results: list = [None] * len(chunks)
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init,
                             initargs=(model,)) as pool:
        futures = {pool.submit(_chunk_in_worker, values[s], accuracy, steps, method): k
                   for k, s in enumerate(chunks)}
        for fut in as_completed(futures):
            k = futures[fut]
            results[k] = fut.result()
            if bar is not None:
                bar.update(chunks[k].stop - chunks[k].start)
    return [r for part in results for r in part]


def _run_dask(model, values, accuracy, steps, scheduler, bar, method=DEFAULT_METHOD):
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
        futures = [client.submit(_chunk, remote, values[s], accuracy, steps, method,
                                 pure=False)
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


def _run_resumable(model, values, accuracy, steps, workers, scheduler, bar, checkpoint,
                   method=DEFAULT_METHOD):
    """Blocks of points saved to ``checkpoint`` (a folder) as they finish; blocks already
    there (same inputs, same model) are loaded instead of computed."""
    from pathlib import Path

    folder = Path(checkpoint)
    folder.mkdir(parents=True, exist_ok=True)
    blocks = _split(len(values), max(1, len(values) // 64))
    out = []
    for s in blocks:
        block = values[s]
        path = folder / f"{_key(block, accuracy, steps, model.coefficients, method)}.npz"
        if path.exists():
            res = _load(path)
            if bar is not None:
                bar.update(len(res))
        else:
            res = run_points(model, block, accuracy, steps, workers, scheduler, bar,
                             method=method)
            _save(path, res)
        out.extend(res)
    return out
