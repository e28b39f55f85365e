"""The batched Gauss-Legendre path: the compiled kernel against the numpy step, batch
independence (bit for bit), the fallback without a compiler, and the trace quadrature."""

import casadi as ca
import numpy as np
import pytest

from enginemount import PeriodicSystem, floquet
from enginemount.errors import ModelError
from enginemount.models import ConsistentFormulation, PaperFormulation, build_model
from enginemount.monodromy.driver import floquet_many
from enginemount.monodromy.integrators.gauss import (
    GaussLegendre,
    monodromy_gauss,
    monodromy_gauss_many,
)
from enginemount.monodromy.result import sort_multipliers
from enginemount.monodromy.spectra import (
    block_spectra,
    match_multipliers,
    periodic_trace_integral,
)
from enginemount.native.floquet_kernels import segments_kernel
from enginemount.periodic.structure import dof_groups
from enginemount.periodic.system import sample_many
from enginemount.plant.engine import table1_plant

needs_kernel = pytest.mark.skipif(segments_kernel() is None, reason="no C compiler")


def _systems(formulation=None, pairs=((0.05, 8500.0), (0.7, 6800.0), (5.5, 5666.667),
                                       (9.0, 8500.0), (2.0, 5666.667))):
    model = build_model(table1_plant(8500.0), formulation or PaperFormulation())
    return [model.system(model.values({"speed_hz": f, "engine.crankshaft.inertia.zz": z}))
            for f, z in pairs]


@needs_kernel
@pytest.mark.parametrize("formulation", [PaperFormulation(), ConsistentFormulation()])
def test_compiled_step_matches_numpy_step(formulation):
    for system in _systems(formulation, ((0.4, 8500.0), (5.5, 5666.667))):
        for steps in (3, 40):
            X_c = monodromy_gauss(system, steps, trace=False)[0]
            X_n = monodromy_gauss(system, steps, trace=False, native=False)[0]
            # the same step in another summation order: round-off of the 48 x 48 solve,
            # amplified by the product over the steps
            np.testing.assert_allclose(X_c, X_n, rtol=0, atol=1e-11 * np.abs(X_n).max())


@needs_kernel
def test_batched_results_do_not_depend_on_the_batch():
    systems = _systems()
    alone = [floquet(s, accuracy=1e-8) for s in systems]
    together = floquet_many(systems, accuracy=1e-8)
    reordered = floquet_many(systems[::-1], accuracy=1e-8)[::-1]
    for a, b, c in zip(alone, together, reordered, strict=True):
        for r in (b, c):
            assert np.array_equal(a.multipliers, r.multipliers)
            assert np.array_equal(a.monodromy, r.monodromy)
            assert (a.steps, a.error_estimate, a.trace_integral) == \
                (r.steps, r.error_estimate, r.trace_integral)


@needs_kernel
def test_levels_split_across_batches_are_the_same():
    """A level longer than the batch is cut into pieces; the kernel carries the
    product, so the result is the same to the bit."""
    system = _systems(pairs=((0.05, 8500.0),))[0]
    whole = monodromy_gauss_many([system, system], [301, 17])
    pieces = monodromy_gauss_many([system, system], [301, 17], batch_steps=64)
    for a, b in zip(whole, pieces, strict=True):
        assert np.array_equal(a, b)


def test_fallback_without_compiler_agrees():
    systems = _systems(pairs=((0.7, 6800.0), (5.5, 5666.667)))
    native = floquet_many(systems, accuracy=1e-9)
    fallback = floquet_many(systems, accuracy=1e-9, method=GaussLegendre(16, native=False))
    for a, b in zip(native, fallback, strict=True):
        err = np.abs(match_multipliers(a.multipliers, b.multipliers) - a.multipliers).max()
        assert err <= a.error_estimate + b.error_estimate
        assert a.stability == b.stability
        assert abs(a.trace_integral - b.trace_integral) < 1e-13


