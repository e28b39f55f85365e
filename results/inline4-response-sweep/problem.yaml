# A physical inline four-cylinder engine (2.0 l passenger-car size) on four individual
# elastomer mounts (the engine of inline4-static.yaml): the forced periodic response at
# every speed from 900 to 6000 rpm, and the force each mount transmits by engine order.
# ALL VALUES ARE ILLUSTRATIVE, chosen to be plausible: every body's inertia satisfies the
# triangle inequality. The second-order roll torque of the gas forces (a four-cylinder
# fires twice per revolution) is an ILLUSTRATIVE 60 N m. Frame axes: e1 along the crank,
# e3 up; origin at the frame's centre of mass.
name: inline4-response-sweep
description: Swept forced response of the inline-4, 15-100 Hz (900-6000 rpm), each mount's force by engine order against speed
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
analysis:
  kind: response
  speeds_hz: {start: 15.0, stop: 100.0, step: 5.0}
  method: collocation
  intervals: 64
  degree: 4
  orders: 8
