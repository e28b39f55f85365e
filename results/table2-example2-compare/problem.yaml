# Both formulations on the same inputs (see docs/formulations.md).
# Paper, Table 2, second example: as the first, but JB0_33 = 5667 kg m^2 (JB0_22/JB0_33 = 1.5).
# These principal moments (300, 5667, 8500 kg m^2) break the triangle inequality
# (300 + 5667 < 8500): no rigid body has them. We run them as given, flagged below.
name: table2-example2-compare
description: Table 1 engine with JB0_33 = 5667 kg m^2 (asymmetry 1.5), multipliers at 5.5 Hz (paper Table 2, second example), paper and consistent formulations side by side
formulation: paper
engine:
  frame:                                                   # body A
    mass: 12200                                            # mA, kg
    inertia: [[12000, 0, 0], [0, 17100, 0], [0, 0, 17100]] # JA, kg m^2
  crankshaft:                                              # body B
    mass: 4100                                             # mB, kg
    inertia: [[300, 0, 0], [0, 8500, 0], [0, 0, 5667]]     # JB0, kg m^2, crank-fixed axes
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
  kind: multipliers
  formulations: [paper, consistent]
  speed_hz: 5.5
  accuracy: 1.0e-9
