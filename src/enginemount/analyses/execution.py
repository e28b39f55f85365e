"""Running many independent Floquet points: serially, on all local cores, or on a Dask
cluster. Points are grouped into chunks; each chunk is computed by the same function
(:func:`~enginemount.floquet.floquet_many`, batched), and a point's result does not
depend on the chunk it is in, so results are identical whatever the executor (tested).
One pool of processes (or one Dask client) serves a whole run, checkpointed or not.

Local workers are forked on Linux (they inherit the model and the compiled kernels) and
spawned elsewhere (the model then travels in a pickle file read by the process
initialiser); on Dask the model is scattered once. Chunks finish in any order and are
put back in order. Local runs use this process as one of the lanes (see
:func:`_run_pool`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace

import numpy as np

from enginemount.errors import EngineMountError
from enginemount.monodromy.driver import DEFAULT_METHOD, floquet, floquet_many

__all__ = ["run_points", "default_workers"]

_WORKER_MODEL = None

#: Whether this process computes chunks too in a local pool run (tests switch it off to
#: make the worker processes compute everything).
PARENT_LANE = True


#: Chunks queued per local worker: the next one waits in its pipe while it computes the
#: current one, so it does not idle while a result travels back and this process (busy
#: with its own chunk, holding the GIL) hands out the next.
PREFETCH = 2

#: Start method of local worker processes: None picks :func:`start_method`'s default.
START_METHOD: str | None = None


def start_method() -> str:
    """``fork`` on Linux (a worker is ready in milliseconds instead of the half second a
    spawned one spends importing NumPy, SciPy and CasADi), ``spawn`` elsewhere (macOS
    frameworks are not fork-safe), unless :data:`START_METHOD` or the environment
    variable ``ENGINEMOUNT_START_METHOD`` says otherwise."""
    import multiprocessing as mp
    import sys

    chosen = START_METHOD or os.environ.get("ENGINEMOUNT_START_METHOD")
    if chosen is None:
        chosen = "fork" if sys.platform.startswith("linux") else "spawn"
    if chosen not in mp.get_all_start_methods():
        raise EngineMountError(f"ENGINEMOUNT_START_METHOD: start method {chosen!r} is not "
                               f"available here ({', '.join(mp.get_all_start_methods())})")
    return chosen


def default_workers() -> int:
    """All local cores (``os.sched_getaffinity`` where available)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:      # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@dataclass(frozen=True)
class _Task:
    """What every chunk of a run computes (see :func:`run_points`)."""

    accuracy: float
    steps: int | None
    method: str = DEFAULT_METHOD
    keep_monodromy: bool = True


def _chunk(model, values, task: _Task):
    systems = [model.system(v) for v in values]
    if task.steps is None:
        # batched: a point's result does not depend on the others in its chunk
        return floquet_many(systems, task.accuracy, method=task.method,
                            keep_monodromy=task.keep_monodromy)
    out = [floquet(s, accuracy=task.accuracy, steps=task.steps, method=task.method)
           for s in systems]
    return out if task.keep_monodromy else [replace(r, monodromy=None) for r in out]


def _ready():
    return True


def _init_with(model):
    """Worker initialiser of a forked pool: the model is inherited, not pickled."""
    global _WORKER_MODEL
    _WORKER_MODEL = model


def _init_from_file(path):
    """Worker initialiser: the model from its pickle (see :func:`_run_pool`). A worker
    that starts after the run has ended (and the file is gone) stays empty; it is
    never given work."""
    import pickle

    global _WORKER_MODEL
    try:
        with open(path, "rb") as f:
            _WORKER_MODEL = pickle.load(f)
    except OSError:
        _WORKER_MODEL = None

def _remove(path):
    try:
        os.remove(path)
    except OSError:
        pass


def _chunk_in_worker(values, task):
    return _pack(_chunk(_WORKER_MODEL, values, task))


def _chunk_packed(model, values, task):
    return _pack(_chunk(model, values, task))


