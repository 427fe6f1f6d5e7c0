# K 5.5 case 2: the 3-D movement, θ2 held by the transverse muscles.
description: "K ch. 5: torso with six muscles, 3-D movement θ1 = θ3 = 0.2 rad"
body: torso
step_size: 0.010           # s, 10 ms: the acceptances hold up to 10 ms, θ2's bound fails at 20 ms; within 0.006 rad of a 0.5 ms run
                           # (benchmarks/README.md, "Exchange step by accuracy")
config: torso
controller: bias_pole_placement
roles: [plant, muscles, sensors, cns]
duration: 5.0
cases:
  2:
    description: "K 5.5 case 2: 3-D θ1 = θ3 = 0.2 rad, θ2 held ≈ 0 by the transverse muscles"
    set:
      cns_controller: {target_position: [0.2, 0.0, 0.2]}
