"""The step ladder's changes between levels, batched over points (LevelChanges), against
the pair-at-a-time computation."""

import numpy as np

from enginemount.monodromy.integrators.base import Level
from enginemount.monodromy.ladder import LevelChanges, _difference, _matrix_difference


def _level(b, X, steps=3):
    return Level(steps, X, np.asarray(b, dtype=complex))


def test_batched_changes_are_the_pairwise_ones():
    rng = np.random.default_rng(11)
    prev, new = [], []
    for _ in range(20):
        b = rng.normal(size=4) + 1j * rng.normal(size=4)
        X = rng.normal(size=(4, 4))
        prev.append(_level(b, X))
        new.append(_level(b + 1e-6 * rng.normal(size=4), X + 1e-7 * rng.normal(size=(4, 4)),
                          5))
    # a pair whose entries share one nearest neighbour: the assignment decides
    prev.append(_level([1.0, 1.1, -1.0, 2.0], np.eye(4)))
    new.append(_level([1.05, 1.5, -1.0, 2.0], 2 * np.eye(4), 5))
    changes = LevelChanges()
    changes.record(prev, new)
    for a, b in zip(prev, new, strict=True):
        d, dX = changes.between(a, b)
        assert d == _difference(a, b) and dX == _matrix_difference(a, b)
    # 1.0 and 1.1 both nearest to 1.05: the least total distance pairs 1.1 with 1.5
    changes.record(prev[-1:], new[-1:])
    assert abs(changes.between(prev[-1], new[-1])[0] - 0.4) < 1e-12


def test_unrecorded_and_mixed_sizes_are_computed_when_asked():
    a, b = _level([1.0, 2.0], np.eye(2)), _level([1.0 + 1e-9, 2.0], np.eye(2), 5)
    c = _level([1.0, 2.0, 3.0], np.eye(3))
    changes = LevelChanges()
    changes.record([a, c], [b, c])                      # two sizes: nothing recorded
    assert changes.between(a, b) == (_difference(a, b), _matrix_difference(a, b))
    assert changes.between(b, a) == (_difference(b, a), _matrix_difference(b, a))


def test_the_first_guess_skips_eigenvalues_only_where_a_bound_settles_it():
    """initial_steps_many against the guess from every system's exact spectral radii:
    the same counts, for Gauss-Legendre, RK4 and Hill, second-order (small and large DOF
    groups, fast and slow against the period) and first-order systems."""
    import casadi as ca

    from enginemount import PeriodicSystem
    from enginemount.examples import spring_chain_example
    from enginemount.monodromy.integrators import integrator_for
    from enginemount.monodromy.ladder import initial_steps_many, spectral_radii

    t = ca.SX.sym("t")
    K0 = ca.DM([[2.0, -0.3], [-0.3, 3.0]])
    two = [PeriodicSystem(M=np.eye(2), D=0.01 * np.eye(2), K=K0 * w * w + 0.3 * ca.cos(t) * K0,
                          period=2 * np.pi, time=t) for w in (0.05, 0.5, 2.0, 20.0)]
    first = [PeriodicSystem.first_order(A=ca.vertcat(ca.horzcat(0, 1), ca.horzcat(
        -w * w * (1 + 0.2 * ca.cos(t)), -0.01)), period=2 * np.pi, time=t)
        for w in (0.1, 3.0)]
    chains = [spring_chain_example(30, 0.3, omega=om).system for om in (0.3, 2.6)]
    for group in (two, first, chains):
        T = np.array([s.period for s in group])
        for method in ("gauss16", "rk4", "hill"):
            integrator = integrator_for(method)
            rho = spectral_radii(group, integrator.spectral_samples(32)) * T
            for accuracy in (1e-4, 1e-8, 1e-12):
                ref = [integrator.initial_steps(x, accuracy) for x in rho]
                got = initial_steps_many(group, accuracy, method=method)
                assert got.tolist() == ref, (method, accuracy)
