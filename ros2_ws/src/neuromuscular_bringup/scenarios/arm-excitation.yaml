# The primate arm driven by prescribed muscle excitations: the forward half of the chain of
# P ch. 2-3 (excitation → activation → MTU forces → 7-DoF skeleton → Ia/II/Ib → C5-T1 maps).
# The excitations are a time course per muscle (controller excitation_pattern, parameter
# excitation_file): case 1 the built-in centre-out reach (models/excitations/
# centre-out-reach.sto, an OpenSim controls file; its .yaml says where the shape comes from).
# Another course: --set cns_controller.excitation_file=my_controls.sto (or .csv, or a bag
# whose /cns/command holds the body's muscles, e.g. the bag of an earlier run).
description: "P ch. 2-3: the macaque arm's 39 MTUs driven by excitation time courses → skeleton → Ia/II/Ib → C5-T1 maps"
body: macaque-arm
controller: excitation_pattern
roles: [plant, muscles, sensors, cns, mapper]
# 2 ms: the joint angles within 0.02 rad of a 0.5 ms run (0.013; 4 ms: 0.031) and the l̃M band
# of the reach kept at 1, 2 and 4 ms (benchmarks/README.md, "Exchange step").
step_size: 0.002
duration: 1.0
parameters:
  arm_dynamics:
    initial_position: [0.0, 0.0, 0.3, 1.2, 0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  muscle_model:
    initial_activation: 0.02
default_case: 1
cases:
  1:
    description: "centre-out reach: triphasic shoulder and elbow flexion (agonist burst, antagonist brake, tonic hold)"
    set:
      cns_controller:
        excitation_file: excitations/centre-out-reach.sto
