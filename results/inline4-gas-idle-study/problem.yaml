# A study (docs/problem-format.md, "Studies"): the physical inline four-cylinder engine of
# inline4-study.yaml (2.0 l, 86 mm bore and stroke) with gas forces at IDLE, throttled
# (0.35 bar intake), on four elastomer mounts with a hysteretic loss factor on every axis
# and a progressive vertical curve.
# ALL VALUES ARE ILLUSTRATIVE, chosen to be plausible, not measured: every body's inertia
# satisfies the triangle inequality; the pressure tables and the mount curves are printed by
# benchmarks/gas_pressure_table.py (polytropic compression and expansion, Wiebe heat release,
# straight-line gas exchange; see docs/forced-response.md). Cylinder 4 burns 20 % less fuel
# energy than the others (idle combustion varies between cylinders), which excites the half
# orders. The mounts are linearised at the idle load case: gravity plus the mean gas torque.
# In one file: the forced response and transmitted forces by half order at 800 rpm, and the
# time-varying against the constant model from 600 to 1000 rpm (see docs/forced-response.md).
# The same engine at full load, another pressure table and operating point, is
# inline4-gas-full-load-study.yaml.
# Frame axes: e1 along the crank, e3 up; origin at the frame's centre of mass.
# Run: enginemount run problems/inline4-gas-idle-study.yaml (results/inline4-gas-idle-study/<analysis>/);
# one analysis: enginemount run problems/inline4-gas-idle-study.yaml --only response
name: inline4-gas-idle-study
description: "Inline-4 with gas forces at idle (one weaker cylinder) on loss-factor mounts with progressive curves: forced response and transmitted forces by half order at 800 rpm, time-varying against constant model 600-1000 rpm"
formulation: consistent
engine:
  frame:                                    # block, head, sump, gearbox share, kg and kg m^2
    mass: 125.0
    inertia: [[5.8, 0.0, 0.25], [0.0, 9.6, 0.0], [0.25, 0.0, 8.9]]
  crankshaft:
    mass: 14.5
    inertia: [[0.030, 0.0, 0.0], [0.0, 0.262, 0.0], [0.0, 0.0, 0.255]]
    axis_offset: [0.0, 0.02, -0.09]         # crank axis below and beside the CoM, m
  crank_radius: 0.043                        # 86 mm stroke
  conrod_length: 0.145
  cycle: four_stroke
  gas:                                       # pressure above the crankcase after firing TDC
    bore: 86 mm                              # printed by benchmarks/gas_pressure_table.py idle
    pressure:
        crank_angle_deg: [0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40, 42, 44, 46, 48, 50, 52, 54, 56, 58, 60, 65, 70, 75, 80, 85, 90, 95, 100, 105, 110, 115, 120, 125, 130, 145, 160, 180, 200, 280, 360, 380, 460, 540, 550, 560, 570, 580, 590, 600, 610, 620, 630, 640, 650, 660, 665, 670, 675, 680, 685, 690, 695, 700, 702, 704, 706, 708, 710, 712, 714, 716, 718, 720]
        pressure_Pa: [852440, 921178, 994424, 1069829, 1144380, 1214691, 1277350, 1329254, 1367907, 1391617, 1399598, 1391974, 1369685, 1334340, 1288024, 1233091, 1171967, 1106984, 1040241, 973523, 908254, 845495, 785969, 730106, 678100, 629966, 585595, 544794, 507330, 472947, 441390, 373279, 317937, 272666, 235378, 204463, 178676, 157048, 138818, 123389, 110286, 99129, 89613, 81493, 74570, 60733, 46897, 28449, 10000, 10000, 10000, -65000, -65000, -65000, -64775, -64082, -62871, -61047, -58460, -54880, -49961, -43171, -33687, -20195, -549, 28836, 48937, 74010, 105433, 144889, 194290, 255480, 329502, 415181, 451678, 488611, 525223, 561668, 599244, 639445, 683779, 733567, 789706, 852440]
  cylinders:                                 # firing order 1-3-4-2: crank throws 0, 180, 180, 0
    - {piston_mass: 0.38, offset: 0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038, firing_tdc_deg: 90}
    - {piston_mass: 0.38, offset: 0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038, firing_tdc_deg: 630}
    - {piston_mass: 0.38, offset: -0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038, firing_tdc_deg: 270}
    - {piston_mass: 0.38, offset: -0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038, firing_tdc_deg: 450,
       gas: {bore: 86 mm, pressure: {
         crank_angle_deg: [0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40, 42, 44, 46, 48, 50, 52, 54, 56, 58, 60, 65, 70, 75, 80, 85, 90, 95, 100, 105, 110, 115, 120, 125, 130, 145, 160, 180, 200, 280, 360, 380, 460, 540, 550, 560, 570, 580, 590, 600, 610, 620, 630, 640, 650, 660, 665, 670, 675, 680, 685, 690, 695, 700, 702, 704, 706, 708, 710, 712, 714, 716, 718, 720],
         pressure_Pa: [817932, 872153, 928484, 985162, 1039959, 1090388, 1133961, 1168439, 1192048, 1203629, 1202715, 1189527, 1164909, 1130208, 1087128, 1037568, 983472, 926694, 868897, 811487, 755581, 702001, 651300, 603798, 559626, 518775, 481136, 446538, 414775, 385629, 358879, 301148, 254240, 215868, 184263, 158060, 136204, 117872, 102420, 89343, 78237, 68780, 60714, 53832, 47964, 39829, 31694, 20847, 10000, 10000, 10000, -65000, -65000, -65000, -64775, -64082, -62871, -61047, -58460, -54880, -49961, -43171, -33687, -20195, -549, 28836, 48937, 74010, 105433, 144889, 194290, 255480, 329502, 415181, 451678, 488611, 525214, 561415, 598030, 636011, 676323, 719798, 766976, 817932]}}}       # idle_weak: 80 % of the heat release
