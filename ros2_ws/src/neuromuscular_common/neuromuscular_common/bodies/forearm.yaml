# The forearm of K ch. 4: one rigid link on the elbow, a flexor/extensor pair of identical
# linear Hill muscles (K 4.3) with spindles (K 4.4) and reciprocal innervation (K 4.7-4.8).
# SI units; θ = 0 forearm vertical, + extension. Numbers: K Table 4.1 unless marked.
name: forearm
description: "K ch. 4: one-link forearm, biceps/triceps linear Hill muscles, stretch reflex"
definitions:
  table_4_1: &table_4_1          # the body, and what the CNS knows of it (its internal model)
    inertia: [0.2]               # I, kg m^2
    mass: [1.85]                 # m, kg
    gravity: 9.8                 # g, m/s^2 (K's value)
    weight_lever_arm: [0.25]     # l, m
    external_force_lever_arm: [0.30]   # elbow to wrist, m (not in K: chosen)
joints:
  - {name: elbow}
plant:
  kind: pendulum
  parameters: *table_4_1
muscles:
  kind: linear_hill
  parameters:
    recruitment_gain: 8000.0     # F0, N (K Table 4.2)
    viscosity: 80.0              # B, N s/m
    clip_negative_force: true    # muscles only pull
  list:
    # moment_arm: signed, m (flexor −a, extensor +a; a = 0.05); resting_length: m, not in K
    # (OpenSim upper-limb BIClong/TRIlong optimal fibre lengths)
    - {name: biceps, joint: elbow, moment_arm: -0.05, resting_length: 0.1157,
       spindle_law: heaviside, spinal_row: biceps}
    - {name: triceps, joint: elbow, moment_arm: 0.05, resting_length: 0.134,
       spindle_law: heaviside, spinal_row: triceps}
antagonist_pairs: [[biceps, triceps]]
controllers:
  gain_programming:
    <<: *table_4_1
    muscle_moment_arm: [0.05]    # a, m
    recruitment_gain: 8000.0
    viscosity: 80.0
default_controller: gain_programming
analysis: table_4_2
