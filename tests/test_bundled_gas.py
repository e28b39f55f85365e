"""The bundled inline-4 gas problems (issue 16, item 6): they validate, their committed
mean gas torque is the closed integral of p dV over 4 pi (a quadrature written here, on
the YAML's tables and the slider-crank written here), and their committed transmitted
roll moment has the orders an inline-4 four-stroke must have: order 2 (the firing order)
dominates, the mounts carry no repeated mean torque at order 0 (the operating point
holds it), and the odd half orders appear
only when a cylinder burns differently from the others."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from enginemount.cli import main
from enginemount.models.gas import mean_gas_torque
from enginemount.problem import load_problem

ROOT = Path(__file__).resolve().parents[1]
NAMES = ["inline4-gas-idle-study", "inline4-gas-full-load-study"]
#: The responses: (study, analysis), as results/<study>/<analysis>/ holds them.
RESPONSES = {f"{study}/response": (study, "response") for study in NAMES}


def closed_integral_p_dV(cyl, samples=200_000):
    """oint p dV over 720 deg (J): p by numpy's periodic interpolation of the table, V the
    volume above the piston from the slider-crank written here, a Stieltjes sum."""
    gas = cyl.gas
    theta = np.linspace(0.0, 720.0, samples + 1)                  # after firing TDC
    p = np.interp(theta, gas.crank_angle_deg, gas.pressure_Pa, period=720.0)
    th = np.radians(theta + cyl.firing_tdc_deg + cyl.phase_deg + cyl.bank_deg)
    r, length = cyl.crank_radius, cyl.conrod_length
    x = r * np.sin(th) + np.sqrt(length**2 - (r * np.cos(th)) ** 2)   # from the crank axis
    V = -np.pi * gas.bore**2 / 4 * x                              # + V_c + A x_TDC: cancels
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(V)))


def roll_moment_by_order(name):
    """Committed ``results/<name>/orders.csv``: {order: total roll moment amplitude (N m)}."""
    with open(ROOT / "results" / name / "orders.csv", newline="") as f:
        return {float(r["order"]): float(r["total_moment_x_N_m"]) for r in csv.DictReader(f)}


@pytest.mark.parametrize("name", NAMES)
def test_bundled_gas_problem_checks(name, capsys):
    assert main(["check", str(ROOT / "problems" / f"{name}.yaml")]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"ok: study {name} (")


@pytest.mark.parametrize("name", RESPONSES)
def test_mean_gas_torque_is_the_closed_integral_over_4_pi(name):
    plant = load_problem(ROOT / "problems" / f"{RESPONSES[name][0]}.yaml",
                         RESPONSES[name][1]).plant
    assert all(c.gas.period_deg == 720.0 for c in plant.engine.cylinders)   # four-stroke
    expected = sum(closed_integral_p_dV(c) for c in plant.engine.cylinders) / (4 * np.pi)
    summary = json.loads((ROOT / "results" / name / "summary.json").read_text())
    assert summary["mean_gas_torque_Nm"] == pytest.approx(expected, rel=1e-6)
    assert mean_gas_torque(plant) == pytest.approx(expected, rel=1e-6)     # results current
    assert 20.0 < expected < 300.0           # a 2.0 l engine's indicated torque, N m


@pytest.mark.parametrize("name", RESPONSES)
def test_roll_moment_orders_of_an_inline4_four_stroke(name):
    m = roll_moment_by_order(name)
    summary = json.loads((ROOT / "results" / name / "summary.json").read_text())
    dynamic = {k: v for k, v in m.items() if k > 0}
    assert max(dynamic, key=dynamic.get) == 2.0                  # firing order dominates
    # the operating point holds the mean gas torque (drive_torque_Nm: mean_gas): the
    # response is the deviation from it, so the mounts transmit no mean roll moment
    assert summary["mount_operating_point"]["balanced_drive_torque_Nm"] == pytest.approx(
        summary["mean_gas_torque_Nm"], rel=1e-12)
    assert m[0.0] < 1e-5 * summary["mean_gas_torque_Nm"]
    odd = max(m[k] for k in (0.5, 1.5, 2.5, 3.5))
    if "-idle-" in name:                     # cylinders[3] burns less: half orders
        assert odd > 0.05 * m[2.0]
    else:                                    # four equal cylinders 180 deg apart
        assert odd < 1e-6 * m[2.0]
