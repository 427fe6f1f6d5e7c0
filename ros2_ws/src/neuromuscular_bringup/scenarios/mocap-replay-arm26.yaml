# Replay of a marker bag on OpenSim's arm26 (P 2.2, Fig. 2.7): the bag player plays
# /mocap/markers ahead of the loop, the IK node (P 2.14) turns each frame into q⁰, computed
# muscle control (P 2.16-2.19: 6 Hz zero-phase q⁰ over a look-ahead window, PD targets
# k_p = 100, k_v = 20, static optimization with penalized reserves, the inverse of the
# activation dynamics) drives the six Thelen MTUs, the skeleton follows (q¹), the spindles
# and Golgi organs fire (Ia/II/Ib) and the mapper builds the C5-T1 maps (P 3.5).
# Default bag: OpenSim's tutorial markers (models/opensim-arm26/arm26_elbow_flex.trc via
# nmloop import); nmloop replay BAG plays another bag of arm26's markers.
description: "arm26: marker bag → IK → CMC → Hill MTUs → skeleton → Ia/II/Ib → C5-T1 map"
body: arm26
controller: computed_muscle_control
roles: [plant, ik, cns, muscles, sensors, mapper]
# exchange step = the CMC's control interval, chosen by accuracy (benchmarks/README.md,
# "Exchange step of the replays"; benchmarks/replay_exchange_step.py): every acceptance holds
# up to 20 ms (q1 - q0 0.44 deg RMS, reserves 8 % there) and 5 ms stays within 0.003 rad of
# the 0.5 ms run; 5 ms keeps the step below the bag's 8.3 ms frame interval (was 1 ms)
step_size: 0.005
duration: bag
markers_bag: bags/mocap/arm26-elbow-flex
parameters:
  arm_dynamics:
    # the muscles' torque held explicitly over the exchange step: the CMC predicts the plant's
    # step without the implicit force-velocity damping (/muscle/joint_damping, arm-bench)
    damping_topic: ""
  muscle_model:
    initial_activation: 0.02
  cns_controller:
    initial_activation: 0.02
default_case: 1
cases:
  1:
    description: "the bag's whole recording (default: OpenSim's arm26 elbow flexion, 1 s)"
