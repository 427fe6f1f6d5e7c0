arm_dynamics:
  ros__parameters:
    body: forearm
    duration: 0.3
    expected_subscribers: 3
    external_force:
    - 0.0
    initial_position:
    - 0.0
    initial_velocity:
    - 0.0
    lockstep_participants:
    - muscle_model:/muscle/joint_torques:0
    - spindle_reflex:/afferents/rates:20
    - cns_controller:/cns/command:0
    - afferent_mapper:/spinal/activity:20
    - bag_recorder:/nmloop/recorder_progress:400
    lockstep_timeout: 10.0
    mode: lockstep
    startup_timeout: 60.0
    step_size: 0.005
    torque_topic: /muscle/joint_torques
