"""Bad input to a periodic system or an analysis: one line naming the argument and the
problem (issue 27, item 6), and quantities with units taken as in a problem file."""

from __future__ import annotations

import warnings

import casadi as ca
import numpy as np
import pint
import pytest

import enginemount
from enginemount import PeriodicSystem, floquet, periodic_response
from enginemount.errors import ProblemError
from enginemount.examples import paper_engine_example
from enginemount.response.harmonic import harmonic_balance

t = ca.SX.sym("t")


def _system(**kwargs):
    args = {"M": 1.0, "D": 0.1, "K": 2.0, "period": 1.0, **kwargs}
    return PeriodicSystem(**args)


BAD_SYSTEMS = [
    ({"M": np.eye(2), "K": np.eye(2), "F": ca.vertcat(ca.cos(t), 0, 0), "time": t},
     ValueError, r"^`F` must be of shape \(2,\), got \(3, 1\)$"),
    ({"K": 1 + 0.1j}, TypeError, r"^`K` must be real, got a complex value"),
    ({"K": lambda t: 1 + 0.1j * np.cos(t)}, TypeError, r"^`K` must be real"),
    ({"D": "0.1"}, TypeError, r"^`D` must be numeric, got str"),
    ({"M": -1.0}, ValueError, r"^`M` must be positive definite: .*\(a negative mass matrix\)$"),
    ({"M": np.diag([1.0, -2.0]), "K": np.eye(2)}, ValueError,
     r"^`M` must be positive definite: .*\(an indefinite mass matrix\)$"),
    ({"M": np.zeros((2, 2)), "K": np.eye(2)}, ValueError, r"^`M` must be positive definite"),
    ({"K": 1 + 0.1 * t, "time": t}, ValueError,
     r"^`K` is not periodic with `period` = 1 s: K\(t \+ period\) differs"),
    ({"K": 2 + ca.cos(t), "time": t, "period": np.pi}, ValueError,
     r"^`K` is not periodic with `period` = 3.14159 s"),
    ({"F": lambda t: [t]}, ValueError, r"^`F` is not periodic"),
    ({"period": 0.0}, ValueError, r"^`period` must be a finite time > 0"),
    ({"period": "0.5 m"}, ValueError,
     r"^`period` expected a time \(s\), got '0.5 m', which is \[length\]$"),
    ({"period": "half a second"}, ValueError, r"^`period` must be a number, or 'VALUE UNIT'"),
    ({"breakpoints": ["0.1 kg"]}, ValueError, r"^`breakpoints\[0\]` expected a time"),
    ({"K": np.ones((2, 3)), "M": np.eye(2)}, ValueError, r"^`K` must be of shape \(2, 2\)"),
    ({"parameter_values": [1.0, 2.0], "K": ca.Function("K", [t, ca.SX.sym("p", 1)], [t])},
     ValueError, r"^`parameter_values` has 2 entries, the parameters have 1$"),
]


@pytest.mark.parametrize("kwargs, error, match", BAD_SYSTEMS)
def test_bad_systems_are_refused_in_one_line(kwargs, error, match):
    with pytest.raises(error, match=match) as info:
        _system(**kwargs)
    assert "\n" not in str(info.value)


def test_first_order_names_its_own_arguments():
    with pytest.raises(ValueError, match=r"^`A` is not periodic"):
        PeriodicSystem.first_order(lambda t: -1.0 + 0.1 * t, period=1.0)
    with pytest.raises(ValueError, match=r"^`f` must be of shape \(2,\)"):
        PeriodicSystem.first_order(-np.eye(2), f=ca.vertcat(ca.cos(t), 0, 1), period=1.0,
                                   time=t)
    with pytest.raises(TypeError, match=r"`period` is required"):
        PeriodicSystem.first_order(-1.0)


def test_an_unknown_option_is_named_with_the_options():
    for build in (lambda **o: PeriodicSystem(1.0, 0.0, 1.0, 1.0, **o),
                  lambda **o: PeriodicSystem.first_order(-1.0, period=1.0, **o)):
        with pytest.raises(TypeError, match=r"keyword argument `break_points` \(its options: "
                                            r"time, parameters, parameter_values, name, "
                                            r"breakpoints\)$"):
            build(break_points=[0.5])
    named = PeriodicSystem(1.0, 0.0, 1.0, 1.0, name="one", breakpoints=[0.5])
    assert (named.name, named.breakpoints) == ("one", (0.5,))


