# A study (docs/problem-format.md, "Studies"): a physical inline four-cylinder engine (2.0 l
# passenger-car size, four elastomer mounts with viscous damping) and all its everyday
# analyses in one file (they replace inline4-modes.yaml, inline4-static.yaml and
# inline4-response-sweep.yaml): rigid-body modes, static load cases (with a first-gear case: the mounts react the
# gearbox output torque), free forces and moments by order, parametric stability over
# speed, the swept forced response and the time-varying against the constant model.
# ALL VALUES ARE ILLUSTRATIVE, chosen to be plausible: every body's inertia satisfies the
# triangle inequality. The second-order roll torque of the gas forces is an ILLUSTRATIVE
# 60 N m. Frame axes: e1 along the crank, e3 up; origin at the frame's centre of mass.
# Run: enginemount run problems/inline4-study.yaml (results/inline4-study/<analysis>/).
name: inline4-study
description: "Inline-4 study: modes, static load cases, free forces by order, stability sweep, swept forced response, time-varying against constant model"
formulation: consistent
engine:
  frame:                                    # block, head, sump, gearbox share, kg and kg m^2
    mass: 125.0
    inertia: [[5.8, 0.0, 0.25], [0.0, 9.6, 0.0], [0.25, 0.0, 8.9]]
  crankshaft:
    mass: 14.5
    inertia: [[0.030, 0.0, 0.0], [0.0, 0.262, 0.0], [0.0, 0.0, 0.255]]
    axis_offset: [0.0, 0.02, -0.09]         # crank axis below and beside the CoM, m
  crank_radius: 0.043                        # 86 mm stroke
  conrod_length: 0.145
  cylinders:                                 # firing order 1-3-4-2: crank throws 0, 180, 180, 0
    - {piston_mass: 0.38, offset: 0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038}
    - {piston_mass: 0.38, offset: 0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038}
    - {piston_mass: 0.38, offset: -0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038}
    - {piston_mass: 0.38, offset: -0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038}
mounts:                                      # N/m and N s/m per axis
  - {position: [0.26, 0.21, 0.05], stiffness: {x: 1.2e5, y: 0.9e5, z: 2.2e5}, damping: {x: 80, y: 60, z: 150}}
  - {position: [0.26, -0.21, 0.05], stiffness: {x: 1.2e5, y: 0.9e5, z: 2.2e5}, damping: {x: 80, y: 60, z: 150}}
  - {position: [-0.30, 0.18, -0.12], stiffness: {x: 1.0e5, y: 1.4e5, z: 1.8e5}, damping: {x: 70, y: 90, z: 120}}
  - {position: [-0.30, -0.18, -0.12], stiffness: {x: 1.0e5, y: 1.4e5, z: 1.8e5}, damping: {x: 70, y: 90, z: 120}}
loads:
  - {type: moment, direction: [1, 0, 0], amplitude: 60, order: 2, phase_deg: 0}   # N m, roll
load_cases:                                  # shared by every analysis; kind: static solves them
  - {name: gravity, gravity: true}
  - {name: full load, gravity: true, drive_torque_Nm: 200}          # peak torque, N m
  - {name: first gear full load, gravity: true, drive_torque_Nm: 200, gear_ratio: 3.6}
  - {name: braking 1 g, gravity: true, acceleration_g: [-1.0, 0, 0]}
  - {name: cornering 0.8 g, gravity: true, acceleration_g: [0, 0.8, 0]}
analyses:
  - name: modes
    kind: modes
  - name: static
    kind: static
  - name: balance                            # free forces and moments on rigid supports
    kind: balance
    speeds_hz: {start: 1000 rpm, stop: 6000 rpm, step: 500 rpm}
    orders: 6
  - name: stability                          # parametric stability, 300-2400 rpm
    kind: sweep
    speeds_hz: {start: 5.0, stop: 40.0, step: 1.0}
  - name: response                           # 900-6000 rpm, each mount's force by order
    kind: response
    speeds_hz: {start: 15.0, stop: 100.0, step: 5.0}
    method: collocation
    intervals: 64
    degree: 4
    orders: 8
  - name: compare                            # time-varying against constant model
    kind: compare
    speeds_hz: {start: 15.0, stop: 100.0, step: 5.0}
    method: collocation
    intervals: 64
    degree: 4
    orders: 8
