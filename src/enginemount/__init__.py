"""enginemount: engines on elastic mounts with time-periodic mass and velocity matrices."""

from enginemount.errors import EngineMountError, ModelError, ProblemError
from enginemount.monodromy.driver import FloquetResult, floquet
from enginemount.models.mathieu import mathieu_system
from enginemount.models.sdof import sdof_system
from enginemount.response.periodic import PeriodicResponse, periodic_response
from enginemount.periodic.system import PeriodicSystem

__all__ = ["PeriodicSystem", "floquet", "FloquetResult", "mathieu_system", "sdof_system",
           "periodic_response", "PeriodicResponse",
           "EngineMountError", "ModelError", "ProblemError"]

__version__ = "0.1.0"