def test_a_period_given_to_a_few_digits_is_warned():
    with pytest.warns(UserWarning, match=r"`K` is periodic with `period` = .* only to"):
        _system(K=2 + ca.cos(2 * np.pi * t), time=t, period=1 + 1e-8)


def test_analyses_refuse_what_is_not_a_system():
    def K(t):
        return 2.0

    for call in (lambda: floquet(K), lambda: periodic_response(K),
                 lambda: harmonic_balance(K)):
        with pytest.raises(TypeError, match=r"^`system` must be a PeriodicSystem, got "
                                            r"function: build one first"):
            call()
    with pytest.raises(TypeError, match=r"^`systems\[1\]` must be a PeriodicSystem"):
        enginemount.floquet_many([_system(), "x"])
    with pytest.raises(TypeError, match=r"^`systems` must be a sequence"):
        enginemount.floquet_many(_system())
    with pytest.raises(TypeError, match=r"^`accuracy` must be a number"):
        floquet(_system(), accuracy="high")


def test_a_response_without_forcing_is_refused():
    for call in (periodic_response, harmonic_balance):
        with pytest.raises(ValueError, match=r"^`system` has no forcing, so its periodic "
                                             r"response is zero: give the forcing as `F=`"):
            call(_system())


@pytest.mark.parametrize("method, option, known", [
    ("collocation", "steps", "intervals, degree, scheme"),
    ("shooting", "intervals", "steps"),
    ("collocation", "interval", "intervals, degree, scheme"),
])
def test_an_option_of_another_method_is_refused(method, option, known):
    forced = _system(F=ca.cos(2 * np.pi * t), time=t)
    with pytest.raises(TypeError, match=rf"the option `{option}`, which method "
                                        rf"'{method}' does not take \(its options: {known}\)$"):
        periodic_response(forced, method, **{option: 8})


def test_times_with_units():
    ureg = pint.UnitRegistry()
    a = _system(period="500 ms", breakpoints=["100 ms"])
    b = _system(period=ureg.Quantity(0.5, "s"), breakpoints=ureg.Quantity([100.0], "ms"))
    assert a.period == b.period == 0.5
    assert a.breakpoints == b.breakpoints == (0.1,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no unit stripped on the way
        c = PeriodicSystem.first_order(-1.0, period=ureg.Quantity(2.0, "min"))
    assert c.period == 120.0


def test_engine_analyses_take_speeds_with_units():
    """What a problem file accepts: ``"1800 rpm"`` is 30 Hz, a stiffness in N/mm."""
    from enginemount.analyses.multipliers import multipliers_at

    model = paper_engine_example(8500.0)
    v = model.values({"speed_hz": "1800 rpm", "mounts.symmetric.stiffness.z": "150 N/mm"})
    w = model.values({"speed_hz": 30.0, "mounts.symmetric.stiffness.z": 1.5e5})
    np.testing.assert_allclose(v, w, rtol=1e-15, atol=0)
    with pytest.raises(ProblemError, match=r"^speed_hz: expected a speed \(Hz\), got '3 m'"):
        model.values({"speed_hz": "3 m"})
    a = multipliers_at(model, "1800 rpm")
    b = multipliers_at(model, pint.UnitRegistry().Quantity(30.0, "Hz"))
    assert a.speed_hz == pytest.approx(30.0, rel=1e-15) and b.speed_hz == 30.0
    assert np.abs(a.floquet.multipliers - b.floquet.multipliers).max() <= 1e-12


def test_floquet_many_is_exported():
    from enginemount.monodromy.driver import floquet_many

    assert enginemount.floquet_many is floquet_many
    assert "floquet_many" in dir(enginemount)


def test_an_example_in_place_of_its_system_points_to_it():
    from enginemount.examples import spring_chain_example

    with pytest.raises(TypeError, match=r"^`system` must be a PeriodicSystem, got SpringChain: "
                                        r"its `.system` is one$"):
        floquet(spring_chain_example(2))
