# A physical inline four-cylinder engine (2.0 l passenger-car size) on four individual
# elastomer mounts, undamped here (damping set to 0) to show the narrow parametric
# resonances a 1 Hz grid steps over and the refinement finds.
# ALL VALUES ARE ILLUSTRATIVE, chosen to be plausible: every body's inertia satisfies the
# triangle inequality (unlike the paper's crank). Frame axes: e1 along the crank, e3 up;
# origin at the frame's centre of mass.
name: inline4-sweep
description: Instability factor of the inline-4 over its speed range on a coarse grid, refined between grid speeds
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
  - {position: [0.26, 0.21, 0.05], stiffness: {x: 1.2e5, y: 0.9e5, z: 2.2e5}}
  - {position: [0.26, -0.21, 0.05], stiffness: {x: 1.2e5, y: 0.9e5, z: 2.2e5}}
  - {position: [-0.30, 0.18, -0.12], stiffness: {x: 1.0e5, y: 1.4e5, z: 1.8e5}}
  - {position: [-0.30, -0.18, -0.12], stiffness: {x: 1.0e5, y: 1.4e5, z: 1.8e5}}
analysis:
  kind: sweep
  speeds_hz: {start: 5.0, stop: 40.0, step: 1.0}
  accuracy: 1.0e-8
  min_growth: 1.0e-4             # report tongues with j - 1 above 1e-4 (default 1e-3)
  refine_budget: 2000            # extra Floquet points for the refinement (default 500)
