# The five forearm experiments of K 4.4 (each 2 s; case 4 runs 5 s to show that the hold
# lasts): the forearm body, gain programming, the
# whole loop with the spinal-segment map. Base parameters: the packages' config/forearm.yaml;
# `nmloop run forearm --case N --set node.param=value` overrides further.
description: "K ch. 4: forearm with biceps/triceps, stretch reflex and gain programming (K 4.4)"
body: forearm
controller: gain_programming
roles: [plant, muscles, sensors, cns, mapper]
step_size: 0.005           # s: the largest step with every K 4.4 acceptance and a margin (benchmarks/README.md,
                           # "Exchange step by accuracy": they hold up to 6.25 ms, case 5 fails at 10 ms; a whole
                           # divisor of case 4's 50 ms delay; within 0.004 rad of a 0.25 ms run)
duration: 2.0
reference_source: generator
config: forearm
default_case: 1
cases:
  1:
    description: "θ 0 → 0.2 rad (K 4.4 case one)"
    set:
      arm_dynamics: {initial_position: [0.0]}
      cns_controller: {target_position: [0.2]}
  2:
    description: "θ 0 → 0.4 rad (K 4.4 case two)"
    set:
      arm_dynamics: {initial_position: [0.0]}
      cns_controller: {target_position: [0.4]}
  3:
    description: "θ −0.2 → 0.2 rad (K 4.4 case three)"
    set:
      arm_dynamics: {initial_position: [-0.2]}
      cns_controller: {target_position: [0.2]}
  4:
    description: "case 1 with a 50 ms spindle conduction delay, the programmed amplification and the delayed-loop hold gains (K Fig 4.9), 5 s"
    set:
      arm_dynamics: {initial_position: [0.0], duration: 5.0}
      cns_controller: {target_position: [0.2], delayed_gain_initial: 2.0, delayed_gain_time_constant: 0.2,
                       spindle_delay: 0.05}
      spindle_reflex: {conduction_delay: 0.05}
  5:
    description: "case 1 with a constant 2 N wrist force resisting extension (K Fig 4.10)"
    set:
      arm_dynamics: {initial_position: [0.0], external_force: [2.0]}
      cns_controller: {target_position: [0.2], external_force: [2.0]}
