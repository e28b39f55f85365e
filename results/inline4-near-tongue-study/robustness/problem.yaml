# analysis 'robustness' of study 'inline4-near-tongue-study' (analyses[0]), as a file of its own (results/inline4-near-tongue-study-robustness/)
name: inline4-near-tongue-study-robustness
description: An inline-4 run just above a tongue - the Monte Carlo of its instability with its mount rates,
  positions and frame mass within their tolerances, and the exact derivatives and elasticities of j, the
  modes, the static deflections and the forces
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
    - [1.0, 0.0, 0.0]
    - [0.0, 1.6, 0.0]
    - [0.0, 0.0, 0.65]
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
  stiffness: {x: 42000.0, y: 31500.0, z: 77000.0}
  damping: {x: 20.0, y: 20.0, z: 20.0}
- position: [0.26, -0.21, 0.05]
  stiffness: {x: 42000.0, y: 31500.0, z: 77000.0}
  damping: {x: 20.0, y: 20.0, z: 20.0}
- position: [-0.3, 0.18, -0.12]
  stiffness: {x: 35000.0, y: 49000.0, z: 63000.0}
  damping: {x: 20.0, y: 20.0, z: 20.0}
- position: [-0.3, -0.18, -0.12]
  stiffness: {x: 35000.0, y: 49000.0, z: 63000.0}
  damping: {x: 20.0, y: 20.0, z: 20.0}
load_cases:
- {name: gravity}
- {name: full_load, drive_torque_Nm: 150.0}
tolerances:
- parameter: ['mounts[0].stiffness.*', 'mounts[1].stiffness.*']
  relative: 5 %
  group: front_batch
- parameter: ['mounts[2].stiffness.*', 'mounts[3].stiffness.*']
  relative: 5 %
  group: rear_batch
- {parameter: 'mounts[*].position.z', absolute: 2 mm}
- {parameter: engine.frame.mass, relative: 2 %, distribution: normal}
analysis:
  kind: robustness
  speeds_hz: {start: 8.25, stop: 8.985, step: 0.015}
  samples: 512
  seed: 1
