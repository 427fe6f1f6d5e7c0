spindle_reflex:
  ros__parameters:
    body: forearm
    conduction_delay: 0.05
    ia_activation_gain: 50.0
    ia_constant: 20.0
    ia_length_gain: 2.0
    ia_velocity_exponent: 0.6
    ia_velocity_gain: 4.3
    ib_force_gain: 333.0
    ii_activation_gain: 20.0
    ii_constant: 10.0
    ii_length_gain: 13.5
    step_size: 0.005