def test_a_bad_point_in_a_batch_names_its_own_problem():
    t = ca.SX.sym("t")
    good = PeriodicSystem(M=1.0, D=0.0, K=1.0, period=1.0)
    # a model's system is not checked when built (a user's would be refused then)
    fun = ca.Function("coefficients", [t, ca.SX.sym("p", 0)],
                      [ca.cos(t), ca.SX(0), ca.SX(1), ca.SX(0)])
    bad = PeriodicSystem.from_function(fun, 2 * np.pi, [])
    with pytest.raises(ModelError, match="singular"):
        floquet_many([good, bad, good])


def test_periodic_trace_integral_closed_form():
    """int_0^1 d / (1 + a cos 2 pi t) dt = d / sqrt(1 - a^2): a strongly modulated mass
    (a = 0.9) needs a few doublings of the trapezoidal rule."""
    t = ca.SX.sym("t")
    a, d = 0.9, 0.3
    s = PeriodicSystem(M=1 + a * ca.cos(2 * np.pi * t), D=d, K=1.0, period=1.0, time=t)
    assert periodic_trace_integral(s) == pytest.approx(-d / np.sqrt(1 - a * a),
                                                       rel=0, abs=1e-13)
    r = floquet(s, accuracy=1e-9)
    # Liouville: det X(T) = exp(-d / sqrt(1 - a^2))
    assert r.liouville_residual < 1e-9


def test_uncoupled_dof_groups_of_the_engine():
    """The Table 1 engine's equations split into {q1, q5, q6}, {q2, q4}, {q3}; entries of
    round-off size (1e-18 relative, from cancelling terms) do not couple, 1e-12 does."""
    for formulation in (PaperFormulation(), ConsistentFormulation()):
        system = _systems(formulation, ((3.0, 8500.0),))[0]
        rows, _ = sample_many([system], [np.linspace(0.0, system.period, 40)])
        assert dof_groups(rows, 6) == ((0, 4, 5), (1, 3), (2,))
        for size, expected in ((1e-18, 3), (1e-12, 2)):
            r = rows.copy()
            r[:, 2 * 6 + 4] = size * np.abs(r[:, :36]).max()      # M[2, 4]
            assert len(dof_groups(r, 6)) == expected


@needs_kernel
def test_split_and_coupled_steps_agree():
    for system in _systems(pairs=((0.3, 8500.0), (5.5, 5666.667))):
        split = monodromy_gauss_many([system], [40])[0]
        whole = monodromy_gauss_many([system], [40], split_dofs=False)[0]
        np.testing.assert_allclose(split, whole, rtol=0, atol=1e-11 * np.abs(whole).max())
        # the blocks are exactly uncoupled in the split product
        assert split[np.ix_([2, 8], [0, 1, 3, 4, 5, 6, 7, 9, 10, 11])].max() == 0.0


def test_fully_coupled_system_is_one_group():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(4, 4))
    M, K = a @ a.T + 4 * np.eye(4), np.eye(4) + 0.1
    rows = np.concatenate([M.ravel(), np.zeros(16), K.ravel(), np.zeros(4)])[None]
    assert dof_groups(rows, 4) == ((0, 1, 2, 3),)


def test_block_spectra_equal_full_spectra():
    """Eigenvalues and conditioning block by block (exactly block-diagonal monodromy of
    split DOF groups) against the whole matrix."""
    system = _systems(pairs=((5.5, 5666.667),))[0]
    X = monodromy_gauss_many([system], [30])[0]
    w, cond = block_spectra(X[None], [30])
    full = np.linalg.eigvals(X)
    np.testing.assert_allclose(sort_multipliers(w[0]), sort_multipliers(full), rtol=0,
                               atol=1e-12)
    dense = X + 1e-30 * np.ones_like(X)          # not block-diagonal: one block
    w2, cond2 = block_spectra(dense[None], [30])
    np.testing.assert_allclose(sort_multipliers(w2[0]), sort_multipliers(full), atol=1e-12)
    assert 0 < cond[0] <= 10 * cond2[0] and cond2[0] <= 10 * cond[0]
