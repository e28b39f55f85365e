"""Issue 24 item 4 (part): a mount that unloads or goes into tension in a load case, and
travel limits per mount and axis, checked in the static load cases and by static plus
dynamic deflection in a forced response."""

from pathlib import Path

import numpy as np
import pytest

from enginemount.analyses.runner import run_problem
from enginemount.errors import ProblemError
from enginemount.plant.mounts import mount_element
from enginemount.preparation.model import model_for
from enginemount.preparation.mount_checks import UNLOAD_FRACTION, load_case_equilibria
from enginemount.preparation.plausibility import warnings_for
from enginemount.problem import parse_problem
from fixtures import inline4

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def static_data(torque: float) -> dict:
    d = inline4("static")
    d["analysis"]["load_cases"] = [{"name": "gravity"},
                                   {"name": "drive", "drive_torque_Nm": torque}]
    return d


def mount_warnings(d: dict) -> list[str]:
    problem = parse_problem(d)
    return [w for w in warnings_for(problem, model_for(problem))
            if w.startswith(("mounts[", "mounts.symmetric"))]


def test_unloading_and_tension_at_the_torque_the_mount_force_crosses_zero():
    """The z-force of a linear mount is affine in the drive torque: from two equilibria,
    the torque T0 at which mounts[1] (the +x-y mount, unloaded by a positive torque)
    carries nothing. At 0.9 T0 it keeps 10 % of its gravity load (unloads), at 1.1 T0 it
    pulls (tension); at the torque where it keeps 25 % there is no warning."""
    problem = parse_problem(static_data(100.0))
    (g, (_, e100)) = load_case_equilibria(problem, model_for(problem), model_for(
        problem).values())
    fg, f100 = g.force[1, 2], e100.force[1, 2]
    slope = (f100 - fg) / 100.0
    t0 = -fg / slope
    assert fg < 0 and slope > 0
    w = mount_warnings(static_data(0.9 * t0))
    assert len(w) == 1 and w[0].startswith("mounts[1] unloads in load case 'drive': "
                                           f"{-0.1 * fg:.4g} N in compression along z, 10 % "
                                           f"of its {-fg:.4g} N under gravity alone")
    w = mount_warnings(static_data(1.1 * t0))
    assert w[0].startswith(f"mounts[1] goes into tension in load case 'drive': "
                           f"{0.1 * -fg:.4g} N pulling on its support along z")
    keep = 1.25 * UNLOAD_FRACTION
    assert mount_warnings(static_data((1 - keep) * t0)) == []


def test_static_travel_per_mount_and_axis_in_the_units_typed():
    d = static_data(200.0)
    d["mounts"][1]["travel"] = {"z": "1.5 mm", "x": ["-2 mm", "0.1 mm"]}
    problem = parse_problem(d)
    model = model_for(problem)
    g, cases = load_case_equilibria(problem, model, model.values())
    drive = cases[1]
    w = mount_warnings(d)
    dz = 1e3 * g.deflection[1, 2]
    assert dz < -1.5 and 1e3 * drive.deflection[1, 2] > -1.5       # as the test expects
    assert -2e-3 < drive.deflection[1, 0] < 1e-4 and -2e-3 < g.deflection[1, 0] < 1e-4
    assert w == [f"mounts[1] deflects {dz:.3g} mm along z in load case 'gravity', beyond "
                 f"its travel (+-1.5 mm): it would run into its snubber; stiffen it, move "
                 f"it, or give it more travel"]
    d["analysis"]["load_cases"].append({"name": "braking", "acceleration_g": [-1, 0, 0]})
    braking = load_case_equilibria(parse_problem(d), model, model.values())[1][2]
    assert braking.deflection[1, 0] > 1e-4
    assert mount_warnings(d)[-2] == (
        f"mounts[1] deflects {1e3 * braking.deflection[1, 0]:.3g} mm along x in load case "
        f"'braking', beyond its travel (-2 mm to +0.1 mm): it would run into its snubber; "
        f"stiffen it, move it, or give it more travel")
    summary = run_problem(parse_problem(d)).summary()
    assert summary["mount_loads"]["travel_m"][1] == [[-0.002, 0.0001], None,
                                                     [-0.0015, 0.0015]]
    assert [c["name"] for c in summary["mount_loads"]["load_cases"]] == ["gravity", "drive",
                                                                         "braking"]


