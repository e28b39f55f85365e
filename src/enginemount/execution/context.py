"""The run context: the options of one run that travel from the caller (the command
line, :func:`enginemount.run`) down to the numerics, in one object."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:     # only for the annotation: concurrent.futures costs start-up
    from concurrent.futures import Executor

__all__ = ["RunContext"]


@dataclass(frozen=True)
class RunContext:
    """Run options that travel from the caller down to the numerics.

    Attributes
    ----------
    executor : concurrent.futures.Executor or None
        Where sweeps and charts evaluate their points (and an optimisation its starts):
        None runs them in this process
        (or on :attr:`workers` local processes); a process pool or Dask's
        ``client.get_executor()`` otherwise. Results do not depend on it.
    workers : int or None
        Local processes when no ``executor`` is given (default: the problem's
        ``analysis.workers``, else all cores).
    scheduler : str or None
        Address of a Dask scheduler (default: the problem's ``analysis.scheduler``).
    progress : bool or None
        Progress bars: None shows them on a terminal only.
    checkpoint : Path or None
        Folder where finished blocks of points are kept, so an interrupted run resumes.
    """

    executor: Executor | None = None
    workers: int | None = None
    scheduler: str | None = None
    progress: bool | None = None
    checkpoint: Path | None = None

    def defaulted(self, spec) -> RunContext:
        """This context with the workers and the scheduler an analysis spec gives where
        the caller gave none (the one place where the spec's ``workers`` and
        ``scheduler`` are read)."""
        return replace(self, workers=self.workers if self.workers is not None
                       else getattr(spec, "workers", None),
                       scheduler=self.scheduler if self.scheduler is not None
                       else getattr(spec, "scheduler", None))
