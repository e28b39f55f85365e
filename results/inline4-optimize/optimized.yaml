# Optimised by enginemount from problem 'inline4-optimize': Ipopt: Solve_Succeeded; verified: max |multiplier| = 0.998930 <= 0.999 on 29 speeds, objective by shooting within 2.5e-08
# Re-run with: enginemount run optimized.yaml
name: inline4-optimize-optimized
description: Inline-4 on four mounts, 24 design variables (stiffness and damping per mount and axis),
  stable over 9-16 Hz with least transmitted force
formulation: consistent
engine:
  frame:
    mass: 125.0
    inertia:
    - [5.8, 0.0, 0.25]
    - [0.0, 9.6, 0.0]
    - [0.25, 0.0, 8.9]
  crankshaft:
    mass: 14.5
    inertia:
    - [0.03, 0.0, 0.0]
    - [0.0, 0.262, 0.0]
    - [0.0, 0.0, 0.255]
    axis_offset: [0.0, 0.02, -0.09]
  crank_radius: 0.043
  conrod_length: 0.145
  cylinders:
  - {piston_mass: 0.38, offset: 0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038}
  - {piston_mass: 0.38, offset: 0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038}
  - {piston_mass: 0.38, offset: -0.045, phase_deg: 180, conrod_mass: 0.52, conrod_cg: 0.038}
  - {piston_mass: 0.38, offset: -0.135, phase_deg: 0, conrod_mass: 0.52, conrod_cg: 0.038}
mounts:
- position: [0.26, 0.21, 0.05]
  stiffness: {x: 50000.014104952636, y: 50000.00112715715, z: 95179.15760500515}
  damping: {x: 27.343658326201446, y: 2.454510947933577, z: 0.6899149697249773}
- position: [0.26, -0.21, 0.05]
  stiffness: {x: 50000.01360027521, y: 50000.00112715715, z: 92831.24230365234}
  damping: {x: 26.653725542314533, y: 2.454510947933577, z: 1.9434275182136187}
- position: [-0.3, 0.18, -0.12]
  stiffness: {x: 50000.019498345246, y: 50000.0, z: 82567.68100986943}
  damping: {x: 34.80888804147008, y: 1.9444228413834614, z: 0.7280086485103515}
- position: [-0.3, -0.18, -0.12]
  stiffness: {x: 50000.01863296519, y: 50000.0, z: 80374.66557818284}
  damping: {x: 16.632397236431174, y: 1.9444228413832725, z: 1.5398650567481993}
analysis:
  kind: optimize
  design:
  - {parameter: 'mounts[0].stiffness.x', lower: 50000.0, upper: 500000.0, start: 50000.014104952636}
  - {parameter: 'mounts[0].stiffness.y', lower: 50000.0, upper: 500000.0, start: 50000.00112715715}
  - {parameter: 'mounts[0].stiffness.z', lower: 50000.0, upper: 500000.0, start: 95179.15760500515}
  - {parameter: 'mounts[0].damping.x', lower: 0.5, upper: 3000, start: 27.343658326201446}
  - {parameter: 'mounts[0].damping.y', lower: 0.5, upper: 3000, start: 2.454510947933577}
  - {parameter: 'mounts[0].damping.z', lower: 0.5, upper: 3000, start: 0.6899149697249773}
  - {parameter: 'mounts[1].stiffness.x', lower: 50000.0, upper: 500000.0, start: 50000.01360027521}
  - {parameter: 'mounts[1].stiffness.y', lower: 50000.0, upper: 500000.0, start: 50000.00112715715}
  - {parameter: 'mounts[1].stiffness.z', lower: 50000.0, upper: 500000.0, start: 92831.24230365234}
  - {parameter: 'mounts[1].damping.x', lower: 0.5, upper: 3000, start: 26.653725542314533}
  - {parameter: 'mounts[1].damping.y', lower: 0.5, upper: 3000, start: 2.454510947933577}
  - {parameter: 'mounts[1].damping.z', lower: 0.5, upper: 3000, start: 1.9434275182136187}
  - {parameter: 'mounts[2].stiffness.x', lower: 50000.0, upper: 500000.0, start: 50000.019498345246}
  - {parameter: 'mounts[2].stiffness.y', lower: 50000.0, upper: 500000.0, start: 50000.0}
  - {parameter: 'mounts[2].stiffness.z', lower: 50000.0, upper: 500000.0, start: 82567.68100986943}
  - {parameter: 'mounts[2].damping.x', lower: 0.5, upper: 3000, start: 34.80888804147008}
  - {parameter: 'mounts[2].damping.y', lower: 0.5, upper: 3000, start: 1.9444228413834614}
  - {parameter: 'mounts[2].damping.z', lower: 0.5, upper: 3000, start: 0.7280086485103515}
  - {parameter: 'mounts[3].stiffness.x', lower: 50000.0, upper: 500000.0, start: 50000.01863296519}
  - {parameter: 'mounts[3].stiffness.y', lower: 50000.0, upper: 500000.0, start: 50000.0}
  - {parameter: 'mounts[3].stiffness.z', lower: 50000.0, upper: 500000.0, start: 80374.66557818284}
  - {parameter: 'mounts[3].damping.x', lower: 0.5, upper: 3000, start: 16.632397236431174}
  - {parameter: 'mounts[3].damping.y', lower: 0.5, upper: 3000, start: 1.9444228413832725}
  - {parameter: 'mounts[3].damping.z', lower: 0.5, upper: 3000, start: 1.5398650567481993}
  speeds_hz: {start: 9.0, stop: 16.0, step: 1.0}
  objective: total_mean_square
  moment_length: 0.3
  rho_max: 0.999
  static_limits:
  - load_case: gravity
    max_deflection: {z: 0.004}
  modes:
  - {mode: bounce, min_hz: 5.0, max_hz: 11.0, min_energy_fraction: 0.85}
  intervals: 16
  degree: 4
  max_iter: 150
