"""Floquet chunks on the processes of this machine, this process computing too.

See :class:`LocalExecutor`; :func:`~enginemount.execution.points.run_points` drives it
with :func:`run_on_local`; :func:`run_lanes` is the lane scheduling it shares with the
multi-start (:mod:`enginemount.design.starts`).
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait

from enginemount.errors import EngineMountError
from enginemount.execution.checkpoint import unpack_results
from enginemount.execution.chunks import (
    compute_chunk,
    compute_in_worker,
    model_ref,
    result_of,
    worker_init,
    worker_ready,
)
from enginemount.execution.workers import REGISTRY

__all__ = ["LocalExecutor", "PREFETCH", "default_workers", "run_lanes"]

#: Chunks queued per local worker by default (see :class:`LocalExecutor`).
PREFETCH = 2


def default_workers() -> int:
    """All local cores (``os.sched_getaffinity`` where available)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:      # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _start_method(name: str | None) -> str:
    import multiprocessing as mp
    import sys

    where = "`start_method`" if name is not None else "ENGINEMOUNT_START_METHOD"
    chosen = name if name is not None else os.environ.get("ENGINEMOUNT_START_METHOD")
    if not chosen:
        chosen = "fork" if sys.platform.startswith("linux") else "spawn"
    if chosen not in mp.get_all_start_methods():
        raise EngineMountError(f"{where}: start method {chosen!r} is not available here "
                               f"({', '.join(mp.get_all_start_methods())})")
    return chosen


class LocalExecutor(Executor):
    """Processes on this machine, and this process itself as one more lane.

    :func:`run_points` gives this process chunks too, and each worker :attr:`prefetch`
    chunks as soon as it has answered an empty task, then the next one each time it
    finishes one (a completion callback in the pool's thread): a worker never waits for
    this process (busy with its own chunk, holding the GIL) to hand out work. Other
    callers use it as any executor (``submit`` runs in the worker processes, or here when
    there are none). The processes start at the first use and serve every later run
    until :meth:`shutdown`; a failed or interrupted run ends them at once (they ignore
    Ctrl-C) and the next use starts new ones.

    Parameters
    ----------
    workers : int, optional
        Lanes computing chunks (default: all cores, :func:`default_workers`): this
        process and ``workers - 1`` processes, or ``workers`` processes without
        ``parent_lane``. ``1``: everything in this process.
    start_method : str, optional
        ``fork`` (the default on Linux: a worker is a copy of this process, ready in
        milliseconds, holding the modules, the compiled kernels and the model), or
        ``spawn`` (elsewhere: macOS frameworks are not fork-safe; a worker spends half a
        second importing NumPy, SciPy and CasADi); default from the environment variable
        ``ENGINEMOUNT_START_METHOD`` if set.
    parent_lane : bool
        Whether this process computes chunks too.
    prefetch : int
        Chunks queued per worker: the next one waits in its pipe while it computes.

    Examples
    --------
    >>> from enginemount.execution.points import run_points
    >>> from enginemount.models.sdof import SdofModel
    >>> m = SdofModel.build(0.3, 0.4)
    >>> with LocalExecutor(2) as ex:
    ...     res = run_points(m, [m.values({"delta": d}) for d in (0.3, 0.8)], 1e-8,
    ...                      executor=ex)
    >>> [r.stable for r in res]
    [True, False]
    """

    def __init__(self, workers: int | None = None, *, start_method: str | None = None,
                 parent_lane: bool = True, prefetch: int = PREFETCH):
        workers = default_workers() if workers is None else workers
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise EngineMountError(f"`workers`: must be an integer >= 1, got {workers!r}")
        if isinstance(prefetch, bool) or not isinstance(prefetch, int) or prefetch < 1:
            raise EngineMountError(f"`prefetch`: must be an integer >= 1, got {prefetch!r}")
        self.workers = workers
        self.start_method = _start_method(start_method)
        self.parent_lane = bool(parent_lane)
        self.prefetch = prefetch
        self._pool = None
        self._pids = None
        self._inherited: set[str] = set()       # model keys the workers were forked with
        self._closed = False
        self._lock = threading.Lock()

    @property
    def processes(self) -> int:
        """Worker processes (besides this one)."""
        return self.workers - 1 if self.parent_lane else self.workers

    @property
    def running(self) -> bool:
        """Whether worker processes are up (they start at the first use)."""
        return self._pool is not None

    def inherits(self, model) -> bool:
        """Whether the running workers were forked holding ``model`` (a task need not
        carry its pickle, :func:`~enginemount.execution.chunks.model_ref`)."""
        return model_ref(model, payload=False).key in self._inherited

    def pool_for(self, model=None):
        """The worker processes, started now if needed; forked ones inherit ``model``."""
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with self._lock:
            if self._closed:
                raise RuntimeError("cannot schedule new futures after shutdown")
            if self._pool is None:
                context = mp.get_context(self.start_method)
                self._pids = context.SimpleQueue()
                pool = ProcessPoolExecutor(self.processes, mp_context=context,
                                           initializer=worker_init, initargs=(self._pids,))
                if self.start_method == "fork" and model is not None:
                    key = model_ref(model, payload=False).key
                    REGISTRY.models[key] = model
                    try:
                        pool.submit(worker_ready)       # forks every worker now
                    finally:
                        REGISTRY.models.pop(key, None)
                    self._inherited = {key}
                self._pool = pool
            return self._pool

    def reference(self, model):
        """The :class:`~enginemount.execution.workers.ModelRef` a chunk of ``model`` is
        sent with: the key alone where the workers were forked holding it, else with its
        pickle."""
        return model_ref(model, payload=not self.inherits(model))

    def submit(self, fn, /, *args, **kwargs) -> Future:
        if self.processes == 0:
            if self._closed:
                raise RuntimeError("cannot schedule new futures after shutdown")
            fut = Future()
            try:
                fut.set_result(fn(*args, **kwargs))
            except Exception as exc:       # noqa: BLE001 - handed to the caller
                fut.set_exception(exc)
            return fut
        return self.pool_for().submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        with self._lock:
            self._closed = True
            pool, self._pool = self._pool, None
        if pool is not None:
            pool.shutdown(wait=wait, cancel_futures=cancel_futures)

    def _terminate(self) -> None:
        """End the workers now (a failed or interrupted run): queued chunks are
        cancelled, running ones killed; the next use starts new workers.

        Public APIs only: ``ProcessPoolExecutor.terminate_workers`` where Python has it
        (3.14), else the workers' own process ids (sent by :func:`~enginemount.execution.
        chunks.worker_init`), ended by ``SIGTERM`` and reaped by ``multiprocessing.
        active_children``."""
        with self._lock:
            pool, self._pool, self._inherited = self._pool, None, set()
            pids, self._pids = self._pids, None
        if pool is None:
            return
        if hasattr(pool, "terminate_workers"):
            pool.terminate_workers()
            return
        started = set()
        while pids is not None and not pids.empty():
            started.add(pids.get())
        pool.shutdown(wait=False, cancel_futures=True)
        _end(started)

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            self._terminate()
        self.shutdown(wait=exc_type is None)
        return False

    def __repr__(self) -> str:
        return (f"LocalExecutor(workers={self.workers}, start_method={self.start_method!r},"
                f" parent_lane={self.parent_lane}, prefetch={self.prefetch})")


