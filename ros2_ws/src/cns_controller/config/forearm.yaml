# CNS gain programming for the forearm (K 4.5-4.15). Its internal model (Table 4.1) is the body
# file's controllers.gain_programming section (neuromuscular_common/bodies/forearm.yaml).
cns_controller:
  ros__parameters:
    body: forearm
    controller: gain_programming
    reference_source: generator   # or 'topic': follow /reference/joint_states (bag replay)
    target_position: [0.2]        # θp per joint, rad (generator)
    external_force: [0.0]         # anticipated wrist load per joint, N (case 5: 2.0)
    dynamic_gain_initial: 0.01        # Bsp floor at onset, s/m (our law; K prints none)
    dynamic_gain_time_constant: 0.5   # s
    dynamic_gain_maximum: 1.4         # s/m (K Fig 4.8)
    arrival_tolerance: 0.0001         # rad
    delayed_gain_initial: 1.0         # 1 = no amplification; case 4: 2.0
    delayed_gain_time_constant: 0.2   # s
    spindle_delay: 0.0                # s, the CNS's model of its spindle conduction delay; > 0 (with
                                      # amplification): hold gains of the delayed loop; case 4: 0.05
