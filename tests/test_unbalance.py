"""Eccentric rotors (``rotors[i].unbalance``): the inline-4's second-order vertical shaking
force against the exact slider-crank reference, a Lanchester balancer that removes it,
the unbalance mass in M(t) and in the gravity load, and bad inputs."""

from pathlib import Path

import numpy as np
import pytest

from enginemount.errors import ProblemError
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from fixtures import inline4 as bare_inline4

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
SPEED_HZ = 50.0
R_U = 0.02          # unbalance radius of each balance shaft, m


def inline4(rotors=()):
    data = bare_inline4()
    data["engine"]["rotors"] = list(rotors)
    data["analysis"] = {"kind": "response", "speed_hz": SPEED_HZ, "orders": 4}
    return data


def balance_shaft(side, ratio, unbalance_mass, phase_deg=90.0):
    """A physical shaft (inertia axisymmetric about e1) beside and below the crank."""
    return {"mass": 2.0, "inertia": [[0.002, 0, 0], [0, 0.01, 0], [0, 0, 0.01]],
            "position": [0.0, 0.1 * side, -0.15], "axis": [1, 0, 0], "speed_ratio": ratio,
            "unbalance": {"mass": unbalance_mass, "radius": R_U, "phase_deg": phase_deg}}


def shaking_force_orders(data, samples=256):
    """FFT of the model's F(t) at q = 0 over one revolution: (6, samples//2+1) complex
    amplitudes ``c_k`` of ``F = sum 2 Re(c_k exp(i k gamma))``."""
    model = model_for(parse_problem(data))
    t = np.arange(samples) / (samples * SPEED_HZ)
    F = np.array(model.functions["F"].map(samples)(t, model.values()))
    return np.fft.rfft(F, axis=-1) / samples


def reference_vertical_force(samples=256):
    """The pistons' vertical inertia force on a rigidly held frame, -sum m_rec x'', with
    the exact slider-crank x and x'' by central differences (written here, not taken from
    the model): its FFT over one revolution."""
    problem = parse_problem(inline4())
    omega = 2 * np.pi * SPEED_HZ
    gamma = 2 * np.pi * np.arange(samples) / samples
    h = 1e-4
    force = np.zeros(samples)
    for c in problem.plant.engine.cylinders:
        m_rec = c.piston_mass + c.rod_split()[1]

        def x(g, c=c):
            th = g + np.radians(c.phase_deg)
            return c.crank_radius * np.sin(th) + np.sqrt(c.conrod_length**2
                                                         - (c.crank_radius * np.cos(th))**2)
        xdd = (x(gamma + h) - 2 * x(gamma) + x(gamma - h)) / h**2 * omega**2
        force -= m_rec * xdd
    return np.fft.rfft(force) / samples, problem


def test_inline4_second_order_shaking_force_is_the_slider_crank_force():
    ref, problem = reference_vertical_force()
    got = shaking_force_orders(inline4())
    # second order, vertical: the exact reference (finite differences are O(h^2) ~ 1e-8)
    assert abs(got[2, 2] - ref[2]) < 1e-6 * abs(ref[2])
    # and the series' leading term 4 m_rec r lambda omega^2 cos 2 gamma (amplitude 2|c_2|),
    # which leaves out the next term, lambda^2 / 4 = 2.2 % here
    c = problem.plant.engine.cylinders[0]
    lam = c.crank_radius / c.conrod_length
    m_rec = c.piston_mass + c.rod_split()[1]
    leading = 4 * m_rec * c.crank_radius * lam * (2 * np.pi * SPEED_HZ) ** 2
    assert 2 * abs(got[2, 2]) == pytest.approx(leading * (1 + lam**2 / 4), rel=2e-3)
    assert np.angle(-got[2, 2]) == pytest.approx(0.0, abs=1e-9)   # -cos 2 gamma
    # the first order cancels (throws 0, 180, 180, 0), and nothing acts along e1 or e2
    assert abs(got[2, 1]) < 1e-9 * abs(got[2, 2])
    assert np.abs(got[:2, :]).max() < 1e-9 * abs(got[2, 2])


def test_a_lanchester_balancer_removes_the_second_order_vertical_force():
    """Two shafts at +2 and -2 times engine speed, placed symmetrically, each with an
    unbalance at 90 deg: their centrifugal forces add vertically as
    8 m_u r_u omega^2 cos 2 gamma and cancel sideways."""
    ref, _ = reference_vertical_force()
    omega = 2 * np.pi * SPEED_HZ
    m_u = 2 * abs(ref[2]) / (8 * R_U * omega**2)     # sized on the exact amplitude
    bare = shaking_force_orders(inline4())
    balanced = shaking_force_orders(inline4([balance_shaft(+1, 2.0, m_u),
                                             balance_shaft(-1, -2.0, m_u)]))
    drop = 1 - abs(balanced[2, 2]) / abs(bare[2, 2])
    assert drop > 0.99
    assert abs(balanced[2, 2]) < 1e-6 * abs(bare[2, 2])     # in fact to rounding
    assert abs(balanced[1, 2]) < 1e-6 * abs(bare[2, 2])     # no sideways second order
    # at x = 0 (the middle of the pistons' forces) they add no pitch or yaw moment; the
    # roll moment of the pistons' force at the crank axis' offset y = 0.02 m stays
    assert np.abs(balanced[4:, 2]).max() < 1e-6 * abs(bare[2, 2])
    # misphased (both shafts turning the same way) they do not balance
    wrong = shaking_force_orders(inline4([balance_shaft(+1, 2.0, m_u),
                                          balance_shaft(-1, 2.0, m_u)]))
    assert abs(wrong[1, 2]) > 0.5 * abs(bare[2, 2])


