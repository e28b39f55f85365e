"""Hill's method against the time-stepping monodromy (Gauss-Legendre, the default):
two independent Floquet methods."""

import numpy as np
import pytest
from scipy.special import mathieu_a, mathieu_b

from enginemount import floquet, mathieu_system, sdof_system
from enginemount.models import ConsistentFormulation, PaperFormulation, build_model
from enginemount.monodromy.spectra import match_multipliers
from enginemount.plant.engine import table1_plant


def hill(system, harmonics):
    """Hill's method with a fixed number of harmonics."""
    return floquet(system, steps=harmonics, method="hill")


def close(a, b):
    return float(np.abs(match_multipliers(a, b) - a).max())


@pytest.mark.parametrize("system", [
    mathieu_system(2.5, 0.6), mathieu_system(1.0, 0.3), mathieu_system(5.0, 2.0, 0.05),
    sdof_system(0.9, 0.5), sdof_system(0.9, 0.5, "consistent"), sdof_system(2.0, 0.8),
])
def test_hill_matches_monodromy_on_small_systems(system):
    h = hill(system, 12)
    f = floquet(system, accuracy=1e-11)
    assert close(f.multipliers, h.multipliers) < 1e-9
    assert h.error_estimate < 1e-9


@pytest.mark.parametrize("m", [1, 2])
def test_hill_on_mathieu_transition_curves(m):
    """On a_m(q) and b_m(q) the multipliers are a double (-1)^m."""
    q = 1.2
    for a in (mathieu_a(m, q), mathieu_b(m, q)):
        b = hill(mathieu_system(a, q), 16).multipliers
        assert np.abs(b - (-1) ** m).max() < 1e-6


@pytest.mark.parametrize("formulation", [PaperFormulation(), ConsistentFormulation()])
def test_hill_matches_monodromy_on_engine(formulation):
    s = build_model(table1_plant(5666.667, 5.36), formulation).system()
    f = floquet(s, accuracy=1e-10)
    h = hill(s, 8)
    assert close(f.multipliers, h.multipliers) < 1e-8
    assert h.instability_factor == pytest.approx(f.instability_factor, abs=1e-8)
