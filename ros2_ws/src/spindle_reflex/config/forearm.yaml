# Spindles (K 4.4), reflex arc (K 4.7-4.8), Prochazka afferents (P 3.1-3.4).
spindle_reflex:
  ros__parameters:
    body: forearm             # muscles, antagonist pairs and spindle laws: bodies/forearm.yaml
    conduction_delay: 0.0     # s; K 4.4 case 4: 0.05
    # step_size (the delay lines' unit) is not set here: in a scenario the node takes the
    # plant's exchange step (nmloop); run alone, set it equal to the plant's (default 0.001 s)
    ia_velocity_gain: 4.3
    ia_velocity_exponent: 0.6
    ia_length_gain: 2.0
    ia_activation_gain: 50.0
    ia_constant: 20.0         # the seed also writes 10; 20 (Prochazka) chosen
    ib_force_gain: 333.0
    ii_length_gain: 13.5
    ii_activation_gain: 20.0
    ii_constant: 10.0
