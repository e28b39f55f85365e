"""The in-place row sampler (enginemount.native.rows) against CasADi's mapped calls."""

import os
import shutil

import casadi as ca
import numpy as np
import pytest

from enginemount import PeriodicSystem
from enginemount.models import ConsistentFormulation, PaperFormulation, build_model
from enginemount.native import build
from enginemount.periodic.sampling import CoefficientSampler
from enginemount.periodic.system import sample_many
from enginemount.plant.engine import table1_plant

pytestmark = pytest.mark.skipif(shutil.which(os.environ.get("CC", "gcc")) is None
                                or os.environ.get("ENGINEMOUNT_COMPILE") == "0",
                                reason="no C compiler, or compiling switched off")


def _systems(formulation):
    model = build_model(table1_plant(8500.0), formulation)
    return [model.system(model.values({"speed_hz": f, "engine.crankshaft.inertia.zz": z}))
            for f, z in ((0.7, 8500.0), (5.36, 6800.0), (9.1, 5666.667))]


@pytest.mark.parametrize("formulation", [PaperFormulation(), ConsistentFormulation()],
                         ids=["paper", "consistent"])
def test_rows_match_mapped_calls_bit_for_bit(formulation):
    systems = _systems(formulation)
    fresh = CoefficientSampler(systems[0].coefficients, compile_after=0)
    assert fresh.rows is not None
    P = np.stack([s.parameter_values for s in systems])
    C = fresh.constants_many(P)
    rng = np.random.default_rng(3)
    # interleaved systems, runs long (>= 64, one parameter vector per mapped call) and
    # short (a parameter vector per sample), as the Gauss batches have them
    which = np.concatenate([np.full(70, 1), rng.integers(0, 3, 40), np.full(5, 2),
                            np.full(130, 0)])
    t = rng.uniform(0.0, 2.0, which.size)
    native = fresh.sample_rows(t, which, P, C)
    mapped = CoefficientSampler(systems[0].coefficients, native_rows=False).sample_rows(
        t, which, P, C)                          # CasADi's mapped calls
    assert np.array_equal(native, mapped)
    # and the rows are the coefficients: each sample against its system's own evaluate
    for g, s in enumerate(systems):
        c = s.evaluate(t[which == g])
        width = 3 * s.n * s.n + s.n
        ref = np.concatenate([c.M.reshape(-1, s.n * s.n), c.D.reshape(-1, s.n * s.n),
                              c.K.reshape(-1, s.n * s.n), c.F.reshape(-1, s.n)], axis=1)
        assert ref.shape[1] == width
        assert np.array_equal(native[which == g], ref)


def test_sample_many_uses_the_same_rows_either_way():
    systems = _systems(PaperFormulation())
    times = [np.linspace(0, s.period, k, endpoint=False) for s, k in zip(systems, (3, 200, 17),
                                                                         strict=True)]
    fast, which = sample_many(systems, times)
    mapped = CoefficientSampler(systems[0].coefficients, native_rows=False)
    P = np.stack([s.parameter_values for s in systems])
    slow = mapped.sample_rows(np.concatenate(times), which, P, mapped.constants_many(P))
    assert np.array_equal(fast, slow)


def test_row_sampler_rejects_inconsistent_buffers():
    s = _systems(PaperFormulation())[0]
    sampler = CoefficientSampler(s.coefficients, compile_after=0)
    P = s.parameter_values[None]
    C = sampler.constants_many(P)
    with pytest.raises(ValueError, match="beyond P or C"):
        sampler.rows(np.zeros(2), np.array([0, 1]), P, C, np.empty((2, C.shape[1])))
    with pytest.raises(ValueError, match="inconsistent buffer shapes"):
        sampler.rows(np.zeros(2), np.zeros(2, dtype=int), P, C, np.empty((3, C.shape[1])))


def test_one_system_through_the_staging_buffers_and_beyond():
    """sample_flat (PeriodicSystem.evaluate): calls up to RowSampler.STAGE samples are
    staged in fixed buffers, longer ones written in place; both as the mapped call."""
    s = _systems(ConsistentFormulation())[1]
    sampler = CoefficientSampler(s.coefficients, compile_after=0)
    vm = CoefficientSampler(s.coefficients, native_rows=False)
    p = s.parameter_values
    c = sampler.constants(p)
    stage = sampler.rows.STAGE
    for m in (1, stage, stage + 1, 300):
        t = np.linspace(0.0, s.period, m, endpoint=False) + 0.01
        native = sampler.sample_flat(t, p, c)
        mapped = vm.sample_flat(t, p, c)
        assert np.array_equal(native, mapped), m


def test_a_new_twin_is_compiled_only_after_enough_samples(tmp_path, monkeypatch):
    """With an empty compile cache, the sampler evaluates in the VM until it has done
    ``compile_after`` samples, then compiles; the values are the same bit for bit."""
    monkeypatch.setenv("ENGINEMOUNT_CACHE", str(tmp_path))
    monkeypatch.setattr(build, "SETTINGS", build.BuildSettings.from_environment())
    # a Function of this test's own (its twin is loaded nowhere yet), big enough to compile
    t_ = ca.SX.sym("t")
    k = 3.0 + sum(ca.cos(j * t_ + 0.1 * j) / j**2 for j in range(1, 60))
    s = PeriodicSystem(M=np.eye(2), D=0.01 * np.eye(2),
                       K=ca.vertcat(ca.horzcat(k, -1), ca.horzcat(-1, 2 * k)),
                       period=2 * np.pi, time=t_)
    sampler = CoefficientSampler(s.coefficients, compile_after=1000)
    p, c = s.parameter_values, sampler.constants(s.parameter_values)
    t = np.linspace(0.0, s.period, 600, endpoint=False)
    before = sampler.sample_flat(t, p, c)
    assert sampler.twin is None and not list(tmp_path.glob("*.so"))
    again = sampler.sample_flat(t, p, c)            # 1200 samples now: past the threshold
    assert sampler.twin is not None and list(tmp_path.glob("packed_*.so"))
    after = sampler.sample_flat(t, p, c)
    assert np.array_equal(before, again) and np.array_equal(before, after)
    # a new sampler of the same Function finds the twin in the cache at once
    assert CoefficientSampler(s.coefficients, compile_after=10**9).twin is not None
