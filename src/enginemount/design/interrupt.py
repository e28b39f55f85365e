"""Ctrl-C during an Ipopt solve.

Ipopt runs inside CasADi's C++ code; a ``KeyboardInterrupt`` raised by Python's default
SIGINT handler inside one of the model's Python callbacks is caught by CasADi as a failed
evaluation, and Ipopt goes on (it cuts the step back) and may report an optimum. So, for
the duration of a solve, :class:`SolveInterrupt` replaces the handler by one that only
records the signal, and gives Ipopt an iteration callback that stops it at the next
iteration once the signal came. The caller then raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import signal
import threading
from contextlib import contextmanager

import casadi as ca

__all__ = ["SolveInterrupt"]


class SolveInterrupt(ca.Callback):
    """Ipopt ``iteration_callback`` returning "stop" once SIGINT was received.

    Parameters
    ----------
    nx, ng : int
        Numbers of variables and constraints of the NLP.

    Examples
    --------
    >>> stop = SolveInterrupt(2, 1)
    >>> opts = {"iteration_callback": stop}       # doctest: +SKIP
    >>> with stop.installed():                     # doctest: +SKIP
    ...     sol = solver(x0=...)
    >>> stop.requested
    False
    """

    def __init__(self, nx: int, ng: int):
        ca.Callback.__init__(self)
        self.nx, self.ng = nx, ng
        self.requested = False
        self.construct("interrupt", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = {"f": 1, "x": self.nx, "lam_x": self.nx, "g": self.ng, "lam_g": self.ng}
        return ca.Sparsity.dense(n.get(ca.nlpsol_out(i), 0), 1)

    def eval(self, arg):
        return [1 if self.requested else 0]

    def _handler(self, signum, frame):
        self.requested = True

    @contextmanager
    def installed(self):
        """Record SIGINT instead of raising, while the block runs (main thread only: a
        signal handler cannot be set elsewhere, and SIGINT goes to the main thread)."""
        if threading.current_thread() is not threading.main_thread():
            yield self
            return
        previous = signal.signal(signal.SIGINT, self._handler)
        try:
            yield self
        finally:
            signal.signal(signal.SIGINT, previous)
