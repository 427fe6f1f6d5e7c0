# A test-only body: two independent links (shoulder, elbow), each pulled by a flexor/extensor
# pair of linear Hill muscles. It uses existing kinds only (plant pendulum, muscles
# linear_hill, controller gain_programming) and is defined outside ros2_ws/src: adding a body
# adds files and edits none.
name: two_joint_arm
description: "test body: shoulder and elbow links, four linear Hill muscles"
definitions:
  links: &links
    inertia: [0.35, 0.2]
    mass: [2.4, 1.85]
    gravity: 9.8
    weight_lever_arm: [0.2, 0.25]
    external_force_lever_arm: [0.3, 0.3]
joints:
  - {name: shoulder}
  - {name: elbow}
plant: {kind: pendulum, parameters: *links}
muscles:
  kind: linear_hill
  parameters: {recruitment_gain: 8000.0, viscosity: 80.0, clip_negative_force: true}
  list:
    - {name: pectoralis, joint: shoulder, moment_arm: -0.06, resting_length: 0.15,
       spindle_law: heaviside, spinal_row: null}
    - {name: deltoid_posterior, joint: shoulder, moment_arm: 0.06, resting_length: 0.12,
       spindle_law: heaviside, spinal_row: deltoid}
    - {name: biceps_long, joint: elbow, moment_arm: -0.05, resting_length: 0.1157,
       spindle_law: heaviside, spinal_row: biceps}
    - {name: triceps_long, joint: elbow, moment_arm: 0.05, resting_length: 0.134,
       spindle_law: heaviside, spinal_row: triceps}
antagonist_pairs: [[pectoralis, deltoid_posterior], [biceps_long, triceps_long]]
controllers:
  gain_programming:
    <<: *links
    muscle_moment_arm: [0.06, 0.05]
    recruitment_gain: 8000.0
    viscosity: 80.0
default_controller: gain_programming
