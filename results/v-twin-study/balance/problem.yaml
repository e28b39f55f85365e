# analysis 'balance' of study 'v-twin-study' (analyses[2]), as a file of its own (results/v-twin-study-balance/)
name: v-twin-study-balance
description: 'Illustrative 90-degree V-twin: modes, static load cases, free forces by order, instability
  factor over speed'
formulation: consistent
engine:
  frame:
    mass: 95.0
    inertia:
    - [2.6, 0.05, 0.0]
    - [0.05, 3.4, 0.1]
    - [0.0, 0.1, 3.1]
  crankshaft:
    mass: 14.0
    inertia:
    - [0.05, 0.0, 0.0]
    - [0.0, 0.11, 0.0]
    - [0.0, 0.0, 0.07]
    axis_offset: [0.0, 0.0, -0.05]
    unbalance_radius: 0.002
  crank_radius: 0.045
  conrod_length: 0.15
  cylinders:
  - {piston_mass: 0.9, offset: 0.03, phase_deg: 0, bank_deg: 45, conrod_mass: 0.6, conrod_cg: 0.04}
  - {piston_mass: 0.9, offset: -0.03, phase_deg: 0, bank_deg: -45, conrod_mass: 0.6, conrod_cg: 0.04}
  rotors:
  - mass: 3.0
    inertia:
    - [0.004, 0, 0]
    - [0, 0.006, 0]
    - [0, 0, 0.006]
    position: [0, 0.09, -0.1]
    axis: [1, 0, 0]
    speed_ratio: -1
    phase_deg: 0
mounts:
- position: [0.2, 0.15, -0.18]
  stiffness: {x: 60000.0, y: 50000.0, z: 90000.0}
  damping: {x: 60, y: 50, z: 90}
- position: [0.2, -0.15, -0.18]
  stiffness: {x: 60000.0, y: 50000.0, z: 90000.0}
  damping: {x: 60, y: 50, z: 90}
- position: [-0.22, 0.15, -0.18]
  stiffness: {x: 60000.0, y: 50000.0, z: 90000.0}
  damping: {x: 60, y: 50, z: 90}
- position: [-0.22, -0.15, -0.18]
  stiffness: {x: 60000.0, y: 50000.0, z: 90000.0}
  damping: {x: 60, y: 50, z: 90}
load_cases:
- {name: gravity, gravity: true}
- {name: full load, gravity: true, drive_torque_Nm: 60}
analysis:
  kind: balance
  speeds_hz: {start: 600 rpm, stop: 2400 rpm, step: 300 rpm}
  orders: 4
