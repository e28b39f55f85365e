"""The multi-start's local solves and the global search's screening (``analysis.starts``)
on the run's executor.

:func:`parallel_starts` gives :func:`~enginemount.design.optimizer.optimize_mounts` a
:class:`StartLanes`, whose :meth:`~StartLanes.solve` hands the first round's local Ipopt
solves to an executor, and whose :meth:`~StartLanes.screen` hands it the NLP evaluations
of the sample of ``starts: auto`` (:mod:`enginemount.design.search`), in chunks: the two
methods of :class:`~enginemount.design.search.SerialStarts`, which runs them in this
process. A local solve or a chunk of the tied
sub-space carries the sub-space (:class:`~enginemount.design.search.TiedSpace`): the
worker sees its full NLP through it (:class:`~enginemount.design.search.SubspaceNLP`),
so it builds one NLP for both spaces. A
worker receives picklable inputs only: the model as a chunk of points carries it
(:func:`~enginemount.execution.chunks.model_ref`: its key, and its pickle unless the
worker holds it, kept in :data:`~enginemount.execution.workers.REGISTRY`) and the
pickled :class:`~enginemount.design.problem.DesignProblem`; it builds the NLP from them
once and keeps it for the next start (in the registry's NLPs). The results come back in
the order of the starts whatever the order they finish in, and
``optimize_mounts`` combines them as it combines serial solves: the same local optima,
the same best (tested).

On a :class:`~enginemount.execution.local.LocalExecutor` this process is a lane
too: it solves starts itself (with its own NLP, Ctrl-C caught as in a serial solve)
while each worker process solves one at a time, given the next when it finishes. Any
other executor (a process pool, Dask) gets every start at once. With one lane
(``workers: 1``) the solves stay in this process, one after another. Ctrl-C, or a
failure, ends the local workers at once (queued starts are dropped) and propagates:
the command line exits 130 and writes nothing.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import threading
from concurrent.futures import Executor
from contextlib import contextmanager

import numpy as np

from enginemount.design.ipopt import solve_round, solve_starts_serially
from enginemount.design.nlp import DesignNLP
from enginemount.design.search import SERIAL_STARTS, SerialStarts, SubspaceNLP, screen_serially
from enginemount.execution.chunks import PortableError, model_of, model_ref, result_of, split_chunks
from enginemount.execution.local import LocalExecutor, run_lanes
from enginemount.execution.points import executor_for
from enginemount.execution.workers import REGISTRY

__all__ = ["parallel_starts", "StartLanes", "starts_for", "nlp_threads"]

#: Chunks of a screened sample per lane (balance at the end: the points cost alike).
_CHUNKS_PER_LANE = 4


def _portable_stats(stats: dict) -> dict:
    """What ``optimize_mounts`` reads of Ipopt's statistics, in plain Python types."""
    its = stats.get("iterations", {}) or {}
    return {"success": bool(stats.get("success", False)),
            "iter_count": int(stats.get("iter_count", 0)),
            "return_status": str(stats.get("return_status", "unknown")),
            "iterations": {"obj": [float(v) for v in its.get("obj", [])]}}


def _nlp_key(model_key: str, blob: bytes) -> tuple:
    main = threading.current_thread() is threading.main_thread()
    return model_key, hashlib.sha256(blob).hexdigest(), None if main else threading.get_ident()


def _worker_nlp(ref, blob: bytes) -> DesignNLP:
    key = _nlp_key(ref.key, blob)
    nlp = REGISTRY.nlps.get(key)
    if nlp is None:
        nlp = DesignNLP(model_of(ref), pickle.loads(blob))
        REGISTRY.hold(REGISTRY.nlps, key, nlp)
    return nlp


def _view(ref, blob: bytes, sub: bytes | None):
    """The worker's NLP of ``blob``, seen from the sub-space ``sub`` if given."""
    nlp = _worker_nlp(ref, blob)
    return nlp if sub is None else SubspaceNLP(nlp, pickle.loads(sub), model_of(ref))


def _solve_start(ref, blob: bytes, sub, speeds, weights, x0, f0):
    """One start in a worker: ``(x, stats, status, evaluations)``, the NLP term
    evaluations this solve made. SIGINT is left alone (the parent handles Ctrl-C)."""
    try:
        nlp = _view(ref, blob, sub)
        before = dict(nlp.evaluations)
        x, stats, status = solve_round(nlp, speeds, weights, x0, f0, nlp.problem.max_iter,
                                       interruptible=False)
        return (x, _portable_stats(stats), status,
                {k: nlp.evaluations[k] - before[k] for k in before})
    except Exception as exc:
        raise PortableError(exc) from None


def _screen_chunk(ref, blob: bytes, sub, speeds, weights, points):
    """A chunk of the screened sample in a worker: ``(values, evaluations)``, ``values``
    the ``(f, g)`` of each point (:func:`~enginemount.design.search.screen_serially`)."""
    try:
        nlp = _view(ref, blob, sub)
        before = dict(nlp.evaluations)
        out = screen_serially(nlp, speeds, weights, points)
        return out, {k: nlp.evaluations[k] - before[k] for k in before}
    except Exception as exc:
        raise PortableError(exc) from None


def _parts(nlp):
    """``(full NLP, pickled problem, pickled sub-space or None)`` of what a task is of."""
    full = nlp.full
    blob = pickle.dumps(full.problem, protocol=pickle.HIGHEST_PROTOCOL)
    sub = None if full is nlp else pickle.dumps(nlp.space, protocol=pickle.HIGHEST_PROTOCOL)
    return full, blob, sub


