# The torso plant (K ch. 3, Table 3.1 in the body file neuromuscular_common/bodies/torso.yaml).
# Joint state: theta1..3 = Euler angles (K 3.1), velocity = their rates; effort (input) =
# body-axes torque N, N m. Units SI, angles rad.
arm_dynamics:
  ros__parameters:
    body: torso
    torque_topic: /muscle/joint_torques   # K ch. 3 scenarios: /cns/joint_torques
    step_size: 0.002          # s; RK4, torque held over the step (README: vs 1 ms < 0.006 rad)
    duration: 5.0             # s
    initial_position: [0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0]
    gravity_moment: 0.0       # 0: m g l = 168.9 N m (Table 3.1); 176.1 = K ch. 5 tables
    formulation: eliminated   # K 3.72 (the reactions are computed by K 3.57 either way)
    self_rotation_stop: false # hard stop theta2 >= 0 (torso-hard)
    restitution: 0.0          # plastic impacts on the stop
    mode: lockstep
    lockstep_timeout: 10.0
