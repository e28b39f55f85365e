"""The multi-start's local solves (``analysis.starts``) on the run's executor.

:func:`parallel_starts` gives :func:`~enginemount.design.optimizer.optimize_mounts` a
``solve_starts`` that hands the first round's local Ipopt solves to an executor. A
worker receives picklable inputs only: the model as a chunk of points carries it
(:func:`~enginemount.execution.chunks.model_ref`: its key, and its pickle unless the
worker holds it, kept in :data:`~enginemount.execution.workers.REGISTRY`) and the
pickled :class:`~enginemount.design.problem.DesignProblem`; it builds the NLP from them
once and keeps it for the next start (:data:`WORKER_NLPS`). The results come back in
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

from enginemount.design.nlp import DesignNLP
from enginemount.design.optimizer import solve_round, solve_starts_serially
from enginemount.execution.chunks import PortableError, model_of, model_ref, result_of
from enginemount.execution.local import LocalExecutor, run_lanes
from enginemount.execution.points import executor_for

__all__ = ["parallel_starts", "starts_for", "nlp_threads", "WORKER_NLPS"]

#: NLPs this process built for starts sent to it, by (model key, problem digest,
#: thread); at most :data:`_KEEP`, the oldest dropped first.
WORKER_NLPS: dict[tuple, DesignNLP] = {}
_KEEP = 2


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
    nlp = WORKER_NLPS.get(key)
    if nlp is None:
        nlp = DesignNLP(model_of(ref), pickle.loads(blob))
        while len(WORKER_NLPS) >= _KEEP:
            WORKER_NLPS.pop(next(iter(WORKER_NLPS)))
        WORKER_NLPS[key] = nlp
    return nlp


def _solve_start(ref, blob: bytes, speeds, weights, x0, f0):
    """One start in a worker: ``(x, stats, status, evaluations)``, the NLP term
    evaluations this solve made. SIGINT is left alone (the parent handles Ctrl-C)."""
    try:
        nlp = _worker_nlp(ref, blob)
        before = dict(nlp.evaluations)
        x, stats, status = solve_round(nlp, speeds, weights, x0, f0, nlp.problem.max_iter,
                                       interruptible=False)
        return (x, _portable_stats(stats), status,
                {k: nlp.evaluations[k] - before[k] for k in before})
    except Exception as exc:
        raise PortableError(exc) from None


def parallel_starts(executor: Executor | None, model):
    """``solve_starts`` for :func:`~enginemount.design.optimizer.optimize_mounts` on
    ``executor`` (module docstring).

    Parameters
    ----------
    executor : concurrent.futures.Executor or None
        None, or a :class:`LocalExecutor` with one lane: the serial solves
        (:func:`~enginemount.design.optimizer.solve_starts_serially`).
    model : EngineModel
        The model ``optimize_mounts`` is given (sent to the workers).

    Returns
    -------
    callable
        ``(nlp, speeds, weights, points, f0) -> [(x, stats, status), ...]`` in the order
        of ``points``; the workers' NLP term evaluations are added to
        ``nlp.evaluations``.
    """
    if executor is None or (isinstance(executor, LocalExecutor) and executor.processes == 0):
        return solve_starts_serially

    def solve(nlp, speeds, weights, points, f0):
        if len(points) < 2:
            return solve_starts_serially(nlp, speeds, weights, points, f0)
        blob = pickle.dumps(nlp.problem, protocol=pickle.HIGHEST_PROTOCOL)
        args = (blob, list(map(float, speeds)), list(map(float, weights)))
        if isinstance(executor, LocalExecutor):
            out = run_on_local(executor, model, nlp, args, points, f0)
        else:
            out = _run_foreign(executor, model, args, points, f0)
        for res in out:
            for k, v in (res[3] if len(res) > 3 else {}).items():
                nlp.evaluations[k] += v
        return [res[:3] for res in out]

    return solve


@contextmanager
def starts_for(context, spec, model, starts: int):
    """The ``solve_starts`` of a run (None: the serial default): with ``starts > 1``,
    on ``context.executor``, else on an executor made for the run from ``workers`` and
    ``scheduler`` (the context's, else the spec's; default all local cores), shut down
    when the block ends."""
    if starts < 2:
        yield None
    elif context.executor is not None:
        yield parallel_starts(context.executor, model)
    else:
        workers = context.workers if context.workers is not None else spec.workers
        scheduler = context.scheduler if context.scheduler is not None else spec.scheduler
        with executor_for(workers, scheduler) as ex:
            yield parallel_starts(ex, model)


def nlp_threads(context, spec, starts: int) -> int:
    """Threads for the NLP's speeds (:class:`~enginemount.design.nlp.DesignNLP`; the
    result does not depend on them): ``workers`` (the context's, else the spec's), else
    the cores this process may use; 1 with ``starts > 1``, whose local solves run in
    parallel processes instead (one lane: one after another, on one thread)."""
    if starts > 1:
        return 1
    workers = context.workers if context.workers is not None else spec.workers
    if workers is not None:
        return max(1, int(workers))
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                   # not on Linux
        return os.cpu_count() or 1


def _run_foreign(executor: Executor, model, args, points, f0) -> list:
    ref = model_ref(model, payload=True)
    futures = [executor.submit(_solve_start, ref, *args, x0, f0) for x0 in points]
    try:
        return [result_of(fut) for fut in futures]
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise


def run_on_local(ex: LocalExecutor, model, nlp, args, points, f0) -> list:
    """Starts on ``ex``'s worker processes, one each at a time (:func:`~enginemount.
    analyses.local_executor.run_lanes`), and on this process if it is a lane
    (``ex.parent_lane``)."""
    blob, speeds, weights = args
    key = _nlp_key(model_ref(model, payload=False).key, blob)
    fresh = not ex.running and ex.start_method == "fork"
    if fresh:                  # workers forked now inherit this NLP: none builds its own
        WORKER_NLPS[key] = nlp
    try:
        pool = ex.pool_for(model)
    finally:
        if fresh:
            WORKER_NLPS.pop(key, None)
    ref = model_ref(model, payload=model_ref(model, payload=False).key not in ex._inherited)
    done: dict[int, tuple] = {}
    run_lanes(ex, pool, enumerate(points),
              lambda x0: pool.submit(_solve_start, ref, blob, speeds, weights, x0, f0),
              lambda x0: solve_round(nlp, speeds, weights, x0, f0, nlp.problem.max_iter),
              done.__setitem__)
    return [done[i] for i in range(len(points))]
