# The torso experiments of K ch. 3 (constrained inverted pendulum) and K ch. 5 (six muscles).
# Each scenario overrides node parameters of the packages' config/torso.yaml files;
# `nmloop run torso-3d --set node.param=value` overrides further.
torso-lyapunov:
  cases:
    1:
      description: "K 3.8 case 1: Lyapunov law (K 3.73, K1 = 100 I, K2 = J0), θ(0) = [−0.25, 0, 0.3]"
      set:
        arm_dynamics: {torque_topic: /cns/joint_torques, initial_position: [-0.25, 0.0, 0.3], duration: 5.0}
        cns_controller: {law: lyapunov}
torso-soft:
  cases:
    2:
      description: "K 3.8 case 2: soft self-rotation constraint (K 3.99), θ(0) = [−0.25, 0, 0.3]"
      set:
        arm_dynamics: {torque_topic: /cns/joint_torques, initial_position: [-0.25, 0.0, 0.3], duration: 3.0}
        cns_controller: {law: soft}
torso-hard:
  cases:
    3:
      description: "K 3.8 case 3: hard unilateral stop θ2 ≥ 0 with the K 3.99 feedback, θ(0) = [−0.25, 0, 0.3]"
      set:
        arm_dynamics: {torque_topic: /cns/joint_torques, initial_position: [-0.25, 0.0, 0.3],
                       self_rotation_stop: true, duration: 3.0}
        cns_controller: {law: soft}
torso-sagittal:
  cases:
    1:
      description: "K 5.5 case 1: sagittal θ1 0 → 0.2 rad, six muscles, spindles, bias + pole-placed feedback"
      set:
        arm_dynamics: {duration: 5.0}
        cns_controller: {law: muscles, target_position: [0.2, 0.0, 0.0]}
torso-3d:
  cases:
    2:
      description: "K 5.5 case 2: 3-D θ1 = θ3 = 0.2 rad, θ2 held ≈ 0 by the transverse muscles"
      set:
        arm_dynamics: {duration: 5.0}
        cns_controller: {law: muscles, target_position: [0.2, 0.0, 0.2]}
