"""What one chunk of Floquet points computes, and how the model reaches the process that
computes it (see :func:`~enginemount.execution.points.run_points`).

A chunk carries a :class:`_ModelRef`: a key, the same for every chunk of the same model
object, and, unless the worker already holds the model, its pickle (made once per model
object: 17 ms and 250 kB for the 6-DOF paper model, 57 ms and 1.3 MB for the consistent
one). A worker unpickles a model the first time it sees its key and keeps it in
:data:`WORKER_MODELS`, so it builds its coefficient sampler once, not once per chunk (a fresh
copy of the paper model costs 11 ms to unpickle and about 70 ms more on its first
chunk, the consistent one 63 ms and 100 ms). Forked local workers inherit the model and
are sent the key alone (:class:`~enginemount.execution.local.LocalExecutor`).
"""

from __future__ import annotations

import pickle
import uuid
import weakref
from dataclasses import dataclass, replace

import numpy as np

from enginemount.errors import EngineMountError
from enginemount.execution.checkpoint import pack_results
from enginemount.monodromy.driver import DEFAULT_METHOD, floquet, floquet_many

__all__ = ["split_chunks", "chunk_count", "model_ref", "WORKER_MODELS"]   # for the executors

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


#: Models this process holds for chunks sent by reference, by key (a cache: at most
#: :data:`_KEEP`, the oldest dropped first).
WORKER_MODELS: dict[str, object] = {}
_KEEP = 4

#: This process's references of the models it has sent: id -> (weakref, key, [pickle]).
_SENT: dict[int, tuple] = {}


@dataclass(frozen=True)
class _ModelRef:
    """A model as a chunk carries it: its key, and its pickle unless the worker has it."""

    key: str
    payload: bytes | None = None


def model_ref(model, payload: bool) -> _ModelRef:
    """The reference of ``model`` (the same key for the same object while it lives),
    with its pickle (made once) if ``payload``."""
    entry = _SENT.get(id(model))
    if entry is None or entry[0]() is not model:
        i = id(model)
        try:
            alive = weakref.ref(model, lambda _, i=i: _SENT.pop(i, None))
        except TypeError:                  # not weak-referenceable: not remembered
            alive = None
        entry = (alive or (lambda: model), uuid.uuid4().hex, [None])
        if alive is not None:
            _SENT[i] = entry
    if payload and entry[2][0] is None:
        entry[2][0] = pickle.dumps(model, protocol=pickle.HIGHEST_PROTOCOL)
    return _ModelRef(entry[1], entry[2][0] if payload else None)


def _model_of(ref: _ModelRef):
    model = WORKER_MODELS.get(ref.key)
    if model is None:
        if ref.payload is None:
            raise EngineMountError("internal: a worker was sent a model it does not hold")
        model = pickle.loads(ref.payload)
        while len(WORKER_MODELS) >= _KEEP:
            WORKER_MODELS.pop(next(iter(WORKER_MODELS)))
        WORKER_MODELS[ref.key] = model
    return model


def _compute(ref: _ModelRef, values, task: _Task):
    """A chunk in a worker: its results packed (:func:`~.checkpoint.pack_results`)."""
    try:
        return pack_results(_chunk(_model_of(ref), values, task))
    except Exception as exc:
        raise _Portable(exc) from None


class _Portable(Exception):
    """Carries a worker's exception to the caller as itself: an exception whose
    ``__init__`` does not take its ``args`` back (``ProblemError(path, message)``) fails
    to unpickle, which a ``ProcessPoolExecutor`` reports as a broken pool instead."""

    def __init__(self, exc: Exception):
        super().__init__(exc)
        self.exc = exc

    def __reduce__(self):
        e = self.exc
        return _rebuild, (type(e), e.args, dict(getattr(e, "__dict__", {})))


def _result(fut):
    """``fut.result()``, a worker's exception raised as itself (also where it was not
    pickled: a thread pool)."""
    try:
        return fut.result()
    except _Portable as exc:
        raise exc.exc from None


def _rebuild(cls, args, state):
    exc = cls.__new__(cls)
    exc.args = args
    exc.__dict__.update(state)
    return exc


def _ready():
    return True


def _worker_init():
    """Local workers leave Ctrl-C to the parent, which ends them (see
    :meth:`~enginemount.execution.local.LocalExecutor._terminate`)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
