"""enginemount: engines on elastic mounts with time-periodic mass and velocity matrices.

The public names are imported on first use, so that ``import enginemount`` (and the
command line's start) does not pay for CasADi, SciPy and matplotlib until they are
needed.
"""

from __future__ import annotations

from importlib import import_module

__version__ = "0.1.0"

_PUBLIC = {
    "load_problem": "enginemount.api",
    "run": "enginemount.api",
    "check": "enginemount.api",
    "write": "enginemount.api",
    "PeriodicSystem": "enginemount.periodic.system",
    "floquet": "enginemount.monodromy.driver",
    "floquet_many": "enginemount.monodromy.driver",
    "FloquetResult": "enginemount.monodromy.result",
    "mathieu_system": "enginemount.models.mathieu",
    "sdof_system": "enginemount.models.sdof",
    "periodic_response": "enginemount.response.periodic",
    "PeriodicResponse": "enginemount.response.periodic",
    "simulate": "enginemount.response.simulate",
    "SimulationResult": "enginemount.response.simulate",
    "EngineMountError": "enginemount.errors",
    "ModelError": "enginemount.errors",
    "ProblemError": "enginemount.errors",
}

__all__ = [*_PUBLIC, "__version__"]


def __getattr__(name: str):
    if name in _PUBLIC:
        value = getattr(import_module(_PUBLIC[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'enginemount' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
