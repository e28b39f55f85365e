# The full-load variant of problems/inline4-optimize.yaml that stalled Ipopt before the merged
# mode fractions and the L-BFGS memory of one pair per variable (docs/optimisation.md, "A
# 24-variable design"): the same problem plus a 250 N m full-load case with per-mount
# deflection limits and a 0.9 bounce fraction. Kept here, not under problems/, to reproduce
# that section's table: enginemount run benchmarks/inline4-optimize-full-load.yaml --out DIR
#
# Mount design at real scale: the physical inline-4 of inline4-sweep.yaml on four individual
# mounts, with stiffness and damping per mount and axis free (24 design variables), eight
# operating speeds (540-960 rpm) that cross its parametric resonances, a static-deflection
# limit under gravity and under full-load drive torque, and a frequency window for a
# decoupled bounce mode. The start is the sweep problem's mounts with almost no damping (1 N s/m per
# axis): unstable inside the narrow tongues between 9 and 15 Hz and at |multiplier| > 0.999
# everywhere. ALL VALUES ARE ILLUSTRATIVE (see inline4-sweep.yaml).
name: inline4-optimize-full-load
description: Inline-4 on four mounts, 24 design variables (stiffness and damping per mount and axis), stable over 9-16 Hz with least transmitted force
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
  - {position: [0.26, 0.21, 0.05], stiffness: {x: 1.2e5, y: 0.9e5, z: 2.2e5}, damping: {x: 1.0, y: 1.0, z: 1.0}}
  - {position: [0.26, -0.21, 0.05], stiffness: {x: 1.2e5, y: 0.9e5, z: 2.2e5}, damping: {x: 1.0, y: 1.0, z: 1.0}}
  - {position: [-0.3, 0.18, -0.12], stiffness: {x: 1.0e5, y: 1.4e5, z: 1.8e5}, damping: {x: 1.0, y: 1.0, z: 1.0}}
  - {position: [-0.3, -0.18, -0.12], stiffness: {x: 1.0e5, y: 1.4e5, z: 1.8e5}, damping: {x: 1.0, y: 1.0, z: 1.0}}
analysis:
  kind: optimize
  design:
    - {parameter: "mounts[0].stiffness.x", lower: 5.0e4, upper: 5.0e5, start: 1.2e5}
    - {parameter: "mounts[0].stiffness.y", lower: 5.0e4, upper: 5.0e5, start: 0.9e5}
    - {parameter: "mounts[0].stiffness.z", lower: 5.0e4, upper: 5.0e5, start: 2.2e5}
    - {parameter: "mounts[0].damping.x", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[0].damping.y", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[0].damping.z", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[1].stiffness.x", lower: 5.0e4, upper: 5.0e5, start: 1.2e5}
    - {parameter: "mounts[1].stiffness.y", lower: 5.0e4, upper: 5.0e5, start: 0.9e5}
    - {parameter: "mounts[1].stiffness.z", lower: 5.0e4, upper: 5.0e5, start: 2.2e5}
    - {parameter: "mounts[1].damping.x", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[1].damping.y", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[1].damping.z", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[2].stiffness.x", lower: 5.0e4, upper: 5.0e5, start: 1.0e5}
    - {parameter: "mounts[2].stiffness.y", lower: 5.0e4, upper: 5.0e5, start: 1.4e5}
    - {parameter: "mounts[2].stiffness.z", lower: 5.0e4, upper: 5.0e5, start: 1.8e5}
    - {parameter: "mounts[2].damping.x", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[2].damping.y", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[2].damping.z", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[3].stiffness.x", lower: 5.0e4, upper: 5.0e5, start: 1.0e5}
    - {parameter: "mounts[3].stiffness.y", lower: 5.0e4, upper: 5.0e5, start: 1.4e5}
    - {parameter: "mounts[3].stiffness.z", lower: 5.0e4, upper: 5.0e5, start: 1.8e5}
    - {parameter: "mounts[3].damping.x", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[3].damping.y", lower: 0.5, upper: 3000, start: 1.0}
    - {parameter: "mounts[3].damping.z", lower: 0.5, upper: 3000, start: 1.0}
  speeds_hz: {start: 9.0, stop: 16.0, step: 1.0}   # 8 speeds, Hz
  objective: total_mean_square
  moment_length: 0.3                 # m: moments weighted as forces at 0.3 m
  rho_max: 0.999
  load_cases:
    - {name: full load, drive_torque_Nm: 250}
  static_limits:
    - {load_case: gravity, max_deflection: {z: 0.004}}          # m, every mount
    - {load_case: full load, max_deflection: {x: 0.004, y: 0.004, z: 0.006}}
  modes:                              # the bounce mode below 11 Hz and decoupled
    - {mode: bounce, min_hz: 5.0, max_hz: 11.0, min_energy_fraction: 0.9}
  intervals: 16
  degree: 4
  max_iter: 150
