# K 3.8 case 1: the torso as a constrained inverted pendulum under the Lyapunov law.
description: "K ch. 3: torso, Lyapunov feedback torque (K 3.73)"
body: torso
step_size: 0.002           # s, 2 ms: V non-increasing (per step) holds at 2.5 ms and fails at 4 ms (half: 2 ms); 0.006 rad of a 0.5 ms run
                           # (benchmarks/README.md, "Exchange step by accuracy")
config: torso
controller: lyapunov
roles: [plant, cns]
duration: 5.0
cases:
  1:
    description: "K 3.8 case 1: Lyapunov law (K 3.73, K1 = 100 I, K2 = J0), θ(0) = [−0.25, 0, 0.3]"
    set:
      arm_dynamics: {initial_position: [-0.25, 0.0, 0.3]}
