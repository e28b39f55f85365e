"""The NLP's frequency windows (:mod:`enginemount.design.windows`): exact Jacobians, and
conservative against the verification's dominant mode
(:func:`enginemount.design.modal.identified_modes`), where the energy-weighted blend of
:mod:`enginemount.design.modal` is not."""

import json

import numpy as np
import pytest
import yaml

from enginemount.cli import main
from enginemount.design.modal import blended_modes, identified_modes
from enginemount.design.windows import (
    CANDIDATE_MARGIN,
    candidate_weights,
    candidate_weights_jacobian,
)

BOUNCE, PITCH = 2, 4


def shared(t=0.0):
    """Diagonal M, K with bounce and pitch coupled by ``t`` times their mass-normalised
    stiffness gap: at t = 8.3 the eigenvectors of that pair are rotated by 43.3 degrees
    and hold 0.53 and 0.47 of the bounce energy (cos^2 and sin^2)."""
    m = np.array([80.0, 80.0, 80.0, 3.0, 5.0, 4.0])
    K = np.diag([4e5, 5e5, 1e6, 9e4, 6.4e4, 1.4e5])
    gap = 6.4e4 / 5 - 1e6 / 80                       # 300 rad^2/s^2
    K[BOUNCE, PITCH] = K[PITCH, BOUNCE] = t * gap * np.sqrt(m[BOUNCE] * m[PITCH])
    return K, np.diag(m)


def window_rows(K, M, dof, lo_hz, hi_hz):
    """The window's rows as ``<= 0`` inequalities."""
    lam, H = candidate_weights(K, M, [dof])
    lo, hi = (2 * np.pi * lo_hz) ** 2, (2 * np.pi * hi_hz) ** 2
    row = H[0] * lam + (1 - H[0]) * 0.5 * (lo + hi)     # as design/terms.py builds it
    return np.r_[row - hi, lo - row] / hi


def random_pair(rng):
    n = 6
    A = rng.normal(size=(n, n))
    M = A @ A.T + n * np.eye(n)
    B = rng.normal(size=(n, n))
    K = 1e3 * (B @ B.T + 0.1 * np.eye(n))
    return K, M


def test_decoupled_modes_give_the_window_itself():
    K, M = shared()
    lam, H = candidate_weights(K, M, range(6))
    dom_lam, _ = identified_modes(K, M, range(6))
    for r in range(6):
        i = int(np.flatnonzero(H[r] == 1.0)[0])
        assert lam[i] == dom_lam[r]
        assert np.count_nonzero(H[r]) == 1


def test_rows_that_hold_imply_the_dominant_mode_is_in_the_window():
    """Random symmetric pairs and windows around their modes: wherever every row holds,
    the verification's mode lies in the window; and the blend, where it says "inside"
    while the dominant mode is outside, is caught by the rows."""
    rng = np.random.default_rng(11)
    held = blend_wrong = 0
    for _ in range(400):
        K, M = random_pair(rng)
        dof = int(rng.integers(6))
        f_dom = np.sqrt(identified_modes(K, M, [dof])[0][0]) / (2 * np.pi)
        f_all = np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real) / (2 * np.pi)
        lo, hi = np.sort(rng.choice(f_all, 2, replace=False) * rng.uniform(0.9, 1.1, 2))
        inside = lo <= f_dom <= hi
        if np.all(window_rows(K, M, dof, lo, hi) <= 0):
            held += 1
            assert inside
        f_blend = np.sqrt(blended_modes(K, M, [dof])[0][0]) / (2 * np.pi)
        if lo <= f_blend <= hi and not inside:
            blend_wrong += 1
            assert np.any(window_rows(K, M, dof, lo, hi) > 0)
    assert held > 40 and blend_wrong > 0      # both kinds of case were met