def _chunk_count(n: int, cores: int) -> int:
    """Chunks for ``n`` points on a machine with ``cores`` cores: 256 points each where
    that makes enough of them; otherwise 32 per core (balance at the end of a parallel
    run) of at least 64 points. A chunk is one batched call
    (:func:`~enginemount.floquet.floquet_many`): 256 points cost about 6 % less per
    point than 64 (measured on the 6-DOF chart), more gain nothing."""
    return max(1, n // 256, min(n // 64, 32 * cores))


def _split(n: int, parts: int) -> list[slice]:
    edges = np.linspace(0, n, parts + 1).round().astype(int)
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def _key(values, task: _Task, coefficients) -> str:
    import hashlib

    h = hashlib.sha256()
    h.update(np.ascontiguousarray(np.array(values)).tobytes())
    h.update(repr((task.accuracy, task.steps, task.method, task.keep_monodromy,
                   coefficients.n_instructions(), coefficients.name())).encode())
    return h.hexdigest()[:20]


_FIELDS = ("multipliers", "monodromy", "period", "steps", "error_estimate",
           "liouville_residual", "trace_integral", "converged", "method")


def _pack(results) -> dict[str, np.ndarray]:
    """A chunk's results as one array per field: pickled about ten times faster than
    the list of dataclasses (6 ms for 625 points, which kept a worker idle while its
    result travelled back), and the format of the checkpoint files."""
    arrays = {f: np.array([getattr(r, f) for r in results]) for f in _FIELDS
              if f != "monodromy"}
    if results and results[0].monodromy is not None:
        arrays["monodromy"] = np.stack([r.monodromy for r in results])
    arrays["accuracy"] = np.array([np.nan if r.accuracy is None else r.accuracy
                                   for r in results])
    return arrays


def _unpack(arrays) -> list:
    """The results of :func:`_pack` (the same values, bit for bit)."""
    from enginemount.monodromy.driver import FloquetResult

    n = len(arrays["accuracy"])
    cols = [[None] * n if f not in arrays else
            list(arrays[f]) if arrays[f].ndim > 1 else arrays[f].tolist() for f in _FIELDS]
    acc = [None if a != a else a for a in np.asarray(arrays["accuracy"]).tolist()]
    return [FloquetResult(**dict(zip(_FIELDS, row, strict=True)), accuracy=a)
            for *row, a in zip(*cols, acc, strict=True)]


def _save(path, results) -> None:
    from pathlib import Path

    tmp = Path(str(path) + ".tmp.npz")
    np.savez(tmp, **_pack(results))
    tmp.rename(path)


def _load(path):
    with np.load(path) as z:
        return _unpack({k: z[k] for k in z.files})



def run_points(model, values: Sequence[np.ndarray], accuracy: float, steps: int | None,
               workers: int | None = None, scheduler: str | None = None, bar=None,
               checkpoint=None, method: str = DEFAULT_METHOD, keep_monodromy: bool = True):
    """Floquet results for every parameter vector in ``values``, in order.

    Parameters
    ----------
    workers : int, optional
        Local processes (default: all cores; 1 runs in this process).
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); overrides ``workers``.
    bar : tqdm bar, optional
        Updated by the number of points as chunks finish.
    checkpoint : path, optional
        Folder where finished blocks of points are saved, and found again by a later
        call with the same inputs (resume). One pool of workers serves all blocks.
    keep_monodromy : bool
        False: the results' ``monodromy`` is None (sweeps and charts need only the
        multipliers; a chart of 40,000 points would otherwise keep 46 MB of matrices
        and ship them from the workers).
    """
    values = [np.asarray(v, dtype=float) for v in values]
    task = _Task(accuracy, steps, method, keep_monodromy)
    n = len(values)
    if n == 0:
        return []
    if scheduler is None:
        workers = default_workers() if workers is None else int(workers)
        lanes = 1 if (workers <= 1 or n < 4) else workers
    else:
        lanes = None
    if checkpoint is None and scheduler is not None:
        # Dask: up to 256 tasks, which its scheduler balances over any cluster size
        chunks = _split(n, min(n, 256))
    else:
        # local runs and checkpoint blocks: the same chunks whatever the number of
        # workers (a run resumes with any), see _chunk_count
        chunks = _split(n, _chunk_count(n, default_workers()))
    if checkpoint is None:
        done: dict[int, list] = {}
        paths = None
    else:
        from pathlib import Path

        folder = Path(checkpoint)
        folder.mkdir(parents=True, exist_ok=True)
        paths = [folder / f"{_key(values[c], task, model.coefficients)}.npz" for c in chunks]
        done = {k: _load(p) for k, p in enumerate(paths) if p.exists()}
        if bar is not None:
            bar.update(sum(len(r) for r in done.values()))
    todo = [k for k in range(len(chunks)) if k not in done]

    def finished(k, res):
        done[k] = res
        if paths is not None:
            _save(paths[k], res)
        if bar is not None:
            bar.update(len(res))

    if todo:
        # one 2-D array per chunk: pickled at once, not array by array
        tasks = [(k, np.stack(values[chunks[k]])) for k in todo]
        if scheduler is not None:
            _run_dask(model, tasks, task, scheduler, finished)
        elif lanes == 1:
            for k, vals in tasks:
                finished(k, _chunk(model, vals, task))
        else:
            _run_pool(model, tasks, task, lanes, finished)
    return [r for k in range(len(chunks)) for r in done[k]]


def _run_pool(model, tasks, task, lanes, finished):
    """``lanes - 1`` worker processes and this process itself take chunks in order.

    A forked worker (Linux) is ready within milliseconds; a spawned one spends about
    half a second importing Python, NumPy, SciPy, CasADi and reading the model, while
    this process computes chunks. A worker is given :data:`PREFETCH` chunks when it has
    answered an empty task and the next one each time it finishes one (a completion
    callback), so it never waits for this process to hand out work, and neither lane
    waits for the other by more than a chunk or two at the end. Results come back
    packed (:func:`_pack`). Which lane computes a chunk does not change its results.
    """
    import atexit
    import multiprocessing as mp
    import pickle
    import tempfile
    import threading
    import time
    from collections import deque
    from concurrent.futures import FIRST_COMPLETED, wait

    method_ = start_method()
    if method_ == "fork":
        # the worker is a copy of this process: modules, compiled kernels and the model
        # are there already (no import, no pickle)
        init, initargs = _init_with, (model,)
    else:
        # The model travels in a file: passed as an initialiser argument, its pickle
        # would fill the pipe to the new process and block here until that process has
        # imported CasADi (half a second).
        fd, path = tempfile.mkstemp(prefix="enginemount-model-", suffix=".pkl")
        with os.fdopen(fd, "wb") as f:
            pickle.dump(model, f)
        atexit.register(_remove, path)
        init, initargs = _init_from_file, (path,)
    pool = ProcessPoolExecutor(max_workers=lanes - 1, mp_context=mp.get_context(method_),
                               initializer=init, initargs=initargs)
    queue, inflight, lock = deque(tasks), {}, threading.Lock()

    def feed(_=None):
        # runs in the pool's thread when a worker is ready or has finished a chunk
        with lock:
            if not queue:
                return
            k, vals = queue.popleft()
            try:
                fut = pool.submit(_chunk_in_worker, vals, task)
            except RuntimeError:          # the pool is shutting down: this run failed
                queue.appendleft((k, vals))
                return
            inflight[fut] = k
        fut.add_done_callback(feed)

    def take():
        with lock:
            return queue.popleft() if queue else None

    def collect():
        with lock:
            done = [f for f in inflight if f.done()]
            keys = [inflight.pop(f) for f in done]
        for fut, k in zip(done, keys, strict=True):
            finished(k, _unpack(fut.result()))

    try:
        def ready(_):
            for _ in range(PREFETCH):
                feed()

        for _ in range(lanes - 1):
            pool.submit(_ready).add_done_callback(ready)
        while True:
            collect()
            item = take() if PARENT_LANE else None
            if item is not None:
                finished(item[0], _chunk(model, item[1], task))
                continue
            with lock:
                pending, left = list(inflight), bool(queue)
            if not pending and not left:
                break
            if pending:
                wait(pending, return_when=FIRST_COMPLETED)
            else:
                time.sleep(0.01)          # chunks left, no worker ready yet
    except BaseException:
        # interrupted or failed: do not wait for the queued chunks (saved blocks stay)
        with lock:
            queue.clear()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    # workers still starting (a run shorter than their start-up) are not waited for
    pool.shutdown(wait=False)


def _run_dask(model, tasks, task, scheduler, finished):
    try:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed
    except ImportError as exc:   # pragma: no cover - optional dependency
        raise EngineMountError("a Dask scheduler was given but dask.distributed is not "
                               "installed (pip install 'enginemount[dask]')") from exc
    client = scheduler if hasattr(scheduler, "submit") else Client(scheduler)
    try:
        remote = client.scatter(model, broadcast=True)
        futures = [client.submit(_chunk_packed, remote, vals, task, pure=False)
                   for _, vals in tasks]
        index = {f.key: k for (k, _), f in zip(tasks, futures, strict=True)}
        for fut in dask_completed(futures):
            finished(index[fut.key], _unpack(fut.result()))
    finally:
        if not hasattr(scheduler, "submit"):
            client.close()
