"""The integrator registry: names, validation, and Hill's method as a selectable
integrator checked against Gauss-Legendre (two independent Floquet methods)."""

import importlib.util
import subprocess
import sys

import numpy as np
import pytest

from enginemount import floquet, mathieu_system, sdof_system
from enginemount.monodromy.driver import floquet_many
from enginemount.monodromy.integrators import (
    DEFAULT_METHOD,
    INTEGRATORS,
    check_method,
    integrator_for,
)
from enginemount.monodromy.integrators.gauss import GaussLegendre
from enginemount.monodromy.integrators.hill import Hill
from enginemount.monodromy.integrators.rk4 import RK4
from enginemount.monodromy.spectra import match_multipliers

NAMES = ["rk4", "hill"] + [f"gauss{p}" for p in range(2, 41, 2)]


@pytest.mark.parametrize("name", NAMES)
def test_each_name_resolves_to_its_integrator(name):
    integrator = integrator_for(name)
    assert check_method(name) == name
    assert integrator.name == name
    assert integrator is integrator_for(name)          # one immutable instance per name
    expected = {"rk4": (RK4, 4), "hill": (Hill, np.inf)}.get(name)
    cls, order = expected or (GaussLegendre, int(name[5:]))
    assert isinstance(integrator, cls) and integrator.order == order


def test_default_method_is_gauss16():
    assert DEFAULT_METHOD == "gauss16"
    assert floquet(mathieu_system(2.5, 0.6)).method == "gauss16"
    assert set(INTEGRATORS) == {"rk4", "gauss", "hill"}


@pytest.mark.parametrize("bad", ["gauss15", "gauss0", "gauss42", "gauss", "gauss-2", "rk5",
                                 "RK4", "Gauss16", "", "hill3", 16, None])
def test_bad_names_are_rejected_naming_the_value(bad):
    with pytest.raises(ValueError, match=f"`method` must be .*got {bad!r}"):
        check_method(bad)
    with pytest.raises(ValueError, match="`method`"):
        floquet(mathieu_system(2.5, 0.6), method=bad)


def test_an_integrator_instance_is_accepted():
    s = sdof_system(0.9, 0.5)
    a = floquet(s, accuracy=1e-10)
    b = floquet(s, accuracy=1e-10, method=GaussLegendre(16, split_dofs=False))
    assert b.method == "gauss16"
    assert np.abs(match_multipliers(a.multipliers, b.multipliers) - a.multipliers).max() \
        <= a.error_estimate + b.error_estimate
    with pytest.raises(ValueError, match="`order` must be an even integer"):
        GaussLegendre(7)


def test_the_registry_imports_nothing_heavy():
    """The problem schema validates `integrator:` keys with check_method: loading the
    registry module (alone, without the enginemount package) imports no numpy, scipy or
    casadi."""
    spec = importlib.util.find_spec("enginemount.monodromy.integrators")
    code = (f"import importlib.util, sys\n"
            f"spec = importlib.util.spec_from_file_location('reg', {spec.origin!r})\n"
            f"mod = importlib.util.module_from_spec(spec)\n"
            f"spec.loader.exec_module(mod)\n"
            f"mod.check_method('gauss16')\n"
            f"print(sorted(m for m in ('numpy', 'scipy', 'casadi') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def test_options_of_other_methods_are_rejected():
    s = mathieu_system(2.5, 0.6)
    with pytest.raises(ValueError, match="`extrapolate` applies to method 'rk4' only"):
        floquet(s, extrapolate=True)
    with pytest.raises(ValueError, match="`kernel` 'casadi' applies to method 'rk4' only"):
        floquet(s, kernel="casadi", method="hill")


SMOOTH = [mathieu_system(2.5, 0.6), mathieu_system(1.0, 0.3), mathieu_system(5.0, 2.0, 0.05),
          sdof_system(0.9, 0.5), sdof_system(0.9, 0.5, "consistent"), sdof_system(2.0, 0.8),
          sdof_system(0.3, 0.2), sdof_system(2.2, 0.5)]


@pytest.mark.parametrize("accuracy", [1e-6, 1e-10])
@pytest.mark.parametrize("system", SMOOTH)
def test_hill_agrees_with_gauss16_to_its_claimed_error(system, accuracy):
    """The error estimate of Hill's method, measured: the true error (against gauss16 at
    1e-13) is within Hill's estimate (plus the reference's own), and within the
    requested accuracy when Hill says it converged."""
    ref = floquet(system, accuracy=1e-13)
    h = floquet(system, accuracy=accuracy, method="hill")
    assert h.method == "hill" and h.monodromy is None and h.converged
    true = np.abs(match_multipliers(ref.multipliers, h.multipliers) - ref.multipliers).max()
    assert true <= h.error_estimate + ref.error_estimate
    assert true <= accuracy
    assert h.liouville_residual < 1e-9
    assert h.trace_integral == pytest.approx(ref.trace_integral, abs=1e-12)


def test_hill_in_floquet_many_matches_one_by_one():
    systems = SMOOTH[3:6]
    many = floquet_many(systems, accuracy=1e-9, method="hill")
    for s, r in zip(systems, many, strict=True):
        one = floquet(s, accuracy=1e-9, method="hill")
        assert np.array_equal(one.multipliers, r.multipliers)
        assert (one.steps, one.error_estimate) == (r.steps, r.error_estimate)


def test_hill_says_when_it_did_not_converge():
    """A strongly modulated SDOF equation needs more harmonics than the cap: the result
    says so instead of claiming the accuracy, and its estimate covers the true error
    (against gauss16 at 1e-13). (At a = 1.0 this equation sits on a transition curve,
    where Hill's round-off floor, about 1e-5, is reached before the cap: a floor, not a
    truncation, so that point is not used here.)"""
    system = sdof_system(1.3, 0.93)
    r = floquet(system, accuracy=1e-9, method=Hill(max_harmonics=20))
    assert not r.converged and r.error_estimate > 1e-9 and r.steps <= 20
    ref = floquet(system, accuracy=1e-13)
    true = np.abs(match_multipliers(ref.multipliers, r.multipliers) - ref.multipliers).max()
    assert true <= r.error_estimate + ref.error_estimate
