# Issue 7's arm benchmark (benchmarks/README.md, `nmloop bench arm-bench`): the conditions of
# the OpenSim 4.6 figure it is compared with — every MTU of the arm with an elastic tendon,
# constant excitation 0.2 from rest at the model's default pose (elbow 90°, the other
# coordinates 0), 1 s — as excitation → activation → MTUs → skeleton (no sensors, no map:
# OpenSim's run has none). The body is one line: `macaque-arm` has the same 39 muscle names.
description: "benchmark: 39 elastic-tendon MTUs at constant excitation 0.2, 1 s (OpenSim's conditions)"
body: macaque-arm
controller: excitation_pattern
roles: [plant, muscles, sensors, cns]
# 4 ms: the largest exchange step with the joint angles within 0.02 rad of a 0.25 ms run
# (Thelen 0.012, Millard 0.018) and a 2.5x margin to the largest step tried that stays stable
# (10 ms) (benchmarks/README.md, "Exchange step"; benchmarks/arm_exchange_step.py).
step_size: 0.004
duration: 1.0
parameters:
  arm_dynamics:
    initial_position: [0.0, 0.0, 0.0, 1.57079633, 0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  muscle_model:
    tendon: elastic
    initial_activation: 0.2
  cns_controller:
    excitation: [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2,
                 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2,
                 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
    pulse_excitation: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                       0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                       0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
default_case: 1
cases:
  1:
    description: "Thelen 2003 curves (the OpenSim elastic-tendon run: 1 s in 44.8 s)"
    set:
      muscle_model:
        curve_set: thelen2003
  2:
    description: "Millard 2012 curves (the body's own curve set)"
    set:
      muscle_model:
        curve_set: millard2012
