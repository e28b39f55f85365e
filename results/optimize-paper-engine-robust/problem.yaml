# Robust variant of optimize-paper-engine.yaml (issue 25 item 4): the same engine, design
# and constraints, with the rates of the four mounts one batch (+-10 %, uniform: the
# whole set stiff or soft together), each mount's damping +-20 % on its own, and the mount
# height +-10 mm. analysis.robust asks that the stability bound rho_max and the static
# limit hold with a probability of a violation of at most 1 % over these tolerances
# (scenarios with an exchange loop, docs/robustness.md). The summary's robust section
# compares the Monte Carlo of the robust optimum with that of the nominal one.
# ALL VALUES ARE ILLUSTRATIVE (see optimize-paper-engine.yaml).
name: optimize-paper-engine-robust
description: Paper engine, least transmitted force with stability and the static limit held across mount tolerances
formulation: consistent
engine:
  frame:
    mass: 12200
    inertia: [[12000, 0, 0], [0, 17100, 0], [0, 0, 17100]]
  crankshaft:
    mass: 4100
    inertia: [[300, 0, 0], [0, 8500, 0], [0, 0, 5666.667]]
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
    stiffness: {x: 2.06e+6, y: 2.06e+6, z: 2.06e+6}
    damping: {x: 1000, y: 1000, z: 1000}
tolerances:
  - {parameter: "mounts.symmetric.stiffness.*", relative: "10 %", group: rate_batch}
  - {parameter: "mounts.symmetric.damping.*", relative: "20 %"}
  - {parameter: mounts.symmetric.height, absolute: "10 mm"}
analysis:
  kind: optimize
  design:
    - {parameter: mounts.symmetric.stiffness.z, lower: 5.0e+5, upper: 6.0e+6, start: 2.06e+6}
    - {parameter: mounts.symmetric.stiffness.y, lower: 5.0e+5, upper: 6.0e+6, start: 2.06e+6}
    - {parameter: mounts.symmetric.damping.z, lower: 100, upper: 2.0e+4, start: 1000}
    - {parameter: mounts.symmetric.damping.y, lower: 100, upper: 2.0e+4, start: 1000}
  speeds_hz: {start: 5.4, stop: 5.9, step: 0.1}
  objective: total_mean_square
  moment_length: 1.0
  rho_max: 0.999
  static_limits:
    - {load_case: gravity, max_deflection: {z: 0.03}}
  lti_presolve: true
  intervals: 16
  degree: 4
  max_iter: 60
  robust:
    probability: 0.01          # at most 1 % of the realisations may break a constraint
    objective: nominal
    samples: 1024              # the verification's Monte Carlo, per design
    exchange_samples: 256
