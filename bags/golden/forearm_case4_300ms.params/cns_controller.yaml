cns_controller:
  ros__parameters:
    arrival_tolerance: 0.0001
    delayed_gain_initial: 2.0
    delayed_gain_time_constant: 0.2
    dynamic_gain_initial: 0.01
    dynamic_gain_maximum: 1.4
    dynamic_gain_time_constant: 0.5
    extensor: triceps
    external_force: 0.0
    external_force_lever_arm: 0.3
    flexor: biceps
    gravity: 9.8
    inertia: 0.2
    mass: 1.85
    model: forearm
    muscle_moment_arm: 0.05
    muscle_names:
    - biceps
    - triceps
    recruitment_gain: 8000.0
    reference_source: generator
    target_position: 0.2
    viscosity: 80.0
    weight_lever_arm: 0.25
