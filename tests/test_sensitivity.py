"""``kind: sensitivity`` (issue 25 item 3): every derivative against Richardson central
differences of the independent analysis paths (the adaptive Floquet engine, the modes of
the averaged system, the static equilibrium, the forced response), the collision of
multipliers named, the units typed, and the run through the writer."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

import enginemount
from enginemount.design.modal import modal_energy
from enginemount.models.averaged import mean_matrices
from enginemount.monodromy.driver import floquet
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.response.forced import forced_response
from enginemount.response.static import LoadCase, static_equilibrium
from enginemount.uncertainty.derivatives import (
    force_derivatives,
    instability_derivatives,
    mode_derivatives,
    static_derivatives,
)
from fixtures import study_view

ROOT = Path(__file__).resolve().parents[1]
BUNDLED = study_view("inline4-near-tongue-study", "sensitivity", drop=("tolerances",))
NAMES = ["mounts[0].stiffness.z", "mounts[2].position.x", "mounts[1].damping.y",
         "engine.frame.mass", "engine.crankshaft.inertia.xx"]


@pytest.fixture(scope="module")
def model():
    data = copy.deepcopy(BUNDLED)
    data["analysis"] = {"kind": "sensitivity", "speeds_hz": [8.1]}
    return model_for(parse_problem(data))


def richardson(fun, v0, i, rel=1e-3):
    """``(4 D(h/2) - D(h)) / 3`` of central differences ``D``: error O(h^4)."""
    h = rel * abs(v0[i])

    def at(x):
        v = v0.copy()
        v[i] = x
        return np.asarray(fun(v), dtype=float)

    d1 = (at(v0[i] + h) - at(v0[i] - h)) / (2 * h)
    d2 = (at(v0[i] + h / 2) - at(v0[i] - h / 2)) / h
    return (4 * d2 - d1) / 3


@pytest.mark.parametrize("speed", [8.1, 8.5])      # in the tongue, and beside it
def test_dj_against_richardson_differences_of_the_floquet_engine(model, speed):
    v0 = model.values()
    (d,) = instability_derivatives(model, v0, [speed])
    assert d.note == ""

    def j(v):
        return floquet(model.system(model.parameters.at(v, "speed_hz", speed)),
                       accuracy=1e-13).instability_factor

    assert d.value == pytest.approx(j(v0), abs=1e-9)
    for name in NAMES:
        i = model.parameters.index(name)
        ref = richardson(j, v0, i)
        scale = abs(ref) * abs(v0[i]) + 1e-9       # elasticity-sized: 1e-9 of j per unit
        assert abs(d.gradient[i] - ref) * abs(v0[i]) <= 1e-5 * scale, name


def test_where_multipliers_collide_the_derivative_of_j_is_not_defined():
    """Undamped and stable, every multiplier lies on |b| = 1: j stays 1 under a change
    of a rate (the moduli's derivatives agree: 0), but a damping moves the pairs apart
    at different rates, so j has no derivative there."""
    data = copy.deepcopy(BUNDLED)
    for m in data["mounts"]:
        m.pop("damping")
    data["analysis"] = {"kind": "sensitivity", "speeds_hz": [9.0]}
    m = model_for(parse_problem(data))
    v0 = m.values()
    (d,) = instability_derivatives(m, v0, [9.0])
    assert "collide" in d.note and "not defined" in d.note
    assert d.gradient[m.parameters.index("mounts[0].stiffness.z")] == pytest.approx(0,
                                                                                   abs=1e-12)
    assert np.isnan(d.gradient[m.parameters.index("mounts[0].damping.z")])


def test_mode_derivatives_against_richardson_differences_of_the_averaged_modes(model):
    v0 = model.values()
    found = mode_derivatives(model, v0, [str(i) for i in range(6)])

    def modes(v):
        M, K = mean_matrices(model, v)
        lam, _, E = modal_energy(K, M)
        k = np.argmax(E, axis=1)
        return np.r_[np.sqrt(lam) / (2 * np.pi), E[np.arange(6), k]]

    got = modes(v0)
    for name in NAMES:
        i = model.parameters.index(name)
        ref = richardson(modes, v0, i)
        for k, d in enumerate(found):
            row = k // 2 + (6 if k % 2 else 0)
            assert d.value == pytest.approx(got[row], rel=1e-12)
            assert d.gradient[i] == pytest.approx(ref[row], rel=1e-6, abs=1e-9 / abs(v0[i])), \
                (name, d.output, d.where)


def test_static_derivatives_against_richardson_differences_of_the_equilibrium(model):
    v0 = model.values()
    cases = [LoadCase("gravity"), LoadCase("drive", True, 150.0, (0.4, -0.3, 0.0))]
    found = static_derivatives(model, v0, cases)

    def deflections(v):
        M, _ = mean_matrices(model, v)
        K = np.array(model.functions["K_mounts"](v), dtype=float)
        Fs = np.array(model.functions["F_static"](v), dtype=float).ravel()
        mounts = model.parameters.describe(v).mount_list()
        return np.concatenate([static_equilibrium(c, K, Fs, M, mounts).deflection.ravel()
                               for c in cases])

    np.testing.assert_allclose([d.value for d in found], deflections(v0), rtol=1e-12,
                               atol=1e-16)
    for name in NAMES:
        i = model.parameters.index(name)
        ref = richardson(deflections, v0, i)
        got = np.array([d.gradient[i] for d in found])
        assert np.abs(got - ref).max() <= 1e-6 * np.abs(ref).max() + 1e-15, name


def test_force_derivatives_against_richardson_differences_of_the_response(model):
    v0 = model.values()
    found = force_derivatives(model, v0, [30.0], 32, 4)

    def rms(v):
        r = forced_response(model, model.parameters.at(v, "speed_hz", 30.0), "collocation",
                            12, 1e-8, intervals=32, degree=4)
        F, Mo = r.forces.rms_total()
        return np.array([np.sqrt((F ** 2).sum()), np.sqrt((Mo ** 2).sum())])

    np.testing.assert_allclose([d.value for d in found], rms(v0), rtol=1e-8)
    for name in NAMES[:3]:
        i = model.parameters.index(name)
        ref = richardson(rms, v0, i)
        for k, d in enumerate(found):
            # relatively, or as elasticities to 1e-7 (the response's own accuracy)
            err = abs(d.gradient[i] - ref[k])
            assert err <= 1e-5 * abs(ref[k]) or err * abs(v0[i]) / d.value <= 1e-7, \
                (name, d.output)


def test_the_kind_reports_rows_in_the_units_typed_and_writes_its_table(tmp_path):
    data = copy.deepcopy(BUNDLED)
    data["mounts"][0]["stiffness"]["z"] = "77 N/mm"
    data["analysis"]["speeds_hz"] = [8.5]
    data["analysis"]["response_speeds_hz"] = [30.0]
    data["analysis"]["parameters"] = ["mounts[0].stiffness.*", "engine.frame.mass"]
    r = enginemount.run(parse_problem(data))
    rows = r.summary()["sensitivities"]
    assert {x["output"] for x in rows} == {"instability_factor", "mode_frequency",
                                           "mode_energy_fraction", "static_deflection",
                                           "force_rms", "moment_rms"}
    z = [x for x in rows if x["parameter"] == "mounts[0].stiffness.z"
         and x["output"] == "instability_factor"][0]
    x = [x for x in rows if x["parameter"] == "mounts[0].stiffness.x"
         and x["output"] == "instability_factor"][0]
    assert z["parameter_unit"] == "N/mm" and z["parameter_value"] == pytest.approx(77.0)
    assert x["parameter_unit"] == "N/m" and x["parameter_value"] == pytest.approx(4.2e4)
    i = r.parameters.index("mounts[0].stiffness.z")
    d = r.derivatives[0]
    assert z["derivative"] == pytest.approx(1e3 * d.gradient[r.index[i]], rel=1e-12)
    assert z["elasticity"] == pytest.approx(7.7e4 * d.gradient[r.index[i]] / d.value,
                                            rel=1e-12)
    enginemount.write(r, tmp_path / "out")
    for name in ("sensitivity.csv", "tornado.png", "report.html"):
        assert (tmp_path / "out" / name).exists()
    assert "Largest elasticities" in (tmp_path / "out" / "report.html").read_text()


def test_a_pattern_that_matches_nothing_names_the_close_parameters():
    data = copy.deepcopy(BUNDLED)
    data["analysis"]["parameters"] = ["mounts[0].stifness.z"]
    problem = parse_problem(data)
    from enginemount.analyses.sensitivity import SensitivityKind

    with pytest.raises(enginemount.ProblemError,
                       match=r"^analysis\.parameters\[0\]: 'mounts\[0\]\.stifness\.z' matches "
                             r"no parameter \(speed_hz is the grid\); did you mean "
                             r"mounts\[0\]\.stiffness\.z"):
        SensitivityKind().check(problem, model_for(problem))
