# A multi-variable mount design for the same engine and inputs as optimize-paper-engine.yaml
# (ILLUSTRATIVE unbalance 1 mm and damping 1000 N s/m): stiffness per axis plus the mount
# positions (A2, A1, H of the symmetric layout), with a bound on the static deflection and
# all natural frequencies of the time-averaged system below the lowest speed / sqrt(2).
name: optimize-multivariable
description: Paper engine (eps = 1/3), stiffness per axis and mount positions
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
analysis:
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