def run_on_local(ex: LocalExecutor, model, tasks, task, finished) -> None:
    """The chunks ``tasks`` (``(index, values)`` pairs, in order) on ``ex``'s workers and,
    if it has a parent lane, this process; ``finished(index, results)`` as each ends.

    A forked worker (Linux) is ready within milliseconds; a spawned one spends about
    half a second importing Python, NumPy, SciPy, CasADi, while this process computes
    chunks. A worker is given ``ex.prefetch`` chunks when it has answered an empty task
    and the next one each time it finishes one (:func:`run_lanes`), so it never waits for
    this process to hand out work, and neither lane waits for the other by more than a
    chunk or two at the end. Results come back packed. Which lane computes a chunk does
    not change its results. A failure or an interrupt (Ctrl-C) ends the workers at once
    (:meth:`LocalExecutor._terminate`); finished chunks stay finished.
    """
    pool = ex.pool_for(model)
    ref = ex.reference(model)
    run_lanes(ex, pool, tasks, lambda vals: pool.submit(compute_in_worker, ref, vals, task),
              lambda vals: compute_chunk(model, vals, task), finished, prefetch=ex.prefetch,
              fetch=lambda fut: unpack_results(result_of(fut)))


def run_lanes(ex: LocalExecutor, pool, items, submit, here, finished, *, prefetch: int = 1,
              fetch=result_of) -> None:
    """Work ``items`` on ``ex``'s worker processes (``pool``) and, if ``ex`` has a parent
    lane, on this process, each item once, in the order given as lanes free up.

    Parameters
    ----------
    ex : LocalExecutor
    pool : concurrent.futures.ProcessPoolExecutor
        ``ex``'s workers (:meth:`LocalExecutor.pool_for`).
    items : iterable of (key, payload)
    submit : callable
        ``submit(payload) -> Future``: the item on a worker.
    here : callable
        ``here(payload) -> result``: the item in this process.
    finished : callable
        ``finished(key, result)``, in this process, as each item ends.
    prefetch : int
        Items queued per worker: it is given ``prefetch`` when it has answered an empty
        task, then the next one each time it finishes one (a completion callback in the
        pool's thread), so it never waits for this process (busy with its own item,
        holding the GIL) to hand out work.
    fetch : callable
        ``fetch(future) -> result`` of a worker's item (default: its result, a worker's
        error re-raised here).

    A failure or an interrupt (Ctrl-C) drops the queued items and ends the workers at once
    (:meth:`LocalExecutor._terminate`), and propagates.
    """
    lanes = _Lanes(items, submit, finished, prefetch, fetch)
    try:
        lanes.run(ex, pool, here)
    except BaseException:
        # interrupted or failed: queued items dropped, workers ended
        lanes.drop()
        ex._terminate()
        raise


