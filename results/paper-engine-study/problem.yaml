# A study (docs/problem-format.md, "Studies"): the seed paper's engine of Table 2's second
# example and Figure 7, all inputs from the paper's Table 1 with JB0_33 = 5667 kg m^2
# (JB0_22/JB0_33 = 1.5), in the paper's formulation. Its principal moments (300, 5667,
# 8500 kg m^2) break the triangle inequality (300 + 5667 < 8500): no rigid body has them;
# they are run as given, for reproduction, flagged below. In one file: the paper's Table 2
# (second example, multipliers at 5.5 Hz) alone and in both formulations
# (docs/formulations.md), the rigid-body modes, free forces by order, and the paper's
# Figure 7: the instability factor j over 0.025..10 Hz in steps of 0.025 Hz for the crank
# asymmetry eps = (JB0_22 - JB0_33) / JB0_22 = 0, 1/5, 1/3 (JB0_22 = 8500 kg m^2 fixed;
# the paper's grid starts at 0 Hz, where the period is infinite, so ours starts at the
# first step), alone and in both formulations. Table 2's first example (JB0_33 = 8500) and
# Figure 8 (JB0_33 = 8500 * 2/3 exactly) are other engines: table2-example1-study.yaml,
# figure8.yaml.
# Run: enginemount run problems/paper-engine-study.yaml (results/paper-engine-study/<analysis>/);
# one analysis: enginemount run problems/paper-engine-study.yaml --only table2-example2
name: paper-engine-study
description: "The paper's engine (Table 1 with JB0_33 = 5667 kg m^2): Table 2's second example, alone and in both formulations, modes, free forces, Figure 7's instability factor over speed, alone and in both formulations"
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
analyses:
  - name: table2-example2                                  # paper Table 2, second example
    kind: multipliers
    speed_hz: 5.5
    accuracy: 1.0e-9
  - name: table2-example2-compare                          # the same, both formulations
    kind: multipliers
    formulations: [paper, consistent]
    speed_hz: 5.5
    accuracy: 1.0e-9
  - name: modes
    kind: modes
  - name: balance
    kind: balance
    speed_hz: 5.5
    orders: 4
  - name: figure7                                          # paper Figure 7
    kind: sweep
    speeds_hz: {start: 0.025, stop: 10.0, step: 0.025}
    accuracy: 1.0e-6                                       # on each multiplier, absolute
    series:
      - {label: "eps = 0", set: {engine.crankshaft.inertia.zz: 8500}}
      - {label: "eps = 1/5", set: {engine.crankshaft.inertia.zz: 6800}}
      - {label: "eps = 1/3", set: {engine.crankshaft.inertia.zz: 5666.666667}}  # 8500 * 2/3
  - name: figure7-compare                                  # the same, both formulations
    kind: sweep
    formulations: [paper, consistent]
    speeds_hz: {start: 0.025, stop: 10.0, step: 0.025}
    accuracy: 1.0e-6
    series:
      - {label: "eps = 0", set: {engine.crankshaft.inertia.zz: 8500}}
      - {label: "eps = 1/5", set: {engine.crankshaft.inertia.zz: 6800}}
      - {label: "eps = 1/3", set: {engine.crankshaft.inertia.zz: 5666.666667}}  # 8500 * 2/3
