# A test-only scenario for the test-only body: both joints move to their targets at once.
description: "test scenario: shoulder 0 → 0.15 rad, elbow 0 → 0.2 rad, gain programming"
body: ../bodies/two_joint_arm.yaml
controller: gain_programming
roles: [plant, muscles, sensors, cns, mapper]
step_size: 0.001
duration: 1.0
reference_source: generator
parameters:
  arm_dynamics:
    initial_position: [0.0, 0.0]
    initial_velocity: [0.0, 0.0]
    external_force: [0.0, 0.0]
  cns_controller:
    target_position: [0.15, 0.2]
    external_force: [0.0, 0.0]
cases:
  1: {description: "both joints at once"}
  2:
    description: "the elbow alone (the shoulder held at 0.1)"
    set:
      arm_dynamics: {initial_position: [0.1, 0.0]}
      cns_controller: {target_position: [0.1, 0.2]}
