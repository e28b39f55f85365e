# analysis 'response' of study 'paper-engine-forced-study' (analyses[0]), as a file of its own (results/paper-engine-forced-study-response/)
name: paper-engine-forced-study-response
description: 'Table 1 engine with illustrative unbalance and damping: forced response at 10 Hz, time-varying
  against constant model 2-12 Hz'
formulation: consistent
engine:
  frame:
    mass: 12200
    inertia:
    - [12000, 0, 0]
    - [0, 17100, 0]
    - [0, 0, 17100]
  crankshaft:
    mass: 4100
    inertia:
    - [300, 0, 0]
    - [0, 8500, 0]
    - [0, 0, 8500]
    axis_offset: [0, 0, 0]
    unbalance_radius: 0.001
    initial_angle_deg: 0
  crank_radius: 0.2286
  conrod_length: 1.162
  cylinders:
  - {piston_mass: 81, offset: 1.6, phase_deg: 0}
  - {piston_mass: 81, offset: 0.96, phase_deg: -120}
  - {piston_mass: 81, offset: 0.32, phase_deg: -240}
  - {piston_mass: 81, offset: -0.32, phase_deg: -240}
  - {piston_mass: 81, offset: -0.96, phase_deg: -120}
  - {piston_mass: 81, offset: -1.6, phase_deg: 0}
mounts:
  symmetric:
    half_length: 1.8
    half_width: 0.72
    height: 1.2
    stiffness: {x: 2060000.0, y: 2060000.0, z: 2060000.0}
    damping: {x: 20000.0, y: 20000.0, z: 20000.0}
analysis: {kind: response, speed_hz: 10.0, method: collocation, intervals: 64, degree: 4, scheme: legendre}
