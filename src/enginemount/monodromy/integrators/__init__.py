"""The Floquet integrators, chosen by name.

Each integrator is a small class (:class:`~enginemount.monodromy.integrators.base.Integrator`
is the contract) that knows its order, its step control and how it computes one level
of the step ladder:

============  ==============================================  ==========================
name          class                                           method
============  ==============================================  ==========================
``rk4``       :class:`~.rk4.RK4`                              classical RK4, the paper's
``gauss<p>``  :class:`~.gauss.GaussLegendre` (order ``p``)    Gauss-Legendre, even
                                                              ``p`` from 2 to 40
``hill``      :class:`~.hill.Hill`                            Hill's method (harmonic
                                                              balance, a cross-check)
============  ==============================================  ==========================

``"gauss16"`` (:data:`DEFAULT_METHOD`) is the default.

How names resolve
-----------------
This module imports nothing heavy (no numpy, scipy or casadi), so that the problem
schema can validate an ``integrator:`` key with :func:`check_method` at import cost
zero. :data:`INTEGRATORS` maps each name family to a ``"module:Class"`` string;
:func:`integrator_for` checks the name, imports the module with :mod:`importlib` on first
use and returns an instance (cached per name: the instances are immutable). Adding an
integrator is one module and one line here. Code that needs a class or function imports
it from its defining submodule (``from enginemount.monodromy.integrators.gauss import
GaussLegendre``).
"""

from __future__ import annotations

import importlib
from functools import cache

__all__ = ["INTEGRATORS", "DEFAULT_METHOD", "MAX_STEPS", "check_method", "integrator_for"]

#: Integrator of :func:`~enginemount.monodromy.driver.floquet` unless told otherwise:
#: Gauss-Legendre, order 16.
DEFAULT_METHOD = "gauss16"

#: Upper limit of steps per period in the automatic selection.
MAX_STEPS = 2**21

#: Name family -> ``"module:Class"``; ``gauss`` takes the order as a suffix.
INTEGRATORS = {
    "rk4": "enginemount.monodromy.integrators.rk4:RK4",
    "gauss": "enginemount.monodromy.integrators.gauss:GaussLegendre",
    "hill": "enginemount.monodromy.integrators.hill:Hill",
}


def _parse(name) -> tuple[str, tuple]:
    """``(family, constructor arguments)`` of a valid name; ValueError otherwise."""
    if name in ("rk4", "hill"):
        return name, ()
    if isinstance(name, str) and name.startswith("gauss") and name[5:].isdigit():
        order = int(name[5:])
        if order % 2 == 0 and 2 <= order <= 40:
            return "gauss", (order,)
    raise ValueError(f"`method` must be 'rk4', 'hill' or 'gauss<order>' with an even order "
                     f"from 2 to 40 (e.g. 'gauss16'), got {name!r}")


def check_method(name: str) -> str:
    """Validate an integrator name and return it; imports nothing.

    >>> check_method("gauss16")
    'gauss16'
    >>> check_method("gauss7")
    Traceback (most recent call last):
    ...
    ValueError: `method` must be 'rk4', 'hill' or 'gauss<order>' ... got 'gauss7'
    """
    _parse(name)
    return name


@cache
def _resolve(family: str):
    module, _, cls = INTEGRATORS[family].partition(":")
    return getattr(importlib.import_module(module), cls)


@cache
def _named(name: str):
    family, args = _parse(name)
    return _resolve(family)(*args)


def integrator_for(method):
    """The integrator for ``method``: a registered name (see the module docstring), or an
    integrator instance, returned as is (e.g. ``GaussLegendre(16, split_dofs=False)``).

    >>> integrator_for("gauss16").order, integrator_for("rk4").order
    (16, 4)
    """
    if isinstance(method, str):
        return _named(method)
    if hasattr(method, "levels") and hasattr(method, "name"):
        return method
    raise ValueError(f"`method` must be an integrator name or instance, got {method!r}")
