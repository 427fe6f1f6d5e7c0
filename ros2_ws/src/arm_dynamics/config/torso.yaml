# The torso plant (K ch. 3, Table 3.1). Units SI, angles rad. Joint state: theta1..3 = Euler
# angles (K 3.1), velocity = their rates; effort (input) = body-axes torque N, N m.
arm_dynamics:
  ros__parameters:
    model: torso
    joint_names: [theta1, theta2, theta3]
    torque_topic: /muscle/joint_torques   # K ch. 3 scenarios: /cns/joint_torques
    step_size: 0.002          # s; RK4, torque held over the step (README: vs 1 ms < 0.006 rad)
    duration: 5.0             # s
    initial_position: [0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0]
    mass: 41.0                # m, kg
    base_to_com: 0.42         # l, m
    principal_inertia: [2.7, 0.4, 2.7]   # J1, J2, J3 about the centre of mass, kg m^2
    gravity: 9.81             # m/s^2
    gravity_moment: 0.0       # 0: m g l = 168.9 N m (Table 3.1); 176.1 = K ch. 5's tables
    formulation: eliminated   # K 3.72 (the reactions are computed by K 3.57 either way)
    self_rotation_stop: false # hard stop theta2 >= 0 (torso-hard)
    restitution: 0.0          # plastic impacts on the stop
    mode: lockstep
    lockstep_timeout: 10.0
