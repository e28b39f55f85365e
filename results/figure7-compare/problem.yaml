# Figure 7's sweep with both formulations (see docs/formulations.md).
# Paper, Figure 7: instability factor j over 0.025..10 Hz in steps of 0.025 Hz for the
# crank asymmetry eps = (JB0_22 - JB0_33) / JB0_22 = 0, 1/5, 1/3 (JB0_22 = 8500 kg m^2 fixed).
# All inputs from Table 1; the paper's grid starts at 0 Hz, where the period is infinite,
# so ours starts at the first step. eps = 1/5 and 1/3 give JB0 principal moments that break
# the triangle inequality (300 + 6800 < 8500): run as given, flagged below.
name: figure7-compare
description: Figure 7 computed with the paper and the consistent formulation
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
  kind: sweep
  formulations: [paper, consistent]
  speeds_hz: {start: 0.025, stop: 10.0, step: 0.025}
  accuracy: 1.0e-6                 # on each multiplier, absolute
  series:
    - {label: "eps = 0", set: {engine.crankshaft.inertia.zz: 8500}}
    - {label: "eps = 1/5", set: {engine.crankshaft.inertia.zz: 6800}}
    - {label: "eps = 1/3", set: {engine.crankshaft.inertia.zz: 5666.666667}}  # 8500 * 2/3
