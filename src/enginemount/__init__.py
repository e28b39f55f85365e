"""enginemount: engines on elastic mounts with time-periodic mass and velocity matrices."""

from .errors import EngineMountError, ModelError, ProblemError
from .floquet import FloquetResult, floquet
from .system import PeriodicSystem

__all__ = ["PeriodicSystem", "floquet", "FloquetResult", "EngineMountError", "ModelError",
           "ProblemError"]

__version__ = "0.1.0"
