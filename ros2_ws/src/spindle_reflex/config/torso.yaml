# Spindles of the six torso muscles (K 5.9) and the reciprocal arc of K 5.8.
spindle_reflex:
  ros__parameters:
    body: torso               # muscles, pairs, spindle law K 5.9 per muscle: bodies/torso.yaml
    conduction_delay: 0.0
    # step_size (the delay lines' unit) is not set here: in a scenario the node takes the
    # plant's exchange step (nmloop); run alone, set it equal to the plant's (default 0.001 s)
