"""The virtual machine's mapped calls written out as one SX Function (small coefficient
Functions, before or without a compiled twin) against the plain mapped calls."""

import casadi as ca
import numpy as np

from enginemount import PeriodicSystem
from enginemount.periodic import sampling
from enginemount.periodic.sampling import CoefficientSampler


def _system():
    t, p = ca.SX.sym("t"), ca.SX.sym("p", 2)
    k = p[0] * ca.cos(p[1] * t) + ca.exp(0.1 * ca.sin(t)) / (2.0 + ca.cos(3 * t)) \
        + ca.sqrt(1.5 + ca.sin(t) ** 3)
    K = ca.vertcat(ca.horzcat(2.0 + k, -0.3 * k), ca.horzcat(-0.3 * k, 3.0 - 0.5 * k))
    return PeriodicSystem(M=np.eye(2), D=0.01 * np.eye(2) * (1.1 + ca.cos(t)), K=K,
                          period=2 * np.pi, time=t, parameters=p,
                          parameter_values=[0.4, 2.0])


def test_expanded_mapped_calls_match_the_plain_ones_bit_for_bit(monkeypatch):
    s = _system()
    P = np.array([[0.4, 2.0], [0.1, 1.0], [0.7, 3.5]])
    rng = np.random.default_rng(7)
    # long runs (one parameter vector per call) and short ones (one per sample), and
    # more than 1024 samples (two blocks, padded)
    which = np.concatenate([np.full(70, 1), rng.integers(0, 3, 1100), np.full(5, 2)])
    t = rng.uniform(-3.0, 9.0, which.size)
    expanded = CoefficientSampler(s.coefficients, native_rows=False, compile_after=10**12)
    C = expanded.constants_many(P)
    assert expanded._expands(16) and expanded.twin is None
    got = expanded.sample_rows(t, which, P, C)
    monkeypatch.setattr(sampling, "EXPAND_INSTRUCTIONS", 0)
    plain = CoefficientSampler(s.coefficients, native_rows=False, compile_after=10**12)
    assert not plain._expands(16)
    ref = plain.sample_rows(t, which, P, C)
    assert np.array_equal(got, ref)
    # and the rows are the coefficients of each parameter vector
    for g in range(3):
        c = s.with_parameters(P[g]).evaluate(t[which == g])
        assert np.allclose(got[which == g, 8:12], c.K.reshape(-1, 4), rtol=1e-15, atol=0)


def test_all_short_runs_are_each_systems_own_samples():
    """A batch of many systems with a few samples each (the Gauss batches of a family)
    is filled in place; each row is bit for bit the system's own evaluation."""
    s = _system()
    P = np.array([[0.4, 2.0], [0.1, 1.0], [0.7, 3.5], [0.2, 0.5]])
    sampler = CoefficientSampler(s.coefficients, native_rows=False, compile_after=10**12)
    C = sampler.constants_many(P)
    which = np.repeat(np.arange(4), 24)            # runs of 24: all below 64
    t = np.random.default_rng(2).uniform(0.0, 7.0, which.size)
    got = sampler.sample_rows(t, which, P, C)
    for g in range(4):
        own = CoefficientSampler(s.coefficients, native_rows=False, compile_after=10**12)
        ref = own.sample_flat(t[which == g], P[g], C[g])
        assert np.array_equal(got[which == g], ref)
