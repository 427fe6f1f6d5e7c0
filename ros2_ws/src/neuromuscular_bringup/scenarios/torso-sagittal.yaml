# K 5.5 case 1: six muscles, spindles, bias + pole-placed feedback; no spinal map (the trunk
# muscles have no row in P's Table 3.3).
description: "K ch. 5: torso with six muscles, sagittal movement θ1 0 → 0.2 rad"
body: torso
step_size: 0.010           # s, 10 ms: the acceptances hold up to 20 ms (the largest tried); within 0.008 rad of a 0.5 ms run
                           # (benchmarks/README.md, "Exchange step by accuracy")
config: torso
controller: bias_pole_placement
roles: [plant, muscles, sensors, cns]
duration: 5.0
cases:
  1:
    description: "K 5.5 case 1: sagittal θ1 0 → 0.2 rad, six muscles, spindles, bias + pole-placed feedback"
    set:
      cns_controller: {target_position: [0.2, 0.0, 0.0]}
