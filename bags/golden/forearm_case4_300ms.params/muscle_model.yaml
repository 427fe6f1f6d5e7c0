muscle_model:
  ros__parameters:
    clip_negative_force: true
    joint_name: elbow
    model: forearm
    moment_arms:
    - -0.05
    - 0.05
    muscle_names:
    - biceps
    - triceps
    recruitment_gain: 8000.0
    resting_lengths:
    - 0.1157
    - 0.134
    viscosity: 80.0
