# Spindles of the six torso muscles (K 5.9) and the reciprocal arc of K 5.8.
spindle_reflex:
  ros__parameters:
    muscle_names: [rectus_abdominis, sacrospinalis, right_lateral_flexor, left_lateral_flexor, right_transverse, left_transverse]
    antagonist_pairs: ["rectus_abdominis:sacrospinalis", "right_lateral_flexor:left_lateral_flexor", "right_transverse:left_transverse"]
    spindle_law: torso        # K 5.9: stretched side incl. s = 0 with ds/dt > 0
    conduction_delay: 0.0
    step_size: 0.002          # must equal the plant's step_size
