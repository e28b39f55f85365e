# A study (docs/problem-format.md, "Studies"): the paper's Table 1 engine (symmetric
# crank, JB0_33 = 8500 kg m^2, as Table 2's first example) with two inputs that are NOT
# from the paper, stated here: an unbalance radius r = 1 mm (mB r = 4.1 kg m) and mount
# dashpots of 2e4 N s/m per axis and mount (about 10 % of critical in heave), in the
# consistent formulation. In one file: the periodic forced response by collocation at
# 10 Hz and the mount forces it transmits, and the time-varying against the constant model
# (means of M, D, K over a revolution, same forcing) over 2-12 Hz. The same engine without
# unbalance and damping is table2-example1-study.yaml; the design studies of the paper's
# engine (eps = 1/3, lighter dashpots) are in paper-engine-design-study.yaml.
# Run: enginemount run problems/paper-engine-forced-study.yaml (results/paper-engine-forced-study/<analysis>/);
# one analysis: enginemount run problems/paper-engine-forced-study.yaml --only response
name: paper-engine-forced-study
description: "Table 1 engine with illustrative unbalance and damping: forced response at 10 Hz, time-varying against constant model 2-12 Hz"
formulation: consistent
engine:
  frame:                                                   # body A
    mass: 12200                                            # mA, kg
    inertia: [[12000, 0, 0], [0, 17100, 0], [0, 0, 17100]] # JA, kg m^2
  crankshaft:                                              # body B
    mass: 4100                                             # mB, kg
    inertia: [[300, 0, 0], [0, 8500, 0], [0, 0, 8500]]     # JB0, kg m^2, crank-fixed axes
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
    damping: {x: 2.0e4, y: 2.0e4, z: 2.0e4}                # N s/m per mount: ILLUSTRATIVE (paper: C = 0)
analyses:
  - name: response                                         # forced response at 10 Hz
    kind: response
    speed_hz: 10.0
    method: collocation
    intervals: 64
    degree: 4
    scheme: legendre
  - name: compare                                          # time-varying against constant model
    kind: compare
    speeds_hz: {start: 2.0, stop: 12.0, step: 0.5}
    method: collocation
    intervals: 64
    degree: 4
    scheme: legendre
