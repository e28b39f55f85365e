# The inline-4 of inline4-close-tongues.yaml (heavy, asymmetric crank and flywheel on
# soft mounts of unequal rates) with light damping (20 N s/m per axis): nominally its
# last combination tongue lies at 8.06 to 8.21 Hz, just below the operating range
# 8.25 to 9.0 Hz studied here. Rubber rates vary by batch and with temperature, so the
# question is how often the tongue moves into that range.
# ALL VALUES ARE ILLUSTRATIVE. Frame axes: e1 along the crank, e3 up; origin at the
# frame's centre of mass.
name: inline4-near-tongue-study
description: An inline-4 run just above a tongue - the Monte Carlo of its instability with its mount rates, positions and frame mass within their tolerances, and the exact derivatives and elasticities of j, the modes, the static deflections and the forces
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
mounts:                                      # N/m and N s/m per axis
  - {position: [0.26, 0.21, 0.05], stiffness: {x: 4.2e4, y: 3.15e4, z: 7.7e4}, damping: {x: 20.0, y: 20.0, z: 20.0}}
  - {position: [0.26, -0.21, 0.05], stiffness: {x: 4.2e4, y: 3.15e4, z: 7.7e4}, damping: {x: 20.0, y: 20.0, z: 20.0}}
  - {position: [-0.30, 0.18, -0.12], stiffness: {x: 3.5e4, y: 4.9e4, z: 6.3e4}, damping: {x: 20.0, y: 20.0, z: 20.0}}
  - {position: [-0.30, -0.18, -0.12], stiffness: {x: 3.5e4, y: 4.9e4, z: 6.3e4}, damping: {x: 20.0, y: 20.0, z: 20.0}}
load_cases:
  - {name: gravity}
  - {name: full_load, drive_torque_Nm: 150.0}
tolerances:                                  # one draw per batch of mounts (group)
  - {parameter: ["mounts[0].stiffness.*", "mounts[1].stiffness.*"], relative: "5 %", group: front_batch}
  - {parameter: ["mounts[2].stiffness.*", "mounts[3].stiffness.*"], relative: "5 %", group: rear_batch}
  - {parameter: "mounts[*].position.z", absolute: "2 mm"}
  - {parameter: engine.frame.mass, relative: "2 %", distribution: normal}
analyses:
  - name: robustness
    kind: robustness
    speeds_hz: {start: 8.25, stop: 8.985, step: 0.015}    # 50 speeds
    samples: 512
    seed: 1
  - name: sensitivity
    kind: sensitivity
    speeds_hz: [8.1, 8.25, 8.5, 9.0]
    response_speeds_hz: [30.0]
    parameters: ["mounts[*].stiffness.*", "mounts[*].position.*", "engine.frame.mass", "engine.crankshaft.inertia.*"]
