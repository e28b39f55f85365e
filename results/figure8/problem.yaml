# Paper, Figure 8: phi3 (q6) of the unbounded homogeneous solution at the paper's maximum of
# Figure 7 (5.4836 Hz, eps = 1/3), from zero initial conditions except q6'(0) = 1 rad/s.
# Inputs from Table 1 and the paper's text; the duration (3 s) is our choice, the paper does
# not state it.
name: figure8
description: Homogeneous response phi3(t) at 5.4836 Hz, eps = 1/3 (paper Figure 8)
formulation: paper
engine:
  frame:                                                   # body A
    mass: 12200                                            # mA, kg
    inertia: [[12000, 0, 0], [0, 17100, 0], [0, 0, 17100]] # JA, kg m^2
  crankshaft:                                              # body B
    mass: 4100                                             # mB, kg
    inertia: [[300, 0, 0], [0, 8500, 0], [0, 0, 5666.666667]]  # JB0, kg m^2, eps = 1/3
    allow_nonphysical_inertia: true                        # the paper's value breaks I1 + I3 >= I2
    axis_offset: [0, 0, 0]                                 # s1, s2, s3, m
    unbalance_radius: 0.0                                  # r, m (not given; no effect here)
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
    damping: {x: 0, y: 0, z: 0}                            # C = 0, N s/m
analysis:
  kind: time_history
  speed_hz: 5.4836
  initial:
    q: [0, 0, 0, 0, 0, 0]            # m, m, m, rad, rad, rad
    qdot: [0, 0, 0, 0, 0, 1]         # m/s, m/s, m/s, rad/s, rad/s, rad/s
  duration_s: 3.0
