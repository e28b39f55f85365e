# A study (docs/problem-format.md, "Studies"): a general layout in the consistent
# formulation, a 90-degree V-twin with con-rods, an asymmetric crank, a counter-rotating
# balance shaft and four damped mounts at explicit positions. In one file: rigid-body
# modes, the static load under gravity and full-load torque, free forces and moments by
# order, and where it goes parametrically unstable: the instability factor over speed
# (it replaces v-twin.yaml).
# ALL VALUES ARE ILLUSTRATIVE (not from the paper): chosen to be plausible for a small
# industrial V-twin.
# Run: enginemount run problems/v-twin-study.yaml
name: v-twin-study
description: "Illustrative 90-degree V-twin: modes, static load cases, free forces by order, instability factor over speed"
formulation: consistent
engine:
  frame:
    mass: 95.0
    inertia: [[2.6, 0.05, 0.0], [0.05, 3.4, 0.1], [0.0, 0.1, 3.1]]
  crankshaft:
    mass: 14.0
    inertia: [[0.050, 0.0, 0.0], [0.0, 0.110, 0.0], [0.0, 0.0, 0.070]]   # asymmetric crank
    axis_offset: [0.0, 0.0, -0.05]
    unbalance_radius: 0.002
  crank_radius: 0.045
  conrod_length: 0.15
  cylinders:
    - {piston_mass: 0.9, offset: 0.03, phase_deg: 0, bank_deg: 45, conrod_mass: 0.6, conrod_cg: 0.04}
    - {piston_mass: 0.9, offset: -0.03, phase_deg: 0, bank_deg: -45, conrod_mass: 0.6, conrod_cg: 0.04}
  rotors:
    - {mass: 3.0, inertia: [[0.004, 0, 0], [0, 0.006, 0], [0, 0, 0.006]], position: [0, 0.09, -0.1],
       axis: [1, 0, 0], speed_ratio: -1, phase_deg: 0}
mounts:
  - {position: [0.20, 0.15, -0.18], stiffness: {x: 6.0e4, y: 5.0e4, z: 9.0e4}, damping: {x: 60, y: 50, z: 90}}
  - {position: [0.20, -0.15, -0.18], stiffness: {x: 6.0e4, y: 5.0e4, z: 9.0e4}, damping: {x: 60, y: 50, z: 90}}
  - {position: [-0.22, 0.15, -0.18], stiffness: {x: 6.0e4, y: 5.0e4, z: 9.0e4}, damping: {x: 60, y: 50, z: 90}}
  - {position: [-0.22, -0.15, -0.18], stiffness: {x: 6.0e4, y: 5.0e4, z: 9.0e4}, damping: {x: 60, y: 50, z: 90}}
load_cases:
  - {name: gravity, gravity: true}
  - {name: full load, gravity: true, drive_torque_Nm: 60}            # ILLUSTRATIVE, N m
analyses:
  - name: modes
    kind: modes
  - name: static
    kind: static
  - name: balance
    kind: balance
    speeds_hz: {start: 600 rpm, stop: 2400 rpm, step: 300 rpm}
    orders: 4
  - name: sweep
    kind: sweep
    speeds_hz: {start: 2.0, stop: 40.0, step: 0.25}
    accuracy: 1.0e-7
