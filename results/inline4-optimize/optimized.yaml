# Optimised by enginemount from problem 'inline4-optimize': Ipopt: Solve_Succeeded; verified: max |multiplier| = 0.998924 <= 0.999 on 29 speeds, objective by shooting within 2.6e-08, static limits and mode windows hold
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
  stiffness: {x: 50000.017923001076, y: 50000.00139056013, z: 95154.411148243}
  damping: {x: 2999.9989053411073, y: 2.457613780550223, z: 0.5071572110493597}
- position: [0.26, -0.21, 0.05]
  stiffness: {x: 50000.01761278628, y: 50000.00139056013, z: 92855.98876056714}
  damping: {x: 2999.9988588311953, y: 2.4576137805502354, z: 2.169251013326497}
- position: [-0.3, 0.18, -0.12]
  stiffness: {x: 50000.02468072838, y: 50000.0, z: 82596.55187590078}
  damping: {x: 2999.9984816378087, y: 0.5000747719234511, z: 0.5513911108940146}
- position: [-0.3, -0.18, -0.12]
  stiffness: {x: 50000.02410598774, y: 50000.0, z: 80345.79471194565}
  damping: {x: 2999.9983771582865, y: 0.5000747718440322, z: 1.710862792912274}
analysis:
  kind: optimize
  design:
  - {parameter: 'mounts[0].stiffness.x', lower: 50000.0, upper: 500000.0, start: 50000.017923001076}
  - {parameter: 'mounts[0].stiffness.y', lower: 50000.0, upper: 500000.0, start: 50000.00139056013}
  - {parameter: 'mounts[0].stiffness.z', lower: 50000.0, upper: 500000.0, start: 95154.411148243}
  - {parameter: 'mounts[0].damping.x', lower: 0.5, upper: 3000, start: 2999.9989053411073}
  - {parameter: 'mounts[0].damping.y', lower: 0.5, upper: 3000, start: 2.457613780550223}
  - {parameter: 'mounts[0].damping.z', lower: 0.5, upper: 3000, start: 0.5071572110493597}
  - {parameter: 'mounts[1].stiffness.x', lower: 50000.0, upper: 500000.0, start: 50000.01761278628}
  - {parameter: 'mounts[1].stiffness.y', lower: 50000.0, upper: 500000.0, start: 50000.00139056013}
  - {parameter: 'mounts[1].stiffness.z', lower: 50000.0, upper: 500000.0, start: 92855.98876056714}
  - {parameter: 'mounts[1].damping.x', lower: 0.5, upper: 3000, start: 2999.9988588311953}
  - {parameter: 'mounts[1].damping.y', lower: 0.5, upper: 3000, start: 2.4576137805502354}
  - {parameter: 'mounts[1].damping.z', lower: 0.5, upper: 3000, start: 2.169251013326497}
  - {parameter: 'mounts[2].stiffness.x', lower: 50000.0, upper: 500000.0, start: 50000.02468072838}
  - {parameter: 'mounts[2].stiffness.y', lower: 50000.0, upper: 500000.0, start: 50000.0}
  - {parameter: 'mounts[2].stiffness.z', lower: 50000.0, upper: 500000.0, start: 82596.55187590078}
  - {parameter: 'mounts[2].damping.x', lower: 0.5, upper: 3000, start: 2999.9984816378087}
  - {parameter: 'mounts[2].damping.y', lower: 0.5, upper: 3000, start: 0.5000747719234511}
  - {parameter: 'mounts[2].damping.z', lower: 0.5, upper: 3000, start: 0.5513911108940146}
  - {parameter: 'mounts[3].stiffness.x', lower: 50000.0, upper: 500000.0, start: 50000.02410598774}
  - {parameter: 'mounts[3].stiffness.y', lower: 50000.0, upper: 500000.0, start: 50000.0}
  - {parameter: 'mounts[3].stiffness.z', lower: 50000.0, upper: 500000.0, start: 80345.79471194565}
  - {parameter: 'mounts[3].damping.x', lower: 0.5, upper: 3000, start: 2999.9983771582865}
  - {parameter: 'mounts[3].damping.y', lower: 0.5, upper: 3000, start: 0.5000747718440322}
  - {parameter: 'mounts[3].damping.z', lower: 0.5, upper: 3000, start: 1.710862792912274}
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
