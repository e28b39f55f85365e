"""Mount elements: forces against a hand computation, one code path on numbers and on
CasADi symbols, the assembly, and the registry of mount types."""

import dataclasses

import casadi as ca
import numpy as np
import pytest

from enginemount.plant.engine import Damping3, Mount, Stiffness3, Vector3
from enginemount.plant.mounts import (
    CASADI,
    MOUNT_TYPES,
    NUMPY,
    LinearMount,
    MountElement,
    assemble,
    backend,
    mount_element,
    register_mount,
)
from enginemount.plant.parameters import ParameterVector, quantity
from enginemount.response.periodic import PeriodicResponse
from enginemount.response.transmitted import static_deflection, transmitted_forces

R = (0.3, -0.2, -0.5)
K3, C3 = (1.1e6, 2.3e6, 3.7e6), (410.0, 530.0, 670.0)
MOUNT = Mount(Vector3(*R), Stiffness3(*K3), Damping3(*C3))


def hand_T(r):
    """Displacement of the point r per unit q, written out: u + phi x r."""
    x, y, z = r
    return np.array([[1, 0, 0, 0, z, -y],
                     [0, 1, 0, -z, 0, x],
                     [0, 0, 1, y, -x, 0]], dtype=float)


def hand_force(r, k, c, q, qd):
    """k dx + c dv at the mount point, dx = u + phi x r, dv = u' + phi' x r."""
    dx = q[:3] + np.cross(q[3:], r)
    dv = qd[:3] + np.cross(qd[3:], r)
    return np.asarray(k) * dx + np.asarray(c) * dv


def test_displacement_map_is_u_plus_phi_cross_r():
    rng = np.random.default_rng(0)
    q = rng.normal(size=6)
    el = mount_element(MOUNT)
    np.testing.assert_array_equal(el.T(), hand_T(R))
    np.testing.assert_allclose(el.displacement(q), q[:3] + np.cross(q[3:], R), rtol=1e-15)


def test_force_with_rotation_equals_hand_computation_on_numbers_and_symbols():
    rng = np.random.default_rng(1)
    q = np.r_[1e-3 * rng.normal(size=3), 1e-3 * rng.normal(size=3)]   # with rotations
    qd = rng.normal(size=6) * 1e-2
    ref = hand_force(np.array(R), K3, C3, q, qd)
    el = mount_element(MOUNT)
    assert isinstance(el, LinearMount) and backend(el.leaves(), q) is NUMPY
    np.testing.assert_allclose(el.force(q, qd), ref, rtol=1e-13)
    # the same method on symbols: leaves and states are SX
    leaves = ca.SX.sym("p", 9)
    qs, vs = ca.SX.sym("q", 6), ca.SX.sym("v", 6)
    sym = LinearMount(Vector3(*ca.vertsplit(leaves[:3])), Vector3(*ca.vertsplit(leaves[3:6])),
                      Vector3(*ca.vertsplit(leaves[6:])))
    assert backend(sym.leaves()) is CASADI
    f = ca.Function("f", [leaves, qs, vs], [sym.force(qs, vs), sym.moment(sym.force(qs, vs))])
    fv, mv = (np.array(x).ravel() for x in f(np.r_[R, K3, C3], q, qd))
    np.testing.assert_allclose(fv, ref, rtol=1e-13)
    np.testing.assert_allclose(mv, np.cross(R, ref), rtol=1e-13)


def test_stiffness_and_damping_are_congruences_on_both_backends():
    Th = hand_T(R)
    el = mount_element(MOUNT)
    np.testing.assert_allclose(el.K(), Th.T @ np.diag(K3) @ Th, rtol=1e-15, atol=1e-9)
    np.testing.assert_allclose(el.C(), Th.T @ np.diag(C3) @ Th, rtol=1e-15, atol=1e-12)
    np.testing.assert_allclose(np.array(ca.DM(el.K(CASADI))), el.K(), rtol=1e-15, atol=1e-9)
    K, C = assemble((MOUNT, MOUNT))
    np.testing.assert_allclose(np.array(ca.DM(K)), 2 * el.K(), rtol=1e-15, atol=1e-9)
    np.testing.assert_allclose(np.array(ca.DM(C)), 2 * el.C(), rtol=1e-15, atol=1e-12)


