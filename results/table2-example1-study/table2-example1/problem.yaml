# analysis 'table2-example1' of study 'table2-example1-study' (analyses[0]), as a file of its own (results/table2-example1-study-table2-example1/)
name: table2-example1-study-table2-example1
description: 'Table 1 engine, JB0_33 = 8500 kg m^2 (paper Table 2, first example): multipliers at 5.5
  Hz, alone and in both formulations'
formulation: paper
engine:
  frame:
    mass: 12200
    inertia:
    - [12000, 0, 0]
    - [0, 17100, 0]
    - [0, 0, 17100]
  crankshaft:
    mass: 4100
    inertia:
    - [300, 0, 0]
    - [0, 8500, 0]
    - [0, 0, 8500]
    axis_offset: [0, 0, 0]
    unbalance_radius: 0.0
    initial_angle_deg: 0
  crank_radius: 0.2286
  conrod_length: 1.162
  cylinders:
  - {piston_mass: 81, offset: 1.6, phase_deg: 0}
  - {piston_mass: 81, offset: 0.96, phase_deg: -120}
  - {piston_mass: 81, offset: 0.32, phase_deg: -240}
  - {piston_mass: 81, offset: -0.32, phase_deg: -240}
  - {piston_mass: 81, offset: -0.96, phase_deg: -120}
  - {piston_mass: 81, offset: -1.6, phase_deg: 0}
mounts:
  symmetric:
    half_length: 1.8
    half_width: 0.72
    height: 1.2
    stiffness: {x: 2060000.0, y: 2060000.0, z: 2060000.0}
    damping: {x: 0, y: 0, z: 0}
analysis: {kind: multipliers, speed_hz: 5.5, accuracy: 1.0e-09}
