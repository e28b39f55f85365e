"""Cylinder-pressure tables and progressive mount curves of the bundled inline-4 gas
problems (``problems/inline4-gas-*.yaml``: the idle and the full-load study), from a
simple documented model, so that the numbers in the problem files are reproducible and not
written by hand. ALL VALUES ARE ILLUSTRATIVE (a plausible 2.0 l naturally aspirated
spark-ignition engine), not measured.

The pressure model (``docs/forced-response.md``, "An inline-4 with gas forces"):

- slider-crank volume ``V = V_c + A (r + l - x)``, ``x = r cos(theta) + sqrt(l^2 - r^2
  sin^2(theta))``, theta after firing TDC, ``V_c = V_d / (eps - 1)``;
- closed cycle from inlet valve closing (IVC, at BDC, theta = -180 deg) to exhaust valve
  opening (EVO): the single-zone energy equation with a polytropic exponent ``kappa``
  (it lumps the wall heat loss), ``dp/dtheta = (kappa - 1)/V dQ/dtheta - kappa p/V
  dV/dtheta``, and a Wiebe heat release ``Q(theta) = Q_tot (1 - exp(-a ((theta -
  theta_s)/dtheta)^(m + 1)))``; ``Q_tot`` is the fuel energy of the trapped charge
  (``p_in V_IVC / (R T_in)`` times the volumetric efficiency, over the air-fuel ratio,
  times the lower heating value) times the share released to the gas;
- gas exchange as straight lines: blowdown from EVO to the exhaust pressure at 200 deg,
  exhaust stroke, a 20 deg valve overlap to the intake pressure, intake stroke to BDC;
- the table is the pressure above the crankcase (absolute minus ``P_CRANKCASE``), the
  quantity ``engine.gas.pressure`` asks for.

Independent check printed for each case: the mean indicated torque ``T = n_cyl oint p dV
/ (4 pi)`` (a Stieltjes sum over the model's fine grid, and the same over the printed
table with numpy's periodic linear interpolation), and the IMEP ``oint p dV / V_d``.

Usage::

    python benchmarks/gas_pressure_table.py            # both cases and the mount curves
    python benchmarks/gas_pressure_table.py full_load  # one case
    python benchmarks/gas_pressure_table.py --quick    # the idle case only
"""

from __future__ import annotations

import sys

import numpy as np

BORE, CRANK_RADIUS, CONROD = 0.086, 0.043, 0.145     # m, as the inline-4 problems
EPS = 10.5                                             # compression ratio
KAPPA = 1.32                                           # polytropic exponent
R_AIR, T_IN, AFR, LHV = 287.0, 320.0, 14.7, 44.0e6     # J/(kg K), K, 1, J/kg
P_CRANKCASE, P_EXHAUST = 1.0e5, 1.1e5                  # Pa absolute
N_CYL = 4
AREA = np.pi * BORE**2 / 4
V_D = AREA * 2 * CRANK_RADIUS
V_C = V_D / (EPS - 1)

# case: intake pressure (Pa abs), volumetric efficiency, share of the fuel energy released
# to the gas, start of combustion and burn duration (deg after firing TDC), Wiebe a, m
CASES = {
    "idle": dict(p_in=0.35e5, vol_eff=0.85, released=0.70, start=-15.0, duration=60.0,
                 a=5.0, m=2.0, evo=130.0),
    "full_load": dict(p_in=0.97e5, vol_eff=0.92, released=0.85, start=-18.0, duration=55.0,
                      a=5.0, m=2.0, evo=130.0),
}
# idle combustion varies between cylinders: one cylinder (cylinders[3] in the problem)
# releases 80 % of the others' heat, a slow burn; it excites the half orders 0.5, 1, 1.5
CASES["idle_weak"] = CASES["idle"] | dict(released=0.8 * CASES["idle"]["released"])

# table breakpoints, deg after firing TDC: fine where the pressure is high
GRID = np.unique(np.r_[np.arange(0, 60, 2), np.arange(60, 130, 5), [130, 145, 160, 180, 200],
                       [280, 360, 380, 460, 540], np.arange(540, 660, 10),
                       np.arange(660, 700, 5), np.arange(700, 720, 2), [720]]).astype(float)

