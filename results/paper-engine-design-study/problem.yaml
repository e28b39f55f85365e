# A study (docs/problem-format.md, "Studies"): mount design for the paper's engine with the
# asymmetric crankshaft (eps = 1/3), in the consistent formulation. Inputs from Table 1
# except two ILLUSTRATIVE ones: an unbalance radius of 1 mm and dashpots of 1000 N s/m per
# axis and mount (light damping). With these, the starting design (the paper's mounts) is
# parametrically unstable between about 5.58 and 5.65 Hz, inside the operating range
# 5.4-5.9 Hz. In one file, three designs that minimise the mean-square total force and
# moment transmitted to the ground, keeping every multiplier below rho_max = 0.999:
# - optimize: the mounts' vertical and lateral stiffness and their damping, with a bound on
#   the static deflection under gravity;
# - optimize-multivariable: stiffness per axis plus the mount positions (A2, A1, H of the
#   symmetric layout), with a bound on the static deflection and all natural frequencies
#   of the time-averaged system below the lowest speed / sqrt(2);
# - optimize-robust (issue 25 item 4): optimize's design and constraints, held with a
#   probability of a violation of at most 1 % over the production tolerances below
#   (scenarios with an exchange loop, docs/robustness.md); its summary's robust section
#   compares the Monte Carlo of the robust optimum with that of the nominal one.
# The tolerances: the rates of the four mounts one batch (+-10 %, uniform: the whole set
# stiff or soft together), each mount's damping +-20 % on its own, and the mount height
# +-10 mm. Only optimize-robust reads them (an optimisation without `robust` does not).
# Run: enginemount run problems/paper-engine-design-study.yaml (results/paper-engine-design-study/<analysis>/,
# several minutes); one analysis: enginemount run problems/paper-engine-design-study.yaml --only optimize
name: paper-engine-design-study
description: "Paper engine (eps = 1/3), lightly damped mounts, out of parametric resonance with least transmitted force: stiffness and damping, stiffness per axis and positions, and robust to mount tolerances"
formulation: consistent
engine:
  frame:                                                   # body A
    mass: 12200                                            # mA, kg
    inertia: [[12000, 0, 0], [0, 17100, 0], [0, 0, 17100]] # JA, kg m^2
  crankshaft:                                              # body B
    mass: 4100                                             # mB, kg
    inertia: [[300, 0, 0], [0, 8500, 0], [0, 0, 5666.667]]  # JB0, kg m^2, eps = 1/3
    allow_nonphysical_inertia: true                        # the paper's value breaks I1 + I3 >= I2
    axis_offset: [0, 0, 0]                                 # s1, s2, s3, m
    unbalance_radius: 0.001                                # r, m: ILLUSTRATIVE (the paper gives none)
    initial_angle_deg: 0                                   # phi0, deg
  crank_radius: 0.2286                                     # l, m
  conrod_length: 1.162                                     # l2, m
  cylinders:                                               # mp_i (kg), f_i (m), gamma_p0_i (deg)
    - {piston_mass: 81, offset: 1.6, phase_deg: 0}
    - {piston_mass: 81, offset: 0.96, phase_deg: -120}
    - {piston_mass: 81, offset: 0.32, phase_deg: -240}
    - {piston_mass: 81, offset: -0.32, phase_deg: -240}
    - {piston_mass: 81, offset: -0.96, phase_deg: -120}
    - {piston_mass: 81, offset: -1.6, phase_deg: 0}
mounts:
  symmetric:                                               # eq 22 layout, mounts at (+-A2, +-A1, -H)
    half_length: 1.8                                       # A2, m
    half_width: 0.72                                       # A1, m
    height: 1.2                                            # H, m
    stiffness: {x: 2.06e6, y: 2.06e6, z: 2.06e6}           # k3, k2, k1, N/m
    damping: {x: 1000, y: 1000, z: 1000}                   # N s/m per mount: ILLUSTRATIVE (paper: C = 0)
