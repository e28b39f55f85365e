# Optimised by enginemount from problem 'paper-engine-design-study-optimize': Ipopt: Solve_Succeeded; verified: max |multiplier| = 0.998930 <= 0.999 on 21 speeds, objective by shooting within 1.3e-10, static limits hold
# Re-run with: enginemount run optimized.yaml
name: paper-engine-design-study-optimize-optimized
description: 'Paper engine (eps = 1/3), lightly damped mounts, out of parametric resonance with least
  transmitted force: stiffness and damping, stiffness per axis and positions, and robust to mount tolerances'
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
    - [0, 0, 5666.667]
    allow_nonphysical_inertia: true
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
    stiffness: {x: 2060000.0, y: 500000.0, z: 1372255.4863064154}
    damping: {x: 1000, y: 138.71934186013456, z: 327.6983311335281}
tolerances:
- {parameter: mounts.symmetric.stiffness.*, relative: 10 %, group: rate_batch}
- {parameter: mounts.symmetric.damping.*, relative: 20 %}
- {parameter: mounts.symmetric.height, absolute: 10 mm}
analysis:
  kind: optimize
  design:
  - {parameter: mounts.symmetric.stiffness.z, lower: 500000.0, upper: 6000000.0, start: 1372255.4863064154}
  - {parameter: mounts.symmetric.stiffness.y, lower: 500000.0, upper: 6000000.0, start: 500000.0}
  - {parameter: mounts.symmetric.damping.z, lower: 100, upper: 20000.0, start: 327.6983311335281}
  - {parameter: mounts.symmetric.damping.y, lower: 100, upper: 20000.0, start: 138.71934186013456}
  speeds_hz: {start: 5.4, stop: 5.9, step: 0.1}
  objective: total_mean_square
  moment_length: 1.0
  rho_max: 0.999
  static_limits:
  - load_case: gravity
    max_deflection: {z: 0.03}
  lti_presolve: true
  intervals: 16
  degree: 4
  max_iter: 60