def test_transmitted_forces_from_elements_equal_hand_computation():
    """A response with rotations: each mount force, the total and the moment about A."""
    m = 64
    t = np.arange(m) / m
    w = 2 * np.pi
    amp = np.array([1e-4, -2e-4, 3e-4, 2e-4, -1e-4, 3e-4])
    ph = np.linspace(0, 2, 6)
    q = amp[:, None] * np.cos(w * t[None, :] + ph[:, None])
    qd = -w * amp[:, None] * np.sin(w * t[None, :] + ph[:, None])
    resp = PeriodicResponse(t, q, qd, "test", 0.0, 1.0, {}, np.zeros(12), True, 1.0, ())
    other = Mount(Vector3(-0.4, 0.6, -0.1), Stiffness3(2e6, 1e6, 5e5), Damping3(0, 10.0, 0))
    mounts = (MOUNT, other)
    fr = transmitted_forces(mounts, resp, orders=3)
    total, moment = np.zeros((3, m)), np.zeros((3, m))
    for i, mt in enumerate(mounts):
        r = np.array(mt.position.as_list())
        ref = np.array([hand_force(r, mt.stiffness.as_list(), mt.damping.as_list(),
                                   q[:, j], qd[:, j]) for j in range(m)]).T
        np.testing.assert_allclose(fr.mount_force[i], ref, rtol=1e-12,
                                   atol=1e-12 * np.abs(ref).max())
        total += ref
        moment += np.cross(r[:, None], ref, axis=0)
    np.testing.assert_allclose(fr.total_force, total, atol=1e-12 * np.abs(total).max())
    np.testing.assert_allclose(fr.total_moment, moment, atol=1e-12 * np.abs(moment).max())
    # three mounts not on a line: K is regular
    third = Mount(Vector3(0.5, 0.5, -0.3), Stiffness3(1e6, 1e6, 1e6), Damping3(0, 0, 0))
    mounts = (*mounts, third)
    Kg = sum(mount_element(mt).K() for mt in mounts)
    Fs = np.array([0, 0, -1e4, 50.0, 0, 0])
    q_s, dfl = static_deflection(Kg, Fs, mounts)
    np.testing.assert_allclose(Kg @ q_s, Fs, atol=1e-9)
    np.testing.assert_allclose(dfl[1], hand_T(other.position.as_list()) @ q_s, rtol=1e-14)


def test_registry_and_a_new_mount_type():
    assert MOUNT_TYPES["linear"] is LinearMount
    assert mount_element(MOUNT) == LinearMount(MOUNT.position, MOUNT.stiffness, MOUNT.damping)
    with pytest.raises(TypeError, match="no mount type for Vector3"):
        mount_element(Vector3(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="must be new"):
        register_mount(LinearMount)

    @dataclasses.dataclass(frozen=True)
    class IsotropicMount(MountElement):
        """One spring rate on all three axes, no damping (its own description)."""

        kind = "isotropic-test"
        position: Vector3
        rate: object = quantity("N/m")

        def leaves(self):
            return [*self.position.as_list(), self.rate]

        def K(self, ops=None):
            ops = ops or self.ops()
            return ops.congruence(self.T(ops), ops.vector([self.rate] * 3))

        def C(self, ops=None):
            ops = ops or self.ops()
            return ops.congruence(self.T(ops), ops.vector([0.0] * 3))

        def force(self, q, qdot, ops=None):
            ops = ops or self.ops(q, qdot)
            return ops.scaled(ops.vector([self.rate] * 3), self.T(ops), q)

    register_mount(IsotropicMount)
    try:
        iso = IsotropicMount(Vector3(*R), 1e6)
        lin = Mount(Vector3(*R), Stiffness3(1e6, 1e6, 1e6), Damping3(0.0, 0.0, 0.0))
        K, _ = assemble((iso,))
        K2, _ = assemble((lin,))
        np.testing.assert_array_equal(np.array(ca.DM(K)), np.array(ca.DM(K2)))
        q = np.array([1e-3, 0, 0, 0, 2e-3, 0])
        np.testing.assert_array_equal(mount_element(iso).force(q, 0 * q),
                                      mount_element(lin).force(q, 0 * q))
        # its fields are named model parameters, and it assembles on symbols
        pv = ParameterVector((iso,))
        assert pv.names == ["[0].position.x", "[0].position.y", "[0].position.z", "[0].rate"]
        Ks, _ = assemble(pv.symbolic)
        Kf = ca.Function("K", [pv.symbols], [Ks])
        np.testing.assert_array_equal(np.array(Kf(pv.values)), np.array(ca.DM(K)))
    finally:
        MOUNT_TYPES.pop("isotropic-test")
