# P 2.3.1's validation of the skeleton (Gribble's single-joint elbow flexion in the horizontal
# plane, reproduced as in P Appendix C from a chosen sigmoid): the elbow flexes 60° (30° → 90°)
# along a sigmoid over 0.2 s (bell-shaped velocity, peak 442 deg/s; P reads ≈ 400 deg/s),
# every other joint held (prescribed constant), the shoulder abducted 90° so that the flexion
# axes are vertical (along gravity) and the motion horizontal. The plant publishes, as effort,
# the inverse-dynamics torque the motion needs (arm_dynamics README, "Prescribed joints"):
# the shoulder and elbow flexion torques equal the two-link closed forms P 2.20-2.21 without
# the joint damper (case 1) and exceed them by the damper torque c q̇ with it (case 2).
# The whole chain runs (relaxed muscles: excitation 0, activation at a_min), so the bag also
# holds the 39 MTUs' fibre states, Ia/II/Ib and the C5-T1 maps of the imposed flexion; the
# published torques are still the skeleton's (the closed forms are the skeleton's, and, as in
# OpenSim's inverse dynamics, the prescribed joints' effort excludes the muscle torques). The
# body is the only body-specific line (the closed forms' parameters are derived from whatever
# skeleton it names, tests/test_arm_elbow_validation.py).
description: "P 2.3.1: 60° horizontal elbow flexion over 0.2 s (prescribed), torques vs P 2.20-2.21"
body: macaque-arm
controller: excitation_pattern
roles: [plant, muscles, sensors, cns, mapper]
# 4 ms: every joint is prescribed, so the torques are RNEA at the exact sampled motion and
# match the closed forms to round-off at any step (benchmarks/arm_exchange_step.py: 4e-16 of
# the peak at 1, 2 and 4 ms); the same step as the other macaque-arm scenarios.
step_size: 0.004
duration: 0.4
parameters:
  arm_dynamics:
    # q(0) of prescribed joints comes from their functions; listed for completeness
    initial_position: [-1.5707963267948966, 0.0, 0.0, 0.5235987755982988, 0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    prescribed_joints: [shoulder_adduction, shoulder_rotation, shoulder_flexion, elbow_flexion,
                        radial_pronation, wrist_flexion, wrist_abduction]
    prescribed_function: [constant, constant, constant, sigmoid, constant, constant, constant]
    prescribed_start_time: [0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0]
    prescribed_duration: [0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0]
    prescribed_start: [-1.5707963267948966, 0.0, 0.0, 0.5235987755982988, 0.0, 0.0, 0.0]
    prescribed_amplitude: [0.0, 0.0, 0.0, 1.0471975511965976, 0.0, 0.0, 0.0]
default_case: 1
cases:
  1:
    description: "without the joint dampers: the torques are the closed forms P 2.20-2.21"
    set:
      arm_dynamics:
        dampers: false
  2:
    description: "with the seed's dampers (1.745e-4 N m s/deg): + c q̇ on the elbow"
    set:
      arm_dynamics:
        dampers: true