def parallel_starts(executor: Executor | None, model):
    """How the first round runs on ``executor`` (module docstring): the ``solve_starts``
    of :func:`~enginemount.design.optimizer.optimize_mounts`.

    Parameters
    ----------
    executor : concurrent.futures.Executor or None
        None, or a :class:`LocalExecutor` with one lane: the serial solves
        (:data:`~enginemount.design.search.SERIAL_STARTS`).
    model : EngineModel
        The model ``optimize_mounts`` is given (sent to the workers).

    Returns
    -------
    SerialStarts
        Its ``solve(nlp, speeds, weights, points, f0) -> [(x, stats, status), ...]`` and
        ``screen(nlp, speeds, weights, points) -> [(f, g), ...]``, in the order of
        ``points`` (a :class:`StartLanes` on an executor); the workers' NLP term
        evaluations are added to ``nlp.evaluations``.
    """
    if executor is None or (isinstance(executor, LocalExecutor) and executor.processes == 0):
        return SERIAL_STARTS
    return StartLanes(executor, model)


class StartLanes(SerialStarts):
    """The first round's local solves (:meth:`solve`) and screening (:meth:`screen`) on
    an executor (:func:`parallel_starts`)."""

    def __init__(self, executor: Executor, model):
        self.executor, self.model = executor, model

    def solve(self, nlp, speeds, weights, points, f0):
        """One ``(x, stats, status)`` of a local solve per row of ``points``, in order."""
        if len(points) < 2:
            return solve_starts_serially(nlp, speeds, weights, points, f0)
        full, blob, sub = _parts(nlp)
        args = (blob, sub, list(map(float, speeds)), list(map(float, weights)))
        items = [(x0, f0) for x0 in points]
        out = self._run(full, nlp, _solve_start, args, items,
                        lambda x0, f0: solve_round(nlp, speeds, weights, x0, f0,
                                                   nlp.problem.max_iter))
        return [res[:3] for res in out]

    def screen(self, nlp, speeds, weights, points):
        """``(f, g)`` of the NLP's values at each row of ``points``, in order."""
        points = np.asarray(points, dtype=float)
        lanes = getattr(self.executor, "workers", None) or 2
        parts = split_chunks(len(points), max(1, min(len(points), _CHUNKS_PER_LANE * lanes)))
        if len(parts) < 2:
            return screen_serially(nlp, speeds, weights, points)
        full, blob, sub = _parts(nlp)
        args = (blob, sub, list(map(float, speeds)), list(map(float, weights)))
        out = self._run(full, nlp, _screen_chunk, args, [(points[p],) for p in parts],
                        lambda chunk: (screen_serially(nlp, speeds, weights, chunk), {}))
        return [v for values, _ in out for v in values]

    def _run(self, full, nlp, task, args, items, here) -> list:
        """``task(ref, *args, *item)`` for each item, on the executor (and on this process
        where it is a lane, by ``here(*item)``), in order; the workers' term evaluations
        are added to ``nlp.evaluations``."""
        if isinstance(self.executor, LocalExecutor):
            out = _run_local(self.executor, self.model, full, task, args, items, here)
        else:
            out = _run_foreign(self.executor, self.model, task, args, items)
        for res in out:
            for k, v in (res[-1] if isinstance(res[-1], dict) else {}).items():
                nlp.evaluations[k] += v
        return out


@contextmanager
def starts_for(context, spec, model, starts):
    """The ``solve_starts`` of a run: with ``starts`` other than 1 (``N > 1`` or
    ``auto``), on ``context.executor``, else on an executor made for the run from
    ``workers`` and ``scheduler`` (the context's, else the spec's; default all local
    cores), shut down when the block ends; with ``starts: 1``
    :data:`~enginemount.design.search.SERIAL_STARTS`."""
    if starts == 1:
        yield SERIAL_STARTS
    elif context.executor is not None:
        yield parallel_starts(context.executor, model)
    else:
        workers = context.workers if context.workers is not None else spec.workers
        scheduler = context.scheduler if context.scheduler is not None else spec.scheduler
        with executor_for(workers, scheduler) as ex:
            yield parallel_starts(ex, model)


def nlp_threads(context, spec, starts) -> int:
    """Threads for the NLP's speeds (:class:`~enginemount.design.nlp.DesignNLP`; the
    result does not depend on them): ``workers`` (the context's, else the spec's), else
    the cores this process may use; 1 with ``starts`` other than 1, whose local solves
    run in parallel processes instead (one lane: one after another, on one thread)."""
    if starts != 1:
        return 1
    workers = context.workers if context.workers is not None else spec.workers
    if workers is not None:
        return max(1, int(workers))
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                   # not on Linux
        return os.cpu_count() or 1


def _run_foreign(executor: Executor, model, task, args, items) -> list:
    ref = model_ref(model, payload=True)
    futures = [executor.submit(task, ref, *args, *item) for item in items]
    try:
        return [result_of(fut) for fut in futures]
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise


def _run_local(ex: LocalExecutor, model, nlp, task, args, items, here) -> list:
    """``items`` on ``ex``'s worker processes, one each at a time (:func:`~enginemount.
    execution.local.run_lanes`), and on this process if it is a lane
    (``ex.parent_lane``), by ``here``. Forked fresh, the workers inherit ``nlp`` (the
    full NLP): none builds its own."""
    blob = args[0]
    key = _nlp_key(model_ref(model, payload=False).key, blob)
    fresh = not ex.running and ex.start_method == "fork"
    if fresh:
        REGISTRY.nlps[key] = nlp
    try:
        pool = ex.pool_for(model)
    finally:
        if fresh:
            REGISTRY.nlps.pop(key, None)
    ref = model_ref(model, payload=not ex.inherits(model))
    done: dict[int, tuple] = {}
    run_lanes(ex, pool, enumerate(items), lambda item: pool.submit(task, ref, *args, *item),
              lambda item: here(*item), done.__setitem__)
    return [done[i] for i in range(len(items))]
