# analysis 'static' of study 'single-cylinder-study' (analyses[1]), as a file of its own (results/single-cylinder-study-static/)
name: single-cylinder-study-static
description: 'Illustrative single-cylinder engine: modes, static load, free forces by order, time-varying
  against constant model'
formulation: consistent
engine:
  frame:
    mass: 24.0
    inertia:
    - [0.3, 0.0, 0.0]
    - [0.0, 0.42, 0.0]
    - [0.0, 0.0, 0.36]
  crankshaft:
    mass: 6.0
    inertia:
    - [0.03, 0.0, 0.0]
    - [0.0, 0.06, 0.0]
    - [0.0, 0.0, 0.035]
    axis_offset: [0.0, 0.0, -0.06]
    unbalance_radius: 0.004
  crank_radius: 0.04
  conrod_length: 0.13
  cylinders:
  - {piston_mass: 0.8, offset: 0.0, phase_deg: 0, conrod_mass: 0.5, conrod_cg: 0.035}
mounts:
- position: [0.12, 0.1, -0.12]
  stiffness: {x: 25000.0, y: 25000.0, z: 40000.0}
  damping: {x: 40, y: 40, z: 60}
- position: [0.12, -0.1, -0.12]
  stiffness: {x: 25000.0, y: 25000.0, z: 40000.0}
  damping: {x: 40, y: 40, z: 60}
- position: [-0.12, 0.1, -0.12]
  stiffness: {x: 25000.0, y: 25000.0, z: 40000.0}
  damping: {x: 40, y: 40, z: 60}
- position: [-0.12, -0.1, -0.12]
  stiffness: {x: 25000.0, y: 25000.0, z: 40000.0}
  damping: {x: 40, y: 40, z: 60}
load_cases:
- {name: gravity, gravity: true}
analysis: {kind: static}
