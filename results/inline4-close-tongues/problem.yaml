# An inline four-cylinder engine whose combination tongues lie close together: the
# bundled inline4-sweep engine with a heavy, asymmetric crank and flywheel (principal
# moments 1.0, 1.6 and 0.65 kg m^2: they satisfy the triangle inequality,
# 1.0 + 0.65 >= 1.6) on four mounts of unequal rates, softer (0.35 times inline4-sweep's).
# The six rigid-body modes lie between 5.0 and 8.0 Hz, so their sum-type combination
# resonances nu_p + nu_q = 2 f crowd 5 to 8.5 Hz: nineteen tongues with peak j - 1 above
# 1e-3, up to three in one 0.25 Hz grid interval, with stable gaps between them.
# ALL VALUES ARE ILLUSTRATIVE. Frame axes: e1 along the crank, e3 up; origin at the
# frame's centre of mass.
name: inline4-close-tongues
description: Instability of an inline-4 with close combination tongues, 0.25 Hz grid refined between grid speeds
formulation: consistent
engine:
  frame:
    mass: 125.0
    inertia: [[5.8, 0.0, 0.25], [0.0, 9.6, 0.0], [0.25, 0.0, 8.9]]
  crankshaft:                                # crank with flywheel, kg and kg m^2
    mass: 14.5
    inertia: [[1.0, 0.0, 0.0], [0.0, 1.6, 0.0], [0.0, 0.0, 0.65]]
    axis_offset: [0.0, 0.02, -0.09]
  crank_radius: 0.043
  conrod_length: 0.145
  cylinders:                                 # firing order 1-3-4-2: crank throws 0, 180, 180, 0
    - {piston_mass: 0.38, offset: 0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038}
    - {piston_mass: 0.38, offset: 0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038}
    - {piston_mass: 0.38, offset: -0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038}
    - {piston_mass: 0.38, offset: -0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038}
mounts:                                      # N/m per axis, undamped
  - {position: [0.26, 0.21, 0.05], stiffness: {x: 4.2e4, y: 3.15e4, z: 7.7e4}}
  - {position: [0.26, -0.21, 0.05], stiffness: {x: 4.2e4, y: 3.15e4, z: 7.7e4}}
  - {position: [-0.30, 0.18, -0.12], stiffness: {x: 3.5e4, y: 4.9e4, z: 6.3e4}}
  - {position: [-0.30, -0.18, -0.12], stiffness: {x: 3.5e4, y: 4.9e4, z: 6.3e4}}
analysis:
  kind: sweep
  speeds_hz: {start: 5.0, stop: 8.5, step: 0.25}
  accuracy: 1.0e-8