def test_a_shared_dof_holds_both_modes_to_the_window():
    """Bounce split 0.53 / 0.47 between two modes: a window around the blend's frequency
    that excludes the dominant mode passes the blend and fails the rows."""
    K, M = shared(8.3)
    lam_d, e_d = identified_modes(K, M, [BOUNCE])
    assert 0.5 < e_d[0] < 0.5 + CANDIDATE_MARGIN / 2
    f_dom = np.sqrt(lam_d[0]) / (2 * np.pi)
    f_blend = np.sqrt(blended_modes(K, M, [BOUNCE])[0][0]) / (2 * np.pi)
    assert abs(f_blend - f_dom) > 0.01 * f_dom
    lo, hi = sorted([0.5 * (f_blend + f_dom), f_blend + 2 * (f_blend - f_dom)])
    assert lo <= f_blend <= hi and not lo <= f_dom <= hi
    assert np.max(window_rows(K, M, BOUNCE, lo, hi)) > 0
    _, H = candidate_weights(K, M, [BOUNCE])
    assert np.count_nonzero(H[0] == 1.0) == 1 and np.count_nonzero(H[0]) == 2


@pytest.mark.parametrize("case", ["shared", "random"])
def test_candidate_weights_jacobian_against_central_differences(case):
    rng = np.random.default_rng(3)
    if case == "shared":
        K, M = shared(8.3)
    else:
        K, M = random_pair(rng)
    dofs = [BOUNCE, PITCH, 0]
    JLK, JLM, JHK, JHM = candidate_weights_jacobian(K, M, dofs)
    _, H0 = candidate_weights(K, M, dofs)
    assert np.any((H0 > 0) & (H0 < 1)) or case == "random"
    for mat, JL, JH in (("K", JLK, JHK), ("M", JLM, JHM)):
        X = K if mat == "K" else M
        for _ in range(6):
            a, b = rng.integers(6, size=2)
            D = np.zeros((6, 6))
            D[a, b] = D[b, a] = 1.0
            h = 1e-6 * abs(X).max()
            if mat == "K":
                (lp, Hp), (lm, Hm) = (candidate_weights(K + s * D, M, dofs) for s in (h, -h))
            else:
                (lp, Hp), (lm, Hm) = (candidate_weights(K, M + s * D, dofs) for s in (h, -h))
            v = D.ravel(order="F")
            np.testing.assert_allclose(JL @ v, (lp - lm) / (2 * h), rtol=1e-6,
                                       atol=1e-9 * abs(lp).max() / h)
            np.testing.assert_allclose(JH @ v, ((Hp - Hm) / (2 * h)).ravel(order="F"),
                                       rtol=1e-5, atol=1e-7 / abs(X).max())


