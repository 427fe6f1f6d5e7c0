# K 3.8 case 2: the soft self-rotation constraint of K 3.99.
description: "K ch. 3: torso, soft self-rotation constraint (K 3.99)"
body: torso
step_size: 0.002           # s (README: against 1 ms the K ch. 3 trajectories differ by < 0.006 rad)
config: torso
controller: soft_constraint
roles: [plant, cns]
duration: 3.0
cases:
  2:
    description: "K 3.8 case 2: soft self-rotation constraint (K 3.99), θ(0) = [−0.25, 0, 0.3]"
    set:
      arm_dynamics: {initial_position: [-0.25, 0.0, 0.3]}
