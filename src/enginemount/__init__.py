"""enginemount: engines on elastic mounts with time-periodic mass and velocity matrices."""

from .errors import EngineMountError, ModelError, ProblemError
from .floquet import FloquetResult, floquet
from .models.mathieu import mathieu_system
from .models.sdof import sdof_system
from .response import PeriodicResponse, periodic_response
from .system import PeriodicSystem

__all__ = ["PeriodicSystem", "floquet", "FloquetResult", "mathieu_system", "sdof_system",
           "periodic_response", "PeriodicResponse",
           "EngineMountError", "ModelError", "ProblemError"]

__version__ = "0.1.0"
