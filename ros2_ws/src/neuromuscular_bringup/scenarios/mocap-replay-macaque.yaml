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
# exchange step, chosen by accuracy (benchmarks/README.md, "Exchange step of the replays";
# benchmarks/replay_exchange_step.py): the default bag, the pyomeca recording, leaves the
# 0.5 ms run by 0.15 rad at 2 ms and diverges at 5 ms (its pronation sits in the -90 deg
# limit's ligament, a ~180 Hz mode of the light forearm), so 1 ms (0.003 rad from 0.5 ms).
# The generated macaque tasks meet every acceptance up to 5 ms (within 0.003 rad of 0.5 ms;
# pronation 2.03 deg at 10 ms): --set arm_dynamics.step_size=0.005 for them
step_size: 0.001
duration: bag
markers_bag: bags/mocap/pyomeca-arm
parameters:
  arm_dynamics:
    # the muscles' torque held explicitly over the exchange step: the CMC predicts the plant's
    # step without the implicit force-velocity damping (/muscle/joint_damping, arm-bench)
    damping_topic: ""
  cns_controller:
    # a(0) per muscle: the CMC's static optimization at the first state (nmloop replay sets
    # it for the CMC and the muscle node), so step 0 needs no start reserve
    initial_activation: static_optimization
    # reserves 100x dearer than arm26's 0.1 N m: the macaque forearm's muscles produce only
    # ~0.01-0.5 N m and the pronation needs ~0.003 N m RMS on the generated tasks; at 0.01 a
    # reserve of 0.001 N m cost as little as one muscle at 0.1 and took 40-100 % of the
    # pronation torque where the muscles could have produced it (cns_controller README)
    reserve_optimal_torque: 0.001
default_case: 1
cases:
  1:
    description: "the bag's whole recording (default: the pyomeca Vicon recording, 5.79 s)"