@pytest.mark.parametrize("travel, words", [
    ({"z": 0}, "must be > 0"), ({"z": [1, 2]}, "lower < 0 < upper"),
    ({"z": [-1, 0, 1]}, "lower < 0 < upper"), ({"w": 1}, "unknown key"),
    ({"z": "3 kg"}, "expected a length"),
])
def test_bad_travel_is_one_line_naming_the_key(travel, words):
    d = static_data(0.0)
    d["mounts"][2]["travel"] = travel
    with pytest.raises(ProblemError, match=r"^mounts\[2\]\.travel") as exc:
        parse_problem(d)
    assert words in str(exc.value)


def test_a_response_checks_static_plus_dynamic_deflection_against_the_travel():
    """The inline-4 of inline4-study at 5 Hz, where order 2 is near its modes: the
    deflection of mounts[0] along z over the period is the gravity sag plus T q(t),
    written out here from the response; a travel just inside its extreme is warned
    with those figures, one just outside it is not."""
    d = inline4()
    d["analysis"] = {"kind": "response", "speed_hz": "300 rpm", "intervals": 16}
    res = run_problem(parse_problem(d))
    r = res.response
    model = model_for(parse_problem(d))
    el = mount_element(model.parameters.describe(model.values()).mount_list()[0])
    z = r.static_deflection[0, 2] + (np.asarray(el.T(), dtype=float) @ r.response.q)[2]
    lo, hi = z.min(), z.max()
    assert hi - lo > 1e-5
    d["mounts"][0]["travel"] = {"z": [float(1.001 * lo), 1.0]}
    assert not [w for w in run_problem(parse_problem(d)).warnings if "travel" in w]
    d["mounts"][0]["travel"] = {"z": [float(0.999 * lo), 1.0]}
    w = [w for w in run_problem(parse_problem(d)).warnings if "travel" in w]
    assert w == [f"mounts[0] along z: static {1e3 * r.static_deflection[0, 2]:.3g} mm with "
                 f"the response reaches {1e3 * lo:.3g} mm to {1e3 * hi:.3g} mm at 300 rpm, "
                 f"beyond its travel ({1e3 * 0.999 * lo:.3g} mm to +1e+03 mm): it would run "
                 f"into its snubber"]


def test_a_deflection_beyond_any_snubber_without_a_travel_is_warned():
    """With no travel given: the linear mounts' deflection is affine in the drive torque;
    at the torque T20 where the largest deflection of any mount and axis reaches 20 mm
    (UNCHECKED_TRAVEL_M, from two equilibria), 1.05 T20 is warned for that mount and
    axis, 0.95 T20 is not; a travel on that axis replaces the warning by its own."""
    from enginemount.preparation.mount_checks import UNCHECKED_TRAVEL_M

    problem = parse_problem(static_data(100.0))
    model = model_for(problem)
    g, (_, e100) = load_case_equilibria(problem, model, model.values())
    slope = (e100.deflection - g.deflection) / 100.0              # m per N m
    t20 = np.min((UNCHECKED_TRAVEL_M - np.sign(slope) * g.deflection) / np.abs(slope))
    i, a = np.unravel_index(np.argmin((UNCHECKED_TRAVEL_M - np.sign(slope) * g.deflection)
                                      / np.abs(slope)), slope.shape)
    d = g.deflection[i, a] + 1.05 * t20 * slope[i, a]
    snub = [w for w in mount_warnings(static_data(1.05 * t20)) if "snubbers" in w]
    assert snub == [f"mounts[{i}] deflects {1e3 * d:.4g} mm along {'xyz'[a]} in load case "
                    f"'drive', more than the 20 mm within which engine mounts and torque rods "
                    f"meet their snubbers, and no travel is given: give mounts[{i}].travel to "
                    f"check it against the mount's own, or stiffen it (is its stiffness in "
                    f"the unit meant?)"]
    assert not [w for w in mount_warnings(static_data(0.95 * t20)) if "snubbers" in w]
    data = static_data(1.05 * t20)
    data["mounts"][i]["travel"] = {"xyz"[a]: "30 mm"}
    assert not [w for w in mount_warnings(data) if "snubbers" in w or "travel (" in w]