tolerances:                                                # read by optimize-robust only
  - {parameter: "mounts.symmetric.stiffness.*", relative: "10 %", group: rate_batch}
  - {parameter: "mounts.symmetric.damping.*", relative: "20 %"}
  - {parameter: mounts.symmetric.height, absolute: "10 mm"}
analyses:
  - name: optimize                                         # stiffness and damping
    kind: optimize
    design:
      - {parameter: mounts.symmetric.stiffness.z, lower: 5.0e5, upper: 6.0e6, start: 2.06e6}   # k1, N/m
      - {parameter: mounts.symmetric.stiffness.y, lower: 5.0e5, upper: 6.0e6, start: 2.06e6}   # k2, N/m
      - {parameter: mounts.symmetric.damping.z, lower: 100, upper: 2.0e4, start: 1000}         # N s/m
      - {parameter: mounts.symmetric.damping.y, lower: 100, upper: 2.0e4, start: 1000}         # N s/m
    speeds_hz: {start: 5.4, stop: 5.9, step: 0.1}
    objective: total_mean_square
    moment_length: 1.0
    rho_max: 0.999
    static_limits:
      - {load_case: gravity, max_deflection: {z: 0.03}}   # m, every mount
    lti_presolve: true     # start from the constant-M optimum: the start sits inside a tongue
    intervals: 16
    degree: 4
    max_iter: 60
  - name: optimize-multivariable                           # stiffness per axis and positions
    kind: optimize
    design:
      - {parameter: mounts.symmetric.stiffness.x, lower: 5.0e5, upper: 6.0e6, start: 2.06e6}   # k3
      - {parameter: mounts.symmetric.stiffness.y, lower: 5.0e5, upper: 6.0e6, start: 2.06e6}   # k2
      - {parameter: mounts.symmetric.stiffness.z, lower: 5.0e5, upper: 6.0e6, start: 2.06e6}   # k1
      - {parameter: mounts.symmetric.half_length, lower: 1.2, upper: 2.2, start: 1.8}           # A2, m
      - {parameter: mounts.symmetric.half_width, lower: 0.5, upper: 0.9, start: 0.72}           # A1, m
      - {parameter: mounts.symmetric.height, lower: 0.6, upper: 1.4, start: 1.2}                # H, m
    speeds_hz: [5.4, 5.6, 5.8]
    objective: total_mean_square
    rho_max: 0.999
    max_static_deflection: 0.06      # m, every mount, under gravity
    natural_frequencies_hz: {max: 3.82}   # isolation: all below 5.4 Hz / sqrt(2)
    intervals: 16
    degree: 4
    max_iter: 60
  - name: optimize-robust                                  # optimize, robust to the tolerances
    kind: optimize
    design:
      - {parameter: mounts.symmetric.stiffness.z, lower: 5.0e5, upper: 6.0e6, start: 2.06e6}   # k1, N/m
      - {parameter: mounts.symmetric.stiffness.y, lower: 5.0e5, upper: 6.0e6, start: 2.06e6}   # k2, N/m
      - {parameter: mounts.symmetric.damping.z, lower: 100, upper: 2.0e4, start: 1000}         # N s/m
      - {parameter: mounts.symmetric.damping.y, lower: 100, upper: 2.0e4, start: 1000}         # N s/m
    speeds_hz: {start: 5.4, stop: 5.9, step: 0.1}
    objective: total_mean_square
    moment_length: 1.0
    rho_max: 0.999
    static_limits:
      - {load_case: gravity, max_deflection: {z: 0.03}}   # m, every mount
    lti_presolve: true
    intervals: 16
    degree: 4
    max_iter: 60
    robust:
      probability: 0.01          # at most 1 % of the realisations may break a constraint
      objective: nominal
      samples: 1024              # the verification's Monte Carlo, per design
      exchange_samples: 256
