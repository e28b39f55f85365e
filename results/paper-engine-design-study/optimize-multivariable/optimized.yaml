# Optimised by enginemount from problem 'paper-engine-design-study-optimize-multivariable': Ipopt: Solve_Succeeded; verified: max |multiplier| = 0.995913 <= 0.999 on 9 speeds, objective by shooting within 8.8e-11, static limits and natural frequency bounds hold
# Re-run with: enginemount run optimized.yaml
name: paper-engine-design-study-optimize-multivariable-optimized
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
    half_length: 1.6922981570276205
    half_width: 0.5
    height: 0.6
    stiffness: {x: 749069.9207279795, y: 500000.0, z: 686127.7431601437}
    damping: {x: 1000, y: 1000, z: 1000}
tolerances:
- {parameter: mounts.symmetric.stiffness.*, relative: 10 %, group: rate_batch}
- {parameter: mounts.symmetric.damping.*, relative: 20 %}
- {parameter: mounts.symmetric.height, absolute: 10 mm}
analysis:
  kind: optimize
  design:
  - {parameter: mounts.symmetric.stiffness.x, lower: 500000.0, upper: 6000000.0, start: 749069.9207279795}
  - {parameter: mounts.symmetric.stiffness.y, lower: 500000.0, upper: 6000000.0, start: 500000.0}
  - {parameter: mounts.symmetric.stiffness.z, lower: 500000.0, upper: 6000000.0, start: 686127.7431601437}
  - {parameter: mounts.symmetric.half_length, lower: 1.2, upper: 2.2, start: 1.6922981570276205}
  - {parameter: mounts.symmetric.half_width, lower: 0.5, upper: 0.9, start: 0.5}
  - {parameter: mounts.symmetric.height, lower: 0.6, upper: 1.4, start: 0.6}
  speeds_hz: [5.4, 5.6, 5.8]
  objective: total_mean_square
  rho_max: 0.999
  max_static_deflection: 0.06
  natural_frequencies_hz: {max: 3.82}
  intervals: 16
  degree: 4
  max_iter: 60
