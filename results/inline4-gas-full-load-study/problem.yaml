# A study (docs/problem-format.md, "Studies"): the physical inline four-cylinder engine of
# inline4-study.yaml (2.0 l, 86 mm bore and stroke) with gas forces at FULL LOAD
# (wide-open throttle, peak pressure about 60 bar, the table printed by
# benchmarks/gas_pressure_table.py full_load; the same table at every speed) on four
# elastomer mounts with a hysteretic loss factor on every axis and a progressive vertical
# curve (printed by the same script), linearised at the full-load load case (gravity plus
# the mean gas torque). In one file: modes at the operating point, static load cases (with
# first gear: the mounts react the gearbox output torque), free forces and moments by half
# order with the gas forces (which give no net force), the forced response and transmitted
# forces by half order at 3500 rpm, and the time-varying against the constant model from
# 1000 to 6000 rpm (see docs/forced-response.md). The same engine at idle, another
# pressure table and operating point, is inline4-gas-idle-study.yaml.
# ALL VALUES ARE ILLUSTRATIVE, chosen to be plausible, not measured. Frame axes: e1 along
# the crank, e3 up; origin at the frame's centre of mass.
# Run: enginemount run problems/inline4-gas-full-load-study.yaml
name: inline4-gas-full-load-study
description: "Inline-4 with gas forces at full load: modes, static load cases, free forces by order, forced response at 3500 rpm, time-varying against constant model"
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
    bore: 86 mm                              # printed by benchmarks/gas_pressure_table.py full_load
    pressure:
        crank_angle_deg: [0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40, 42, 44, 46, 48, 50, 52, 54, 56, 58, 60, 65, 70, 75, 80, 85, 90, 95, 100, 105, 110, 115, 120, 125, 130, 145, 160, 180, 200, 280, 360, 380, 460, 540, 550, 560, 570, 580, 590, 600, 610, 620, 630, 640, 650, 660, 665, 670, 675, 680, 685, 690, 695, 700, 702, 704, 706, 708, 710, 712, 714, 716, 718, 720]
        pressure_Pa: [3410146, 3830570, 4264466, 4689996, 5083910, 5424245, 5692833, 5877152, 5971305, 5976035, 5897933, 5748058, 5540273, 5289573, 5010621, 4716646, 4418737, 4125547, 3843311, 3576099, 3326195, 3094523, 2881043, 2685090, 2505636, 2341479, 2191363, 2054059, 1928403, 1813315, 1707809, 1480289, 1295490, 1144328, 1019823, 916600, 830498, 758281, 697413, 645896, 602143, 564888, 533115, 506003, 482887, 381554, 280221, 145111, 10000, 10000, 10000, -3000, -3000, -3000, -2376, -457, 2900, 7955, 15125, 25046, 38679, 57496, 83782, 121175, 175622, 257059, 312767, 382256, 469343, 578693, 715605, 885187, 1090333, 1327786, 1428938, 1532914, 1646235, 1778131, 1938512, 2136956, 2381327, 2676172, 3021190, 3410146]
  cylinders:                                 # firing order 1-3-4-2: crank throws 0, 180, 180, 0
    - {piston_mass: 0.38, offset: 0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038, firing_tdc_deg: 90}
    - {piston_mass: 0.38, offset: 0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038, firing_tdc_deg: 630}
    - {piston_mass: 0.38, offset: -0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038, firing_tdc_deg: 270}
    - {piston_mass: 0.38, offset: -0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038, firing_tdc_deg: 450}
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
  - {name: full load, gravity: true, drive_torque_Nm: mean_gas}
  - {name: first gear full load, gravity: true, drive_torque_Nm: mean_gas, gear_ratio: 3.6}
operating_point: full load
analyses:
  - name: modes
    kind: modes
  - name: static
    kind: static
  - name: balance                            # by half order: the gas forces' mean torque
    kind: balance
    speed_hz: 3500 rpm
    orders: 8
  - name: response                           # transmitted forces by half order
    kind: response
    speed_hz: 3500 rpm
    orders: 8
    harmonics: 128                           # per forced period (two revolutions)
  - name: compare
    kind: compare
    speeds_hz: {start: 1000 rpm, stop: 6000 rpm, step: 250 rpm}
    orders: 8
    harmonics: 128
