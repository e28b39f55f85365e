"""Issue 24 item 5: plausibility of the cylinder pressure tables, each warned with its
figure: the peak pressure (bar typed as Pa, a table 1000 times too high), the IMEP
against the displacement (checked against oint p dV of the slider crank written out
here), and the table's resolution near firing TDC."""

import re
from pathlib import Path

import numpy as np
import pytest

from enginemount.preparation.gas_checks import imep, tdc_step_deg
from enginemount.preparation.model import model_for
from enginemount.preparation.plausibility import warnings_for
from enginemount.problem import load_problem, parse_problem
from fixtures import study_view

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"


def full_load() -> dict:
    return study_view("inline4-gas-full-load-study", "response")


def table(d: dict) -> dict:
    return d["engine"]["gas"]["pressure"]


def gas_warnings(d: dict) -> list[str]:
    problem = parse_problem(d)
    w = warnings_for(problem, model_for(problem))
    return [x for x in w if "pressure" in x and ("peaks" in x or "IMEP" in x
                                                 or "apart" in x)]


def test_the_bundled_tables_are_plausible():
    assert gas_warnings(full_load()) == []
    assert gas_warnings(study_view("inline4-gas-idle-study", "response")) == []


def test_imep_is_the_cycle_work_over_the_displacement():
    """IMEP = oint p dV / V_d, with V(theta) of the slider crank written out here
    (x = r cos theta + sqrt(l^2 - r^2 sin^2 theta) after TDC), integrated by the
    trapezoid rule on a 0.01 deg grid: it agrees with the mean gas torque's IMEP to
    1e-5 (the grid's error), and T_mean = IMEP V_d / (4 pi) for the four-stroke cycle."""
    problem = load_problem(PROBLEMS / "inline4-gas-full-load-study.yaml", "response")
    model = model_for(problem)
    p_imep, volume, torque = imep(model.parameters.describe(model.values()))
    r, l, bore = 0.043, 0.145, 0.086
    area = np.pi * bore**2 / 4
    theta = np.linspace(0.0, 720.0, 72001)
    pt = table(problem.source)
    p = np.interp(theta, pt["crank_angle_deg"], pt["pressure_Pa"])
    th = np.radians(theta)
    x = r * np.cos(th) + np.sqrt(l**2 - (r * np.sin(th))**2)
    V = area * (l + r - x)
    work = float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(V)))
    assert volume == pytest.approx(4 * area * 2 * r, rel=1e-12)
    assert p_imep == pytest.approx(work / (area * 2 * r), rel=1e-5)
    assert torque == pytest.approx(p_imep * volume / (4 * np.pi), rel=1e-12)


def test_bar_typed_as_pa_is_named():
    d = full_load()
    table(d)["pressure_Pa"] = [x / 1e5 for x in table(d)["pressure_Pa"]]
    w = gas_warnings(d)
    peak = max(table(d)["pressure_Pa"])
    assert w[0] == (f"engine.gas.pressure peaks at {peak:.4g} Pa ({peak / 1e5:.4g} bar), "
                    f"below any firing or motored cylinder's 5 bar: bar typed as Pa? "
                    f"(pressure_Pa takes Pa: {peak:.4g} bar is {peak * 1e5:.4g} Pa)")
    assert len(w) == 1            # the IMEP (0.13 mbar) is not above or below its range


def test_a_table_1000_times_too_high_is_named_with_its_imep():
    d = full_load()
    # (the intake's -0.03 bar would be -30 bar, which the file refuses: 0 there; and the
    # mounts' curves cannot hold the 1000 times torque: linearised under gravity)
    d.pop("operating_point")
    table(d)["pressure_Pa"] = [max(x, 0.0) * 1e3 for x in table(d)["pressure_Pa"]]
    w = gas_warnings(d)
    assert w[0] == ("engine.gas.pressure peaks at 5.976e+09 Pa (5.976e+04 bar), above the "
                    "350 bar of any engine: 1000 times too high? (59.76 bar if so)")
    assert re.fullmatch(r"the pressure tables give an IMEP of 1\.3\d\de\+04 bar over the "
                        r"displacement 1\.998 l \(mean gas torque 2\.1\d\de\+05 N m\): above "
                        r"the 40 bar of any engine; is the table in Pa, and the bore and "
                        r"crank radius right\?", w[1])


def test_a_table_run_backwards_gives_a_negative_imep():
    """The full-load table mirrored about TDC (the peak on the compression stroke, as a
    wrong firing TDC would put it): the gas takes work, -13.5 bar."""
    d = full_load()
    a, p = table(d)["crank_angle_deg"], table(d)["pressure_Pa"]
    table(d)["crank_angle_deg"] = [720 - x for x in reversed(a)]
    table(d)["pressure_Pa"] = list(reversed(p))
    w = gas_warnings(d)
    assert len(w) == 1 and w[0].startswith("the pressure tables give an IMEP of -13.48 bar")
    assert "is firing_tdc_deg right" in w[0]


def test_a_coarse_table_near_firing_tdc_is_warned():
    """Ten points over the cycle (72 deg apart) against the bundled table's 2 to 5 deg."""
    d = full_load()
    a, p = table(d)["crank_angle_deg"], table(d)["pressure_Pa"]
    coarse = np.linspace(0.0, 720.0, 11)
    table(d)["crank_angle_deg"] = coarse.tolist()
    table(d)["pressure_Pa"] = np.interp(coarse, a, p).tolist()
    w = gas_warnings(d)
    assert w == ["engine.gas.pressure has points up to 72 deg apart near firing TDC (-30 to "
                 "+60 deg), where the pressure peaks: the straight lines between them cut the "
                 "peak and shift the mean torque and the orders; give points at most 5 deg "
                 "apart there"]
    problem = load_problem(PROBLEMS / "inline4-gas-full-load-study.yaml", "response")
    gas = problem.plant.engine.cylinders[0].gas
    assert tdc_step_deg(gas) == 5.0        # 690 to 695 deg, and 60 to 65 deg after TDC
