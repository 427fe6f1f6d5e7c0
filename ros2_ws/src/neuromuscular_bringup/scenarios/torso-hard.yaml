# K 3.8 case 3: the hard unilateral stop θ2 ≥ 0 in the plant, the K 3.99 feedback in the CNS.
description: "K ch. 3: torso, hard unilateral stop θ2 ≥ 0 (K 3.82-3.91)"
body: torso
step_size: 0.002           # s (README: against 1 ms the K ch. 3 trajectories differ by < 0.006 rad)
config: torso
controller: soft_constraint
roles: [plant, cns]
duration: 3.0
cases:
  3:
    description: "K 3.8 case 3: hard unilateral stop θ2 ≥ 0 with the K 3.99 feedback, θ(0) = [−0.25, 0, 0.3]"
    set:
      arm_dynamics: {initial_position: [-0.25, 0.0, 0.3], self_rotation_stop: true}