#: A 60-degree V-twin on three mounts (physical inertias), from a new user's trial: the
#: roll DOF's energy is shared (the dominant roll mode holds 0.43 of it), and a roll
#: window of 3-12 Hz.
VTWIN = {
    "name": "vtwin2-opt", "description": "my 60-degree V-twin on three mounts",
    "engine": {
        "frame": {"mass": "60 kg",
                  "inertia": [["15000 kg cm^2", 0, 0], [0, 2.0, 0.05], [0, 0.05, 1.9]]},
        "crankshaft": {"mass": "9 kg", "inertia": [[0.03, 0, 0], [0, 0.07, 0], [0, 0, 0.05]],
                       "unbalance_radius": "1 mm"},
        "crank_radius": "40 mm", "conrod_length": "13 cm",
        "cylinders": [
            {"piston_mass": "700 g", "offset": "20 mm", "phase_deg": 0, "bank_deg": 30,
             "conrod_mass": 0.5, "conrod_cg": 0.035},
            {"piston_mass": "700 g", "offset": "-20 mm", "phase_deg": "0.5 rad",
             "bank_deg": -30, "conrod_mass": 0.5, "conrod_cg": 0.035}]},
    "mounts": [{"position": p, "damping": {"x": 40, "y": 40, "z": 60},
                "stiffness": {"x": "40 N/mm", "y": "40 N/mm", "z": "0.06 MN/m"}}
               for p in ([0.18, 0.0, -0.15], [-0.18, 0.14, -0.15], [-0.18, -0.14, -0.15])],
    "analysis": {
        "kind": "optimize",
        "design": [
            {"parameter": "mounts[0].stiffness.z", "lower": 2.0e4, "upper": 3.0e5,
             "start": 6.0e4},
            {"parameter": ["mounts[1].stiffness.z", "mounts[2].stiffness.z"], "lower": 2.0e4,
             "upper": 3.0e5, "start": 6.0e4},
            {"parameter": ["mounts[1].stiffness.y", "mounts[2].stiffness.y"], "lower": 1.0e4,
             "upper": 2.0e5, "start": 4.0e4},
            {"parameter": ["mounts[1].position.y", "mounts[2].position.y"],
             "factors": [1, -1], "lower": 0.08, "upper": 0.2, "start": 0.14}],
        "speeds_hz": ["1200 rpm", "2000 rpm", "2800 rpm"], "weights": [1, 2, 1],
        "objective": "total_mean_square", "moment_length": "0.25 m", "rho_max": 0.999,
        "max_static_deflection": "8 mm", "modes": [{"mode": "roll", "min_hz": 3, "max_hz": 12}],
        "natural_frequencies_hz": {"max": 14}, "lti_presolve": True, "starts": 1,
        "intervals": 12, "degree": 3, "max_iter": 60}}


def dominant_mode_of_optimum(out, tmp_path, dof: int) -> dict:
    """The mode with the largest kinetic-energy fraction in ``dof`` by a ``modes``
    analysis of ``out/optimized.yaml`` (the modal analysis of a plain problem,
    independent of the NLP's rows and of the verification's check)."""
    again = yaml.safe_load((out / "optimized.yaml").read_text())
    again["analysis"] = {"kind": "modes"}
    (tmp_path / "modes.yaml").write_text(yaml.safe_dump(again))
    assert main(["run", str(tmp_path / "modes.yaml"), "--out", str(tmp_path / "m"),
                 "--no-progress"]) == 0
    modes = json.loads((tmp_path / "m" / "summary.json").read_text())["modes"]
    return max(modes, key=lambda md: md["kinetic_energy_fraction"][dof])


def _vtwin_run(tmp_path, name):
    f = tmp_path / f"{name}.yaml"
    f.write_text(yaml.safe_dump(VTWIN))
    out = tmp_path / name
    return main(["run", str(f), "--out", str(out), "--no-progress"]), out


def test_the_blend_s_optimum_breaking_a_window_is_resolved_with_every_candidate(
        tmp_path, monkeypatch):
    """Without the switch (design/rounds.py) the blend's optimum puts the dominant roll
    mode outside its window and the run fails (exit 3); with it, a second round holds
    every candidate mode to the window, the run is verified, and a `modes` analysis of
    optimized.yaml (independent of the NLP and of the verification) puts the mode with
    the largest roll fraction inside 3-12 Hz."""
    from enginemount.design import rounds

    with monkeypatch.context() as m:
        m.setattr(rounds, "_windows_break", lambda *a: False)
        code, out = _vtwin_run(tmp_path, "blend")
    s = json.loads((out / "summary.json").read_text())
    assert code == 3 and s["verification"]["mode_windows"][0]["ok"] is False
    code, out = _vtwin_run(tmp_path, "switched")
    s = json.loads((out / "summary.json").read_text())
    assert code == 0 and s["success"] is True
    assert s["history_solves"][-1]["solve"].endswith("windows on every candidate mode")
    roll = dominant_mode_of_optimum(out, tmp_path, 3)
    assert 3.0 * (1 - 1e-6) <= roll["frequency_hz"] <= 12.0 * (1 + 1e-6)
    assert roll["frequency_hz"] == pytest.approx(
        s["verification"]["mode_windows"][0]["frequency_hz"], rel=1e-6)