# progressive vertical mount curves: f = k0 (d + d^3 / (3 d0^2)) (tangent k0 (1 + d^2/d0^2)),
# k0 the rest stiffness (N/m), d0 (m) the deflection where the tangent has doubled
CURVES = {"front": dict(k0=1.8e5, d0=3.0e-3), "rear": dict(k0=1.5e5, d0=3.0e-3)}
CURVE_DEFLECTION_MM = [-10, -8, -6, -5, -4, -3, -2, -1, 0, 1, 2, 3, 4, 6, 8]


def piston_x(theta_deg):
    """Piston pin distance from the crank axis, m, theta after TDC."""
    th = np.radians(theta_deg)
    return CRANK_RADIUS * np.cos(th) + np.sqrt(CONROD**2 - (CRANK_RADIUS * np.sin(th)) ** 2)


def volume(theta_deg):
    """Volume above the piston, m^3."""
    return V_C + AREA * (CRANK_RADIUS + CONROD - piston_x(theta_deg))


def heat_released(case: dict) -> float:
    """Fuel energy released to the gas per cycle and cylinder, J."""
    m_air = case["p_in"] * volume(-180.0) / (R_AIR * T_IN) * case["vol_eff"]
    return m_air / AFR * LHV * case["released"]


def closed_cycle(case: dict, step_deg: float = 0.05):
    """Pressure (Pa abs) from IVC (-180 deg) to EVO by RK4 of the energy equation."""
    q_tot, s, w, a, m = (heat_released(case), case["start"], case["duration"], case["a"],
                         case["m"])

    def dqdth(th):
        u = np.clip((th - s) / w, 0.0, None)
        return q_tot * a * (m + 1) / w * u**m * np.exp(-a * u ** (m + 1))

    def rhs(th, p):
        h = 1e-4
        dv = (volume(th + h) - volume(th - h)) / (2 * h)
        v = volume(th)
        return (KAPPA - 1) / v * dqdth(th) - KAPPA * p / v * dv

    th = np.arange(-180.0, case["evo"] + step_deg / 2, step_deg)
    p = np.empty_like(th)
    p[0] = case["p_in"]
    for i in range(th.size - 1):
        t, y, h = th[i], p[i], step_deg
        k1 = rhs(t, y)
        k2 = rhs(t + h / 2, y + h / 2 * k1)
        k3 = rhs(t + h / 2, y + h / 2 * k2)
        k4 = rhs(t + h, y + h * k3)
        p[i + 1] = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return th, p


def cycle(case: dict):
    """The whole cycle on a fine grid over [0, 720] deg: (theta, p abs)."""
    th_c, p_c = closed_cycle(case)
    evo, p_evo = th_c[-1], p_c[-1]
    knots = [evo, 200.0, 360.0, 380.0, 540.0]
    values = [p_evo, P_EXHAUST, P_EXHAUST, case["p_in"], case["p_in"]]
    th_o = np.arange(evo, 540.0, 0.05)[1:]
    p_o = np.interp(th_o, knots, values)
    th = np.r_[th_c, th_o]                       # -180 .. 540
    p = np.r_[p_c, p_o]
    th = np.where(th < 0, th + 720.0, th)        # compression stroke at 540 .. 720
    order = np.argsort(th, kind="stable")
    return th[order], p[order]


def table(case: dict):
    """The printed table: angles (deg) and pressure above the crankcase (Pa, rounded)."""
    th, p = cycle(case)
    pt = np.round(np.interp(GRID, th, p) - P_CRANKCASE)
    pt[-1] = pt[0]                               # 0 and 720 deg are the same point
    return GRID, pt


def oint_p_dV(theta_deg, p):
    """Closed integral of p dV over the cycle (J): a Stieltjes sum (trapezoidal p)."""
    v = volume(theta_deg)
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(v)))


