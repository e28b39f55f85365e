"""The mode-window constraint where a weakly coupled mode crosses the identified one
(:mod:`enginemount.design.modal`, merged fractions): no notch, the fraction of the pair's
span, exact derivatives there, conservative, and unchanged where modes are apart."""

from functools import cache

import numpy as np
import pytest

from enginemount.design.modal import (
    CLUSTER_WIDTH,
    blended_modes,
    blended_modes_jacobian,
    identified_modes,
    merged_fractions,
    modal_energy,
)

# an engine-like 6-DOF pencil: bounce (u3) coupled to pitch (an avoided crossing far
# away), the lateral stiffness swept through the bounce frequency, and a lateral-bounce
# coupling of `c` N/m (a nearly left-right symmetric engine: c tiny)
M = np.diag([140.0, 140, 140, 6, 10, 9])
M[0, 4] = M[4, 0] = 3.0
BASE = np.diag([1.0e5, 2.0e5, 4.0e5, 3.0e4, 2.0e4, 6.0e4])
BASE[2, 4] = BASE[4, 2] = 8e3
BOUNCE = 2


def K_of(t, c=1.0):
    K = BASE.copy()
    K[1, 1] = 4.0e5 * (0.9 + 0.2 * t)
    K[1, 2] = K[2, 1] = c
    return K


@cache
def _crossing(c=1.0):
    """The sweep parameter where the lateral and bounce frequencies are closest."""
    ts = np.linspace(0.55, 0.65, 4001)
    gaps = [np.diff(modal_energy(K_of(t, c), M)[0]).min() for t in ts]
    return float(ts[int(np.argmin(gaps))])


def test_individual_fraction_has_a_notch_and_the_merged_one_does_not():
    ts = np.linspace(0.0, 1.0, 2001)
    old = [blended_modes(K_of(t), M, [BOUNCE], width=1e-300)[1][0] for t in ts]
    new = [blended_modes(K_of(t), M, [BOUNCE])[1][0] for t in ts]
    # uncoupled (c = 0): the bounce mode keeps its shape through the crossing, and its
    # fraction is the reference, computed without any merging
    ref = [identified_modes(K_of(t, 0.0), M, [BOUNCE], width=1e-300)[1][0] for t in ts]
    assert min(old) < 0.7 < 0.94 < max(old)                  # the notch of the eigenvector
    np.testing.assert_allclose(new, ref, atol=1e-6)


def test_at_the_crossing_the_merged_fraction_is_that_of_the_pair_s_span():
    t = _crossing()
    lam, Phi, E = modal_energy(K_of(t), M)
    i, j = np.argsort(np.abs(lam - lam[np.argmax(E[:, BOUNCE])]))[:2]
    # the span's fraction from its M-orthogonal projector, independent of the basis
    P = Phi[:, [i, j]] @ Phi[:, [i, j]].T @ M
    assert 0.3 < E[i, BOUNCE] < 0.7 and 0.3 < E[j, BOUNCE] < 0.7   # half and half
    merged = merged_fractions(lam, E)
    np.testing.assert_allclose(merged[[i, j], BOUNCE], P[BOUNCE, BOUNCE], rtol=1e-5)
    np.testing.assert_allclose(blended_modes(K_of(t), M, [BOUNCE])[1], P[BOUNCE, BOUNCE],
                               rtol=1e-5)


@pytest.mark.parametrize("offset", [0.0, 1e-5, 1e-3, 0.04])
def test_merged_jacobian_against_finite_differences_through_the_crossing(offset):
    K = K_of(_crossing() + offset)
    dofs = [1, BOUNCE]
    JLK, JLM, JEK, JEM = blended_modes_jacobian(K, M, dofs)
    for a, b in ((1, 1), (1, 2), (2, 2), (0, 4), (2, 4)):
        D = np.zeros((6, 6))
        D[a, b] = D[b, a] = 1.0
        for mat, JL, JE, h in (("K", JLK, JEK, 1e-3), ("M", JLM, JEM, 1e-8)):
            def at(s, mat=mat, D=D):
                return (blended_modes(K + s * D, M, dofs) if mat == "K"
                        else blended_modes(K, M + s * D, dofs))

            (lp, ep), (lm, em), (lp2, ep2), (lm2, em2) = at(h), at(-h), at(2 * h), at(-2 * h)
            fd_l = (8 * (lp - lm) - (lp2 - lm2)) / (12 * h)      # Richardson, O(h^4)
            fd_e = (8 * (ep - em) - (ep2 - em2)) / (12 * h)
            vec = D.ravel(order="F")
            assert np.abs(JL @ vec - fd_l).max() <= 1e-4 * np.abs(JL).max()
            assert np.abs(JE @ vec - fd_e).max() <= 1e-3 * np.abs(JE).max()


def test_modes_apart_are_exactly_the_former_blend():
    rng = np.random.default_rng(7)
    for _ in range(20):
        A, B = rng.normal(size=(6, 6)), rng.normal(size=(6, 6))
        K, M_ = A @ A.T + 6 * np.eye(6), B @ B.T + 6 * np.eye(6)
        lam, _, E = modal_energy(K, M_)
        f = np.sqrt(lam)
        if np.min(np.diff(f) / f[1:]) < 2 * CLUSTER_WIDTH:
            continue
        assert merged_fractions(lam, E) is E
        for fun in (blended_modes, identified_modes):
            a, b = fun(K, M_, range(6)), fun(K, M_, range(6), width=1e-300)
            assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
        for x, y in zip(blended_modes_jacobian(K, M_, [2, 4]),
                        blended_modes_jacobian(K, M_, [2, 4], width=1e-300), strict=True):
            assert np.array_equal(x, y)


def test_blend_never_exceeds_the_verified_fraction_near_crossings():
    """e* <= the fraction the verification checks (identified_modes), on sweeps through
    crossings of every coupling strength."""
    for c in (0.0, 1.0, 1e2, 1e4):
        for t in np.linspace(0.5, 0.7, 201):
            _, e_nlp = blended_modes(K_of(t, c), M, range(6))
            _, e_ver = identified_modes(K_of(t, c), M, range(6))
            assert np.all(e_nlp <= e_ver + 1e-12)


def test_verification_accepts_a_fraction_met_to_ipopt_s_tolerance_and_no_worse():
    """The fraction check allows 1e-6 (the NLP's 24-sample mean M and K against the
    verification's 256, and Ipopt's own tolerance), not more."""
    from dataclasses import replace

    from enginemount.analyses.base import model_for
    from enginemount.design.problem import DesignProblem, ModeWindow
    from enginemount.design.verify import mean_mass_stiffness, mode_window_check
    from test_modes_static import symmetric_engine

    model = model_for(symmetric_engine())
    values = model.values()
    speed = float(values[model.parameters.index("speed_hz")])
    Mb, Kb = mean_mass_stiffness(model, values, speed)
    _, e = identified_modes(Kb, Mb, [4])                        # pitch: coupled to fore-aft
    base = DesignProblem((), (speed,), mode_windows=(ModeWindow("pitch"),))
    for excess, ok in ((5e-7, True), (2e-6, False)):
        p = replace(base, mode_windows=(ModeWindow("pitch", min_fraction=e[0] + excess),))
        rows, all_ok = mode_window_check(model, values, p)
        assert bool(all_ok) is ok and rows[0].energy_fraction == pytest.approx(e[0], abs=1e-12)
