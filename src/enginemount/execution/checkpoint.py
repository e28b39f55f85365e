"""Checkpoint folders: the finished blocks of a run of Floquet points, found again by a
later run with the same inputs (resume).

A block is one chunk of :func:`~enginemount.execution.points.run_points`, saved as an
``.npz`` file of one array per result field (:func:`pack_results`, no pickle) under a key that
hashes everything that changes its results: the parameter vectors, the accuracy, fixed
steps, integrator, ``keep_monodromy`` and the model's identity (:func:`model_identity`).
A block of another run therefore never matches. Files are written to a temporary file in
the same folder and renamed (``os.replace``), so an interrupted run leaves whole blocks
or none; the folder itself is created with the first block.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from enginemount.monodromy.result import FloquetResult

__all__ = ["Checkpoint", "block_key", "model_identity", "pack_results", "unpack_results",
           "RESULT_FIELDS"]

#: Version of the block format and of the meaning of its key: blocks of another version
#: are never loaded.
FORMAT = 3       # 3: a result's message and breakpoints are kept (issue 23)

RESULT_FIELDS = ("multipliers", "monodromy", "period", "steps", "error_estimate",
                 "liouville_residual", "trace_integral", "converged", "method", "message")


def pack_results(results) -> dict[str, np.ndarray]:
    """A chunk's results as one array per field: pickled about ten times faster than
    the list of dataclasses (6 ms for 625 points, which kept a worker idle while its
    result travelled back), and the format of the checkpoint files."""
    arrays = {f: np.array([getattr(r, f) for r in results]) for f in RESULT_FIELDS
              if f != "monodromy"}
    if results and results[0].monodromy is not None:
        arrays["monodromy"] = np.stack([r.monodromy for r in results])
    arrays["accuracy"] = np.array([np.nan if r.accuracy is None else r.accuracy
                                   for r in results])
    # breakpoints: a ragged list, as their counts and one flat array
    arrays["breakpoint_counts"] = np.array([len(r.breakpoints) for r in results], dtype=int)
    arrays["breakpoints"] = np.array([t for r in results for t in r.breakpoints], dtype=float)
    return arrays


def unpack_results(arrays) -> list:
    """The results of :func:`pack_results` (the same values, bit for bit)."""
    n = len(arrays["accuracy"])
    cols = [[None] * n if f not in arrays else
            list(arrays[f]) if arrays[f].ndim > 1 else arrays[f].tolist() for f in RESULT_FIELDS]
    acc = [None if a != a else a for a in np.asarray(arrays["accuracy"]).tolist()]
    counts = np.asarray(arrays["breakpoint_counts"], dtype=int)
    flat = np.asarray(arrays["breakpoints"], dtype=float).tolist()
    ends = np.cumsum(counts).tolist()
    bps = [tuple(flat[e - c:e]) for c, e in zip(counts.tolist(), ends, strict=True)]
    return [FloquetResult(**dict(zip(RESULT_FIELDS, row, strict=True)), accuracy=a,
                          breakpoints=bp)
            for *row, a, bp in zip(*cols, acc, bps, strict=True)]


def model_identity(model) -> str:
    """A content hash of what makes ``model``'s results: its class, formulation and the
    serialized form of its coefficient Function (deterministic across processes and
    runs; 1-2 ms for the 6-DOF paper model, 8-22 ms for the consistent one).

    Parameters
    ----------
    model : EngineModel or SdofModel
        Anything with a CasADi ``coefficients`` Function.

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    h = hashlib.sha256()
    h.update(repr((type(model).__module__, type(model).__qualname__,
                   getattr(model, "formulation", None))).encode())
    h.update(model.coefficients.serialize().encode())
    return h.hexdigest()


def block_key(values: np.ndarray, accuracy: float, steps: int | None, method: str,
              keep_monodromy: bool, identity: str) -> str:
    """The file name (without ``.npz``) of the block of points ``values``.

    Parameters
    ----------
    values : ndarray, shape (m, n_p)
        The block's parameter vectors, in order.
    accuracy, steps, method, keep_monodromy
        As given to :func:`~enginemount.execution.points.run_points`.
    identity : str
        :func:`model_identity` of the model.

    Returns
    -------
    str
        32 hexadecimal digits.
    """
    v = np.ascontiguousarray(values, dtype=float)
    h = hashlib.sha256()
    h.update(repr(("enginemount-block", FORMAT, identity, float(accuracy).hex(),
                   None if steps is None else int(steps), str(method), bool(keep_monodromy),
                   v.shape)).encode())
    h.update(v.tobytes())
    return h.hexdigest()[:32]


class Checkpoint:
    """A folder of finished blocks.

    Parameters
    ----------
    folder : str or Path
        Created when the first block is saved, not before: a run interrupted before
        then leaves no folder.
    fsync : bool
        Flush each block (and the folder entry) to the disk before going on: survives
        a power cut, at the cost of a disk flush per block.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> ck = Checkpoint(pathlib.Path(tempfile.mkdtemp()) / "ck")
    >>> ck.files(), ck.folder.exists()
    ([], False)
    """

    def __init__(self, folder, *, fsync: bool = False):
        self.folder = Path(folder)
        self.fsync = bool(fsync)

    @classmethod
    def of(cls, checkpoint) -> Checkpoint | None:
        """``checkpoint`` itself, a :class:`Checkpoint` of a folder, or None."""
        if checkpoint is None or isinstance(checkpoint, Checkpoint):
            return checkpoint
        return cls(checkpoint)

    def path(self, key: str) -> Path:
        return self.folder / f"{key}.npz"

    def files(self) -> list[Path]:
        """The blocks saved so far (none while the folder does not exist)."""
        return sorted(self.folder.glob("*.npz")) if self.folder.is_dir() else []

    def load(self, key: str, count: int) -> list | None:
        """The results of block ``key``, or None when it is missing, unreadable or does
        not hold ``count`` results (then it is computed again)."""
        arrays = self.load_arrays(key)
        if arrays is None:
            return None
        try:
            results = unpack_results(arrays)
        except (ValueError, KeyError, TypeError):
            return None
        return results if len(results) == count else None

    def load_arrays(self, key: str) -> dict | None:
        """The arrays of block ``key`` (any block: :meth:`save_arrays`), or None when it
        is missing or unreadable."""
        try:
            with np.load(self.path(key)) as z:
                return {k: z[k] for k in z.files}
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, TypeError, EOFError, zipfile.BadZipFile):
            return None

    def save(self, key: str, results) -> Path:
        """Write block ``key`` of Floquet results atomically (:meth:`save_arrays`)."""
        return self.save_arrays(key, pack_results(results))

    def save_arrays(self, key: str, arrays: dict) -> Path:
        """Write block ``key``, a dict of arrays (no pickle), atomically: a temporary
        file in the folder, renamed."""
        self.folder.mkdir(parents=True, exist_ok=True)
        target = self.path(key)
        fd, tmp = tempfile.mkstemp(dir=self.folder, prefix=f".{key}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **arrays)
                if self.fsync:
                    f.flush()
                    os.fsync(f.fileno())
            os.replace(tmp, target)
        except BaseException:
            try:
                os.remove(tmp)
            except OSError:
                pass
            raise
        if self.fsync and hasattr(os, "O_DIRECTORY"):
            dir_fd = os.open(self.folder, os.O_RDONLY | os.O_DIRECTORY)
            try:
                os.fsync(dir_fd)
            finally:
                os.close(dir_fd)
        return target

    def __repr__(self) -> str:
        return f"Checkpoint({str(self.folder)!r}, fsync={self.fsync})"
