# Replay of a marker bag on the seed's macaque arm (7 coordinates, 39 MTUs): bag player →
# IK (P 2.14) → computed muscle control (P 2.16-2.19) → Hill MTUs → skeleton → Ia/II/Ib →
# C5-T1 maps, as mocap-replay-arm26. Default bag: the real Vicon Nexus recording of
# data/vicon-pyomeca (a human arm on the macaque's marker set, bags/mocap/pyomeca-arm, with
# its EMG played through to the output bag). nmloop replay BAG picks this scenario for any
# bag of macaque-arm markers. The human pose lies partly outside the macaque's joint ranges
# and stretches its fibres far beyond l_opt: the reserves it needs are reported
# (cns_controller README, benchmarks/README.md). A part of the recording:
# --set arm_dynamics.duration=0.5
description: "macaque-arm: marker bag → IK → CMC → 39 Hill MTUs → skeleton → Ia/II/Ib → C5-T1 maps"
body: macaque-arm
controller: computed_muscle_control
roles: [plant, ik, cns, muscles, sensors, mapper]
step_size: 0.001
duration: bag
markers_bag: bags/mocap/pyomeca-arm
parameters:
  arm_dynamics:
    # the muscles' torque held explicitly over the 1 ms step: the CMC predicts the plant's
    # step without the implicit force-velocity damping (/muscle/joint_damping, arm-bench)
    damping_topic: ""
  muscle_model:
    initial_activation: 0.02
  cns_controller:
    initial_activation: 0.02
    # reserves 10x dearer than arm26's 0.1 N m: the macaque forearm's muscles produce only
    # ~0.01-0.5 N m, and at 0.1 a reserve was cheaper than a pronator (benchmarks/README.md)
    reserve_optimal_torque: 0.01
default_case: 1
cases:
  1:
    description: "the bag's whole recording (default: the pyomeca Vicon recording, 5.79 s)"
