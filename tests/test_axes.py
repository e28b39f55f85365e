"""The torque-roll axis as a line and the elastic centre (preparation/axes.py) against
closed forms: a rigid body built from its mass, centre of mass and a rotated inertia
tensor; mounts whose stiffnesses are proportional (the elastic centre is their
stiffness-weighted centroid); four inclined mounts in a square (the focal formula)."""

from pathlib import Path

import numpy as np
import pytest

from enginemount.models.averaged import mean_matrices
from enginemount.preparation.axes import elastic_centre, skew, torque_roll_line
from enginemount.preparation.model import model_for
from enginemount.problem import load_problem, parse_problem
from fixtures import inline4

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def rotation(a, b, c):
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    Rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    Ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    Rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def mounts_K(positions, stiffnesses):
    """K about the origin of point mounts, written out: a mount at p deflects by
    u + phi x p = B q, B = [I, -[p]x], and K = sum B^T K_m B."""
    K = np.zeros((6, 6))
    for p, k in zip(positions, stiffnesses, strict=True):
        B = np.hstack([np.eye(3), -skew(p)])
        K += B.T @ k @ B
    return K


def test_the_torque_roll_axis_of_a_rigid_body_built_from_its_parts():
    """M of a body of mass m with its centre at c and inertia J_G = R diag(j) R^T:
    the axis passes through c along J_G^-1 e1 = sum_i (v_i . e1) / j_i v_i."""
    m, c = 150.0, np.array([0.03, -0.02, 0.08])
    R, j = rotation(0.3, -0.2, 0.5), np.array([5.0, 9.0, 8.0])
    J_G = R @ np.diag(j) @ R.T
    S = skew(c)
    M = np.block([[m * np.eye(3), -m * S], [m * S, J_G + m * S.T @ S]])
    want = sum(R[0, i] / j[i] * R[:, i] for i in range(3))
    want /= np.linalg.norm(want)
    got = torque_roll_line(M)
    np.testing.assert_allclose(got.point_m, c, rtol=0, atol=1e-13)
    np.testing.assert_allclose(got.direction, want, rtol=0, atol=1e-13)
    assert got.angle_to_crank_deg == pytest.approx(np.degrees(np.arccos(want[0])), abs=1e-10)


def test_the_engines_axis_is_the_line_that_does_not_accelerate():
    """On inline4-study's engine: under a torque about e1 the free engine's accelerations
    M^-1 [0; e1] = [a_O; alpha] vanish on the axis (a_O + alpha x P = 0 at its point),
    and with massless pistons the point is the frame's and crank's centre of mass,
    14.5 kg at (0, 20, -90) mm beside 125 kg at the origin."""
    d = inline4()
    for cyl in d["engine"]["cylinders"]:
        cyl.update(piston_mass=1e-9, conrod_mass=0.0)
    model = model_for(parse_problem(d))
    M, _ = mean_matrices(model, model.values())
    axis = torque_roll_line(M)
    a = np.linalg.solve(M, [0, 0, 0, 1.0, 0, 0])
    assert np.linalg.norm(a[:3] + np.cross(a[3:], axis.point_m)) <= 1e-12 * np.linalg.norm(
        a[3:])
    want = 14.5 * np.array([0.0, 0.02, -0.09]) / (125.0 + 14.5 + 4e-9)
    np.testing.assert_allclose(axis.point_m, want, rtol=0, atol=1e-10)


def test_proportional_mounts_have_their_weighted_centroid_as_exact_elastic_centre():
    """Mounts k_i = w_i D: about r = sum w_i p_i / sum w_i the coupling
    sum [p_i - r]x w_i D vanishes, so r is exact (residual 0). Through the engine
    model's K_mounts too, and a force applied there moves the engine without turning it
    (K q = [F; r x F] solved directly)."""
    rng = np.random.default_rng(7)
    P = rng.uniform(-0.4, 0.4, (5, 3))
    w = rng.uniform(0.5, 2.0, 5)
    D = np.diag([1.0e5, 2.5e5, 4.0e5])
    centre = elastic_centre(mounts_K(P, [wi * D for wi in w]))
    want = (w[:, None] * P).sum(axis=0) / w.sum()
    np.testing.assert_allclose(centre.point_m, want, rtol=0, atol=1e-12)
    assert centre.residual_m <= 1e-12
    d = inline4()
    d["mounts"] = [{"position": p.tolist(), "stiffness": dict(zip("xyz", wi * np.diag(D),
                                                                  strict=True))}
                   for p, wi in zip(P[:4], w[:4], strict=True)]
    model = model_for(parse_problem(d))
    K = np.array(model.functions["K_mounts"](model.values()), dtype=float)
    got = elastic_centre(K)
    want = (w[:4, None] * P[:4]).sum(axis=0) / w[:4].sum()
    np.testing.assert_allclose(got.point_m, want, rtol=0, atol=1e-12)
    for F in np.eye(3):
        q = np.linalg.solve(K, np.r_[F, np.cross(got.point_m, F)])
        assert np.abs(q[3:]).max() <= 1e-12 * np.abs(q[:3]).max()


@pytest.mark.parametrize("alpha_deg, kp, ks", [(30.0, 4e5, 1e5), (50.0, 9e5, 2e5),
                                               (20.0, 1e6, 1e6)])
def test_four_inclined_mounts_in_a_square_focus_at_the_closed_form_height(alpha_deg, kp, ks):
    """Four mounts at radius d on the diagonals of a square, each with its compression
    axis (stiffness kp, shear ks) tilted by alpha towards the vertical axis. By the
    square's symmetry the elastic centre is exact, on the axis, at
    z = d s c (kp - ks) / (2 ks + s^2 (kp - ks)) (s, c of alpha), the moment balance of
    a lateral translation written out; kp = ks gives the mounts' own plane."""
    d = 0.3
    s, c = np.sin(np.radians(alpha_deg)), np.cos(np.radians(alpha_deg))
    P, Ks = [], []
    for phi in np.radians([45.0, 135.0, 225.0, 315.0]):
        n = np.array([-np.cos(phi) * s, -np.sin(phi) * s, c])
        P.append(d * np.array([np.cos(phi), np.sin(phi), 0.0]))
        Ks.append(ks * np.eye(3) + (kp - ks) * np.outer(n, n))
    got = elastic_centre(mounts_K(P, Ks))
    z = d * s * c * (kp - ks) / (2 * ks + s**2 * (kp - ks))
    np.testing.assert_allclose(got.point_m, [0.0, 0.0, z], rtol=0, atol=1e-12)
    assert got.residual_m <= 1e-12
    if kp > ks:                     # stiff in compression: towards the focal point d c/s
        assert 0 < z < d * c / s


def test_an_inexact_elastic_centre_reports_its_residual_and_the_modes_kind_lists_both():
    """inline4-study's mounts are neither proportional nor symmetric in height: the point
    is the least-squares one and the residual a length of the layout's size; kind: modes
    writes both, and the torque-roll axis as a line."""
    problem = load_problem(PROBLEMS / "inline4-study.yaml", "modes")
    from enginemount.analyses.runner import run_problem

    s = run_problem(problem).summary()
    line, centre = s["torque_roll_axis_line"], s["elastic_centre"]
    assert set(line) == {"point_m", "direction", "angle_to_crank_axis_deg"}
    assert 0 < line["angle_to_crank_axis_deg"] < 90
    assert np.linalg.norm(line["direction"]) == pytest.approx(1.0, rel=1e-12)
    np.testing.assert_allclose(line["direction"], s["torque_roll_axis"], atol=1e-12)
    assert 1e-3 < centre["residual_m"] < 0.5