def report(name: str) -> None:
    case = CASES[name]
    th, p = cycle(case)
    a, pt = table(case)
    fine = np.linspace(0.0, 720.0, 720 * 200 + 1)
    w_model = oint_p_dV(th, p - P_CRANKCASE)
    w_table = oint_p_dV(fine, np.interp(fine, a, pt, period=720.0))
    peak = int(np.argmax(p))
    print(f"# {name}: Q_released {heat_released(case):.1f} J per cylinder and cycle, "
          f"peak {p[peak] / 1e5:.2f} bar abs at {th[peak]:.1f} deg after firing TDC")
    print(f"# IMEP {w_model / V_D / 1e5:.3f} bar; mean indicated torque n oint p dV / (4 pi): "
          f"model {N_CYL * w_model / (4 * np.pi):.4f} N m, "
          f"table {N_CYL * w_table / (4 * np.pi):.4f} N m")
    print("      crank_angle_deg: [" + ", ".join(f"{x:g}" for x in a) + "]")
    print("      pressure_Pa: [" + ", ".join(f"{x:.0f}" for x in pt) + "]")


def crank_torque_orders(cases: list[dict], rpm: float, n: int = 7200) -> dict:
    """Order-2 amplitudes (N m) on the crank of an inline-4 firing 1-3-4-2: the gas torque
    ``-sum p A dx/dgamma`` of the tables, the inertia torque ``-sum m_rec x'' dx/dgamma`` of
    the reciprocating masses (piston and the con-rod's share at the pin), their sum, and
    the angle between the first two (deg)."""
    gamma = np.arange(n) * 720.0 / n             # after cylinder 1's firing TDC
    m_rec = 0.38 + 0.52 * 0.038 / CONROD         # kg, as the problems' cylinders
    w, h = rpm / 60 * 2 * np.pi, 1e-3
    gas, inertia = np.zeros(n), np.zeros(n)
    for case, tdc in zip(cases, (0.0, 540.0, 180.0, 360.0), strict=True):
        a, p = table(case)
        th = (gamma - tdc) % 720.0
        x0, xp, xm = piston_x(th), piston_x(th + h), piston_x(th - h)
        dx = (xp - xm) / (2 * np.radians(h))
        ddx = (xp - 2 * x0 + xm) / np.radians(h) ** 2 * w**2
        gas -= np.interp(th, a, p, period=720.0) * AREA * dx
        inertia -= m_rec * ddx * dx
    g2, i2 = (2 * np.fft.rfft(v)[4] / n for v in (gas, inertia))     # order 2: index 4
    return dict(gas=abs(g2), inertia=abs(i2), net=abs(g2 + i2),
                angle=float(np.degrees(abs(np.angle(g2 / i2)))))


def curves() -> None:
    d = np.array(CURVE_DEFLECTION_MM) * 1e-3
    for name, c in CURVES.items():
        f = c["k0"] * (d + d**3 / (3 * c["d0"] ** 2))
        print(f"# {name} mounts, z: k0 {c['k0']:.3g} N/m, tangent doubled at "
              f"{c['d0'] * 1e3:g} mm")
        print("      deflection: [" + ", ".join(f'"{x:g} mm"' for x in CURVE_DEFLECTION_MM) + "]")
        print("      force: [" + ", ".join(f"{x:.1f}" for x in f) + "]")


if __name__ == "__main__":
    if sys.argv[1:] == ["--quick"]:
        sys.argv[1:] = ["idle"]
    names = sys.argv[1:] or list(CASES)
    for n in names:
        report(n)
    if not sys.argv[1:]:
        idle = [CASES["idle"]] * 3 + [CASES["idle_weak"]]
        full = [CASES["full_load"]] * N_CYL
        for label, cases in (("inline4-gas-idle-study (3 idle, 1 idle_weak)", idle),
                             ("inline4-gas-full-load-study (4 full_load)", full)):
            a, _ = table(cases[0])
            fine = np.linspace(0.0, 720.0, 720 * 200 + 1)
            w = sum(oint_p_dV(fine, np.interp(fine, a, table(c)[1], period=720.0))
                    for c in cases)
            print(f"# {label}: mean indicated torque of the tables, sum oint p dV / (4 pi) "
                  f"{w / (4 * np.pi):.4f} N m")
            rpm = 800.0 if cases is idle else 3500.0
            o = crank_torque_orders(cases, rpm)
            print(f"#   order 2 on the crank at {rpm:g} rpm: gas {o['gas']:.1f} N m, inertia "
                  f"{o['inertia']:.1f} N m, {o['angle']:.1f} deg apart, net {o['net']:.1f} N m")
        curves()