class _Lanes:
    """The state of :func:`run_lanes`: the queue of items, those in flight on workers,
    and the items a broken pool refused."""

    def __init__(self, items, submit, finished, prefetch: int, fetch):
        self.queue, self.inflight, self.lock = deque(items), {}, threading.Lock()
        self.refused: list[BaseException] = []
        self.submit, self.finished, self.prefetch, self.fetch = submit, finished, prefetch, fetch

    def feed(self, _=None) -> None:
        """The next item to a worker; runs in the pool's thread when a worker is ready or
        has finished an item."""
        with self.lock:
            if not self.queue:
                return
            key, payload = self.queue.popleft()
            try:
                fut = self.submit(payload)
            except RuntimeError as exc:   # the pool is broken or shutting down
                self.queue.appendleft((key, payload))
                self.refused.append(exc)
                return
            self.inflight[fut] = key
        fut.add_done_callback(self.feed)

    def take(self):
        with self.lock:
            return self.queue.popleft() if self.queue else None

    def collect(self) -> None:
        """Every finished worker item handed to ``finished``."""
        with self.lock:
            done = [f for f in self.inflight if f.done()]
            keys = [self.inflight.pop(f) for f in done]
        for fut, key in zip(done, keys, strict=True):
            self.finished(key, self.fetch(fut))

    def ready(self, fut) -> None:
        """A worker answered its empty task: ``prefetch`` items for it."""
        if not fut.cancelled() and fut.exception() is None:
            for _ in range(self.prefetch):
                self.feed()

    def drop(self) -> None:
        with self.lock:
            self.queue.clear()

    def run(self, ex: LocalExecutor, pool, here) -> None:
        """Until every item is done: this process takes the next item when it is a lane,
        else waits for the workers."""
        pings = [pool.submit(worker_ready) for _ in range(ex.processes)]
        for p in pings:
            p.add_done_callback(self.ready)
        while True:
            self.collect()
            item = self.take() if ex.parent_lane else None
            if item is not None:
                self.finished(item[0], here(item[1]))
                continue
            with self.lock:
                pending, left = list(self.inflight), bool(self.queue)
            if not pending and not left:
                return
            if pending:
                wait(pending, return_when=FIRST_COMPLETED)
                continue
            self._starting(pings)

    def _starting(self, pings) -> None:
        """Items left, none in flight: workers starting (spawn), about to be fed by a
        callback, or unable to start (then no item would ever be taken: raise)."""
        for p in pings:
            if p.cancelled():
                raise RuntimeError("local workers did not start")
            if p.done() and p.exception() is not None:
                raise p.exception()
        if self.refused:
            raise self.refused[0]
        starting = [p for p in pings if not p.done()]
        if starting:
            wait(starting, timeout=0.05, return_when=FIRST_COMPLETED)
        else:
            time.sleep(0.005)


def _end(pids: set[int], timeout: float = 1.0) -> None:
    """``SIGTERM`` to the worker processes ``pids`` (children of this process), then
    wait up to ``timeout`` s while ``multiprocessing.active_children`` reaps them."""
    import multiprocessing as mp
    import signal

    for pid in pids:
        try:
            os.kill(pid, signal.SIGTERM)
        except (ProcessLookupError, PermissionError):   # already gone
            pass
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and {c.pid for c in mp.active_children()} & pids:
        time.sleep(0.01)
