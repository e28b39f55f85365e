# A study (docs/problem-format.md, "Studies"): the seed paper's Table 2, first example: the
# Table 1 engine with a symmetric crankshaft (JB0_22 = JB0_33 = 8500 kg m^2), no damping,
# in the paper's formulation; all inputs from Table 1. In one file: the multipliers at
# 5.5 Hz alone and in both formulations (docs/formulations.md). Table 2's second example
# (JB0_33 = 5667 kg m^2) is another engine: paper-engine-study.yaml.
# Run: enginemount run problems/table2-example1-study.yaml (results/table2-example1-study/<analysis>/);
# one analysis: enginemount run problems/table2-example1-study.yaml --only table2-example1
name: table2-example1-study
description: "Table 1 engine, JB0_33 = 8500 kg m^2 (paper Table 2, first example): multipliers at 5.5 Hz, alone and in both formulations"
formulation: paper
engine:
  frame:                                                   # body A
    mass: 12200                                            # mA, kg
    inertia: [[12000, 0, 0], [0, 17100, 0], [0, 0, 17100]] # JA, kg m^2
  crankshaft:                                              # body B
    mass: 4100                                             # mB, kg
    inertia: [[300, 0, 0], [0, 8500, 0], [0, 0, 8500]]     # JB0, kg m^2, crank-fixed axes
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
analyses:
  - name: table2-example1                                  # paper Table 2, first example
    kind: multipliers
    speed_hz: 5.5
    accuracy: 1.0e-9
  - name: table2-example1-compare                          # the same, both formulations
    kind: multipliers
    formulations: [paper, consistent]
    speed_hz: 5.5
    accuracy: 1.0e-9
