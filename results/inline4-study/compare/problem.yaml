# analysis 'compare' of study 'inline4-study' (analyses[5]), as a file of its own (results/inline4-study-compare/)
name: inline4-study-compare
description: 'Inline-4 study: modes, static load cases, free forces by order, stability sweep, swept forced
  response, time-varying against constant model'
formulation: consistent
engine:
  frame:
    mass: 125.0
    inertia:
    - [5.8, 0.0, 0.25]
    - [0.0, 9.6, 0.0]
    - [0.25, 0.0, 8.9]
  crankshaft:
    mass: 14.5
    inertia:
    - [0.03, 0.0, 0.0]
    - [0.0, 0.262, 0.0]
    - [0.0, 0.0, 0.255]
    axis_offset: [0.0, 0.02, -0.09]
  crank_radius: 0.043
  conrod_length: 0.145
  cylinders:
  - {piston_mass: 0.38, offset: 0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038}
  - {piston_mass: 0.38, offset: 0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038}
  - {piston_mass: 0.38, offset: -0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038}
  - {piston_mass: 0.38, offset: -0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038}
mounts:
- position: [0.26, 0.21, 0.05]
  stiffness: {x: 120000.0, y: 90000.0, z: 220000.0}
  damping: {x: 80, y: 60, z: 150}
- position: [0.26, -0.21, 0.05]
  stiffness: {x: 120000.0, y: 90000.0, z: 220000.0}
  damping: {x: 80, y: 60, z: 150}
- position: [-0.3, 0.18, -0.12]
  stiffness: {x: 100000.0, y: 140000.0, z: 180000.0}
  damping: {x: 70, y: 90, z: 120}
- position: [-0.3, -0.18, -0.12]
  stiffness: {x: 100000.0, y: 140000.0, z: 180000.0}
  damping: {x: 70, y: 90, z: 120}
loads:
- type: moment
  direction: [1, 0, 0]
  amplitude: 60
  order: 2
  phase_deg: 0
load_cases:
- {name: gravity, gravity: true}
- {name: full load, gravity: true, drive_torque_Nm: 200}
- {name: first gear full load, gravity: true, drive_torque_Nm: 200, gear_ratio: 3.6}
- name: braking 1 g
  gravity: true
  acceleration_g: [-1.0, 0, 0]
- name: cornering 0.8 g
  gravity: true
  acceleration_g: [0, 0.8, 0]
analysis:
  kind: compare
  speeds_hz: {start: 15.0, stop: 100.0, step: 5.0}
  method: collocation
  intervals: 64
  degree: 4
  orders: 8
