"""What one chunk of Floquet points computes, and how the model reaches the process that
computes it (see :func:`~enginemount.execution.points.run_points`).

A chunk carries a :class:`~enginemount.execution.workers.ModelRef`: a key, the same for
every chunk of the same model object, and, unless the worker already holds the model,
its pickle (made once per model object: 17 ms and 250 kB for the 6-DOF paper model,
57 ms and 1.3 MB for the consistent one). A worker unpickles a model the first time it
sees its key and keeps it in its registry (:data:`~enginemount.execution.workers.
REGISTRY`), so it builds its coefficient sampler once, not once per chunk (a fresh copy
of the paper model costs 11 ms to unpickle and about 70 ms more on its first chunk, the
consistent one 63 ms and 100 ms). Forked local workers inherit the model and are sent
the key alone (:class:`~enginemount.execution.local.LocalExecutor`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from enginemount.execution.checkpoint import pack_results
from enginemount.execution.workers import REGISTRY, ModelRef
from enginemount.monodromy.driver import DEFAULT_METHOD, floquet, floquet_many

__all__ = ["Task", "compute_chunk", "compute_in_worker", "split_chunks", "chunk_count",
           "model_ref", "model_of", "PortableError", "result_of", "worker_init", "worker_ready"]

@dataclass(frozen=True)
class Task:
    """What every point of a run computes (see :func:`~enginemount.execution.points.
    run_points`): the requested accuracy of the multipliers, fixed ``steps`` per period
    (None: the automatic selection), the integrator, and whether the results keep their
    monodromy."""

    accuracy: float = 1e-8
    steps: int | None = None
    method: str = DEFAULT_METHOD
    keep_monodromy: bool = True


def compute_chunk(model, values, task: Task):
    systems = [model.system(v) for v in values]
    if task.steps is None:
        # batched: a point's result does not depend on the others in its chunk
        return floquet_many(systems, task.accuracy, method=task.method,
                            keep_monodromy=task.keep_monodromy)
    out = [floquet(s, accuracy=task.accuracy, steps=task.steps, method=task.method)
           for s in systems]
    return out if task.keep_monodromy else [replace(r, monodromy=None) for r in out]


def chunk_count(n: int, cores: int) -> int:
    """Chunks for ``n`` points on a machine with ``cores`` cores: 256 points each where
    that makes enough of them; otherwise 32 per core (balance at the end of a parallel
    run) of at least 64 points. A chunk is one batched call
    (:func:`~enginemount.monodromy.driver.floquet_many`): 256 points cost about 6 % less
    per point than 64 (measured on the 6-DOF chart), more gain nothing."""
    return max(1, n // 256, min(n // 64, 32 * cores))


def split_chunks(n: int, parts: int) -> list[slice]:
    edges = np.linspace(0, n, parts + 1).round().astype(int)
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def model_ref(model, payload: bool) -> ModelRef:
    """The reference of ``model`` for a chunk (:meth:`Registry.reference
    <enginemount.execution.workers.Registry.reference>`)."""
    return REGISTRY.reference(model, payload)


def model_of(ref: ModelRef):
    """The model a chunk refers to, in this process (:meth:`Registry.model_of
    <enginemount.execution.workers.Registry.model_of>`)."""
    return REGISTRY.model_of(ref)


def compute_in_worker(ref: ModelRef, values, task: Task):
    """A chunk in a worker: its results packed (:func:`~.checkpoint.pack_results`)."""
    try:
        return pack_results(compute_chunk(model_of(ref), values, task))
    except Exception as exc:
        raise PortableError(exc) from None


class PortableError(Exception):
    """Carries a worker's exception to the caller as itself: an exception whose
    ``__init__`` does not take its ``args`` back (``ProblemError(path, message)``) fails
    to unpickle, which a ``ProcessPoolExecutor`` reports as a broken pool instead."""

    def __init__(self, exc: Exception):
        super().__init__(exc)
        self.exc = exc

    def __reduce__(self):
        e = self.exc
        return _rebuild, (type(e), e.args, dict(getattr(e, "__dict__", {})))


def result_of(fut):
    """``fut.result()``, a worker's exception raised as itself (also where it was not
    pickled: a thread pool)."""
    try:
        return fut.result()
    except PortableError as exc:
        raise exc.exc from None


def _rebuild(cls, args, state):
    exc = cls.__new__(cls)
    exc.args = args
    exc.__dict__.update(state)
    return exc


def worker_ready():
    return True


def worker_init():
    """Local workers leave Ctrl-C to the parent, which ends them (see
    :meth:`~enginemount.execution.local.LocalExecutor._terminate`)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
