# Spindles of the six torso muscles (K 5.9) and the reciprocal arc of K 5.8.
spindle_reflex:
  ros__parameters:
    body: torso               # muscles, pairs, spindle law K 5.9 per muscle: bodies/torso.yaml
    conduction_delay: 0.0
    step_size: 0.002          # must equal the plant's step_size
