cns_controller:
  ros__parameters:
    arrival_tolerance: 0.0001
    body: forearm
    controller: gain_programming
    delayed_gain_initial: 2.0
    delayed_gain_time_constant: 0.2
    dynamic_gain_initial: 0.01
    dynamic_gain_maximum: 1.4
    dynamic_gain_time_constant: 0.5
    external_force:
    - 0.0
    reference_source: generator
    spindle_delay: 0.05
    target_position:
    - 0.2