def test_the_unbalance_is_in_the_mass_matrix_and_the_gravity_load():
    m_u = 0.7
    with_u = model_for(parse_problem(inline4([balance_shaft(+1, 2.0, m_u),
                                              balance_shaft(-1, -2.0, m_u)])))
    no_u = inline4([balance_shaft(+1, 2.0, m_u), balance_shaft(-1, -2.0, m_u)])
    for r in no_u["engine"]["rotors"]:
        del r["unbalance"]
    no_u = model_for(parse_problem(no_u))
    t = np.linspace(0, 1 / SPEED_HZ, 64, endpoint=False)
    M1 = np.array(with_u.functions["M"].map(64)(t, with_u.values())).reshape(6, 64, 6)
    M0 = np.array(no_u.functions["M"].map(64)(t, no_u.values())).reshape(6, 64, 6)
    dM = (M1 - M0).mean(axis=1)
    np.testing.assert_allclose(np.diag(dM)[:3], 2 * m_u, rtol=1e-12)
    # a point mass at (0, +-0.1, -0.15) + r_u (0, cos, sin): mean roll inertia
    # m_u (0.1^2 + 0.15^2 + r_u^2) per shaft
    assert dM[3, 3] == pytest.approx(2 * m_u * (0.1**2 + 0.15**2 + R_U**2), rel=1e-12)
    dF = np.array(with_u.functions["F_static"](with_u.values())) \
        - np.array(no_u.functions["F_static"](no_u.values()))
    assert dF[2, 0] == pytest.approx(-2 * m_u * 9.81, rel=1e-12)


def _rotor_edit(**changes):
    rotor = balance_shaft(+1, 2.0, 0.5)
    for key, value in changes.items():
        if key.startswith("u_"):
            rotor["unbalance"][key[2:]] = value
        else:
            rotor[key] = value
    return inline4([rotor])


@pytest.mark.parametrize("changes, message", [
    ({"speed_ratio": 1.5}, r"engine\.rotors\[0\]\.speed_ratio: must be a whole number for a "
                           r"rotor with an unbalance"),
    ({"u_mass": 0.0}, r"engine\.rotors\[0\]\.unbalance\.mass: must be > 0"),
    ({"u_radius": -0.01}, r"engine\.rotors\[0\]\.unbalance\.radius: must be >= 0"),
    ({"u_radius": "2 kg"}, r"engine\.rotors\[0\]\.unbalance\.radius: expected a length"),
    ({"u_phase_deg": "1 s"}, r"engine\.rotors\[0\]\.unbalance\.phase_deg: expected a"),
    ({"u_offset": 0.1}, r"engine\.rotors\[0\]\.unbalance\.offset: unknown key"),
    ({"unbalance": 3.0}, r"engine\.rotors\[0\]\.unbalance: must be a mapping"),
])
def test_bad_unbalances_name_the_key(changes, message):
    with pytest.raises(ProblemError, match=message):
        parse_problem(_rotor_edit(**changes))


def test_the_paper_formulation_refuses_rotors_with_or_without_unbalance():
    data = _rotor_edit()
    data["formulation"] = "paper"
    for c in data["engine"]["cylinders"]:
        c["conrod_mass"] = 0.0
    with pytest.raises(ProblemError, match=r"engine\.rotors: formulation paper has no further "
                                           r"rotors"):
        parse_problem(data)


ODD = [None, True, "text", "2 kg", "1 m", [], {}, 0, -1.0, 1e300, -1e300, float("nan"),
       float("inf"), 1e-300, 2.5, "nan"]


@pytest.mark.parametrize("key", [None, "mass", "radius", "phase_deg", "speed_ratio"])
def test_odd_values_at_the_unbalance_keys_are_exit_0_or_2_never_a_traceback(tmp_path, key):
    import contextlib
    import io

    import yaml

    from enginemount.cli import main

    for k, value in enumerate(ODD):
        data = _rotor_edit()
        rotor = data["engine"]["rotors"][0]
        if key is None:
            rotor["unbalance"] = value
        elif key == "speed_ratio":
            rotor[key] = value
        else:
            rotor["unbalance"][key] = value
        f = tmp_path / f"p{k}.yaml"
        f.write_text(yaml.safe_dump(data))
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(["check", str(f)])
        assert code in (0, 2), (value, err.getvalue())
        if code == 2:
            lines = [x for x in err.getvalue().splitlines() if x.strip()]
            # a key's error names it; a finite but absurd number (1e300 kg) may pass the
            # input checks and stop at the model's checks of M(t), F(t), as for every key
            assert len(lines) == 1, (value, lines)
            assert "engine.rotors[0]" in lines[0] or "(t)" in lines[0], (value, lines)
