# K 3.8 case 3: the hard unilateral stop θ2 ≥ 0 in the plant, the K 3.99 feedback in the CNS.
description: "K ch. 3: torso, hard unilateral stop θ2 ≥ 0 (K 3.82-3.91)"
body: torso
step_size: 0.002           # s: the acceptances hold up to 40 ms (the largest tried), but from 4 ms on the run
                           # leaves 0.02 rad of a 0.5 ms run (2 ms: 0.009; benchmarks/README.md, "Exchange step by accuracy")
config: torso
controller: soft_constraint
roles: [plant, cns]
duration: 3.0
cases:
  3:
    description: "K 3.8 case 3: hard unilateral stop θ2 ≥ 0 with the K 3.99 feedback, θ(0) = [−0.25, 0, 0.3]"
    set:
      arm_dynamics: {initial_position: [-0.25, 0.0, 0.3], self_rotation_stop: true}
