"""Engine orders: phases that rebuild the signal, half orders of a four-stroke cycle
against the exact harmonic solution, and the order checks of each cycle."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from enginemount.cli import main
from enginemount.errors import ProblemError
from enginemount.preparation.model import model_for
from enginemount.problem import parse_problem
from enginemount.response.forced import constant_system, forced_response
from fixtures import inline4

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def test_orders_csv_amplitudes_and_phases_rebuild_the_forces(tmp_path):
    out = tmp_path / "r" / "response"
    assert main(["run", str(PROBLEMS / "paper-engine-forced-study.yaml"), "--only", "response",
                 "--out", str(out.parent)]) == 0
    with open(out / "orders.csv") as fh:
        orders = list(csv.DictReader(fh))
    with open(out / "forces.csv") as fh:
        forces = list(csv.DictReader(fh))
    t = np.array([float(r["t_s"]) for r in forces])
    speed = json.loads((out / "summary.json").read_text())["speed_hz"]
    gamma = 2 * np.pi * speed * t
    for col in ("mount1_z_N", "mount2_y_N"):
        signal = np.array([float(r[col]) for r in forces])
        mount, axis, _ = col.split("_")
        phase = f"{mount}_phase_{axis}_deg"
        rebuilt = sum(float(r[col]) * np.cos(float(r["order"]) * gamma
                                            + np.radians(float(r[phase]))) for r in orders)
        # orders up to 12 carry all but the truncated tail
        assert np.abs(rebuilt - signal).max() <= 1e-6 * np.abs(signal).max() + 1e-9


def four_stroke(order=1.5, cycle="four_stroke"):
    data = inline4()
    data["engine"]["cycle"] = cycle
    data["loads"] = [{"type": "force", "amplitude": 300.0, "order": order, "phase_deg": 30,
                      "direction": [0, 0, 1], "point": [0.1, 0.05, 0.0]}]
    data["analysis"] = {"kind": "response", "speed_hz": 20.0, "orders": 4}
    return data


def test_half_order_matches_the_exact_harmonic_solution():
    """Constant coefficients: the order-1.5 response is X = (K - W^2 M + i W D)^-1 F."""
    problem = parse_problem(four_stroke())
    assert problem.revolutions == 2
    model = model_for(problem)
    v = model.values({"speed_hz": 20.0})
    s = constant_system(model.system(v))
    r = forced_response(model, v, system=s, revolutions=2, intervals=64, degree=5,
                        samples=512)
    assert r.response.period == pytest.approx(2 / 20.0)
    c = s.evaluate([0.0])
    M, D, K = c.M[0], c.D[0], c.K[0]
    W = 1.5 * 2 * np.pi * 20.0
    # the user load's generalised force: amplitude * exp(i phase) along T(point)^T e3
    from enginemount.plant.engine import Vector3
    from enginemount.plant.mounts import LinearMount

    T = np.asarray(LinearMount(Vector3(0.1, 0.05, 0.0), Vector3(0, 0, 0),
                               Vector3(0, 0, 0)).T(), dtype=float)
    F = T.T @ np.array([0.0, 0.0, 300.0]) * np.exp(1j * np.radians(30))
    X = np.linalg.solve(K - W**2 * M + 1j * W * D, F)
    A = np.fft.rfft(r.response.q, axis=-1)[:, 3] * 2 / r.response.q.shape[-1]  # bin 3 = 1.5
    np.testing.assert_allclose(A, X, rtol=1e-6, atol=1e-9 * np.abs(X).max())
    values = r.forces.order_values
    assert values[:4].tolist() == [0.0, 0.5, 1.0, 1.5]


def test_half_orders_in_the_cli_tables(tmp_path):
    import yaml

    f = tmp_path / "p.yaml"
    f.write_text(yaml.safe_dump(four_stroke(), sort_keys=False))
    out = tmp_path / "o"
    assert main(["run", str(f), "--out", str(out)]) == 0
    with open(out / "orders.csv") as fh:
        orders = [float(r["order"]) for r in csv.DictReader(fh)]
    assert orders == [k / 2 for k in range(9)]
    s = json.loads((out / "summary.json").read_text())
    assert s["orders"] == orders


@pytest.mark.parametrize("cycle, order, ok", [("two_stroke", 1.5, False),
                                              ("two_stroke", 2.0, True),
                                              ("four_stroke", 1.5, True),
                                              ("four_stroke", 1.25, False)])
def test_orders_must_repeat_over_the_cycle(cycle, order, ok):
    data = four_stroke(order, cycle)
    if ok:
        parse_problem(data)
    else:
        with pytest.raises(ProblemError, match=r"loads\[0\]\.order: must be"):
            parse_problem(data)
