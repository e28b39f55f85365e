"""The worker registry: the one module-level state of enginemount.

A worker process keeps the models (and the design NLPs of a multi-start) it was sent,
by key, so that it builds their samplers and compiled Functions once, not once per
chunk; the parent keeps, for each model object it has sent, the key and the pickle it
sent it under, so that a model is pickled once per run and a worker that holds it is
sent the key alone. Both live in :data:`REGISTRY`, an instance of :class:`Registry`.

The parent's references are kept by ``id()`` of the model object, with a weak
reference whose callback drops the entry when the object dies: a model (a frozen
dataclass of CasADi Functions and dicts) is neither hashable nor meant to carry the
registry's bookkeeping itself. An ``id`` can be reused only after its object died, and
the entry goes with it.
"""

from __future__ import annotations

import pickle
import uuid
import weakref
from dataclasses import dataclass

__all__ = ["ModelRef", "Registry", "REGISTRY"]


@dataclass(frozen=True)
class ModelRef:
    """A model as a chunk carries it: its key, and its pickle unless the worker has it."""

    key: str
    payload: bytes | None = None


class Registry:
    """What this process holds for the chunks and starts it computes or sends.

    Attributes
    ----------
    models : dict
        Models this process holds, by key (a worker's cache: at most :attr:`keep`, the
        oldest dropped first).
    nlps : dict
        Design NLPs this process holds, by key (the multi-start's workers).
    keep : int
        The most models (and NLPs) kept.
    """

    def __init__(self, keep: int = 4):
        self.models: dict[str, object] = {}
        self.nlps: dict[str, object] = {}
        self.keep = keep
        self._sent: dict[int, tuple] = {}

    def reference(self, model, payload: bool) -> ModelRef:
        """The reference of ``model`` (the same key for the same object while it lives),
        with its pickle (made once) if ``payload``."""
        entry = self._sent.get(id(model))
        if entry is None or entry[0]() is not model:
            i = id(model)
            try:
                alive = weakref.ref(model, lambda _, i=i: self._sent.pop(i, None))
            except TypeError:                  # not weak-referenceable: not remembered
                alive = None
            entry = (alive or (lambda: model), uuid.uuid4().hex, [None])
            if alive is not None:
                self._sent[i] = entry
        if payload and entry[2][0] is None:
            entry[2][0] = pickle.dumps(model, protocol=pickle.HIGHEST_PROTOCOL)
        return ModelRef(entry[1], entry[2][0] if payload else None)

    def model_of(self, ref: ModelRef):
        """The model a chunk refers to: held, or unpickled from the chunk and kept."""
        model = self.models.get(ref.key)
        if model is None:
            if ref.payload is None:
                from enginemount.errors import EngineMountError

                raise EngineMountError("internal: a worker was sent a model it does not hold")
            model = pickle.loads(ref.payload)
            self.hold(self.models, ref.key, model)
        return model

    def hold(self, store: dict, key: str, value) -> None:
        """Keep ``value`` under ``key`` in ``store``, the oldest dropped beyond
        :attr:`keep`."""
        while len(store) >= self.keep:
            store.pop(next(iter(store)))
        store[key] = value


#: This process's registry.
REGISTRY = Registry()
