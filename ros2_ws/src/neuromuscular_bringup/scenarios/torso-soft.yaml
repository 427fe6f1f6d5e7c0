# K 3.8 case 2: the soft self-rotation constraint of K 3.99.
description: "K ch. 3: torso, soft self-rotation constraint (K 3.99)"
body: torso
step_size: 0.002           # s: the acceptances hold up to 10 ms (20 ms fails), but from 4 ms on the run
                           # leaves 0.02 rad of a 0.5 ms run (2 ms: 0.009; benchmarks/README.md, "Exchange step by accuracy")
config: torso
controller: soft_constraint
roles: [plant, cns]
duration: 3.0
cases:
  2:
    description: "K 3.8 case 2: soft self-rotation constraint (K 3.99), θ(0) = [−0.25, 0, 0.3]"
    set:
      arm_dynamics: {initial_position: [-0.25, 0.0, 0.3]}
