# A study (docs/problem-format.md, "Studies"): a small single-cylinder engine with an
# asymmetric crank (counterweight on one side), where the time-varying parts of M and D
# are large against the frame's inertia, on soft damped mounts. In one file: rigid-body
# modes, the static load under gravity, free forces and moments by order, and the
# time-varying against the constant model over speed (the constant model drops the
# time-varying parts of M, D and K, their means over a revolution, and keeps the same
# forcing F(t); it replaces single-cylinder-compare.yaml).
# ALL VALUES ARE ILLUSTRATIVE (not from the paper): plausible for a 400 cm^3 industrial
# single.
# Run: enginemount run problems/single-cylinder-study.yaml
name: single-cylinder-study
description: "Illustrative single-cylinder engine: modes, static load, free forces by order, time-varying against constant model"
formulation: consistent
engine:
  frame:
    mass: 24.0
    inertia: [[0.30, 0.0, 0.0], [0.0, 0.42, 0.0], [0.0, 0.0, 0.36]]
  crankshaft:
    mass: 6.0
    inertia: [[0.030, 0.0, 0.0], [0.0, 0.060, 0.0], [0.0, 0.0, 0.035]]   # JB0_22/JB0_33 = 1.7
    axis_offset: [0.0, 0.0, -0.06]
    unbalance_radius: 0.004
  crank_radius: 0.04
  conrod_length: 0.13
  cylinders:
    - {piston_mass: 0.8, offset: 0.0, phase_deg: 0, conrod_mass: 0.5, conrod_cg: 0.035}
mounts:
  - {position: [0.12, 0.10, -0.12], stiffness: {x: 2.5e4, y: 2.5e4, z: 4.0e4}, damping: {x: 40, y: 40, z: 60}}
  - {position: [0.12, -0.10, -0.12], stiffness: {x: 2.5e4, y: 2.5e4, z: 4.0e4}, damping: {x: 40, y: 40, z: 60}}
  - {position: [-0.12, 0.10, -0.12], stiffness: {x: 2.5e4, y: 2.5e4, z: 4.0e4}, damping: {x: 40, y: 40, z: 60}}
  - {position: [-0.12, -0.10, -0.12], stiffness: {x: 2.5e4, y: 2.5e4, z: 4.0e4}, damping: {x: 40, y: 40, z: 60}}
load_cases:
  - {name: gravity, gravity: true}
analyses:
  - name: modes
    kind: modes
  - name: static
    kind: static
  - name: balance
    kind: balance
    speeds_hz: {start: 1000 rpm, stop: 3600 rpm, step: 200 rpm}
    orders: 4
  - name: compare
    kind: compare
    speeds_hz: {start: 5.0, stop: 60.0, step: 1.0}
    method: collocation
    intervals: 48
    degree: 4