mounts:                                      # N/m per axis; z on a progressive curve (N against deflection)
  - position: [0.26, 0.21, 0.05]
    stiffness: {x: 1.2e5, y: 0.9e5}
    loss_factor: {x: 0.1, y: 0.1, z: 0.15}
    curve:
      z:
        deflection: ["-10 mm", "-8 mm", "-6 mm", "-5 mm", "-4 mm", "-3 mm", "-2 mm", "-1 mm", "0 mm", "1 mm", "2 mm", "3 mm", "4 mm", "6 mm", "8 mm"]
        force: [-8466.7, -4853.3, -2520.0, -1733.3, -1146.7, -720.0, -413.3, -186.7, 0.0, 186.7, 413.3, 720.0, 1146.7, 2520.0, 4853.3]
  - position: [0.26, -0.21, 0.05]
    stiffness: {x: 1.2e5, y: 0.9e5}
    loss_factor: {x: 0.1, y: 0.1, z: 0.15}
    curve:
      z:
        deflection: ["-10 mm", "-8 mm", "-6 mm", "-5 mm", "-4 mm", "-3 mm", "-2 mm", "-1 mm", "0 mm", "1 mm", "2 mm", "3 mm", "4 mm", "6 mm", "8 mm"]
        force: [-8466.7, -4853.3, -2520.0, -1733.3, -1146.7, -720.0, -413.3, -186.7, 0.0, 186.7, 413.3, 720.0, 1146.7, 2520.0, 4853.3]
  - position: [-0.30, 0.18, -0.12]
    stiffness: {x: 1.0e5, y: 1.4e5}
    loss_factor: {x: 0.1, y: 0.1, z: 0.15}
    curve:
      z:
        deflection: ["-10 mm", "-8 mm", "-6 mm", "-5 mm", "-4 mm", "-3 mm", "-2 mm", "-1 mm", "0 mm", "1 mm", "2 mm", "3 mm", "4 mm", "6 mm", "8 mm"]
        force: [-7055.6, -4044.4, -2100.0, -1444.4, -955.6, -600.0, -344.4, -155.6, 0.0, 155.6, 344.4, 600.0, 955.6, 2100.0, 4044.4]
  - position: [-0.30, -0.18, -0.12]
    stiffness: {x: 1.0e5, y: 1.4e5}
    loss_factor: {x: 0.1, y: 0.1, z: 0.15}
    curve:
      z:
        deflection: ["-10 mm", "-8 mm", "-6 mm", "-5 mm", "-4 mm", "-3 mm", "-2 mm", "-1 mm", "0 mm", "1 mm", "2 mm", "3 mm", "4 mm", "6 mm", "8 mm"]
        force: [-7055.6, -4044.4, -2100.0, -1444.4, -955.6, -600.0, -344.4, -155.6, 0.0, 155.6, 344.4, 600.0, 955.6, 2100.0, 4044.4]
load_cases:                                  # the operating point holds the mean gas torque
  - {name: idle, gravity: true, drive_torque_Nm: mean_gas}
operating_point: idle
analyses:
  - name: response                           # transmitted forces by half order
    kind: response
    speed_hz: 800 rpm
    orders: 8
    harmonics: 128                           # per forced period (two revolutions); the error estimate solves 256 too
  - name: compare
    kind: compare
    speeds_hz: {start: 600 rpm, stop: 1000 rpm, step: 50 rpm}
    orders: 8
    harmonics: 128                           # per forced period (two revolutions); the error estimate solves 256 too
