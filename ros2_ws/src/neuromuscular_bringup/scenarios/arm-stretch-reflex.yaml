# The stretch reflex of the first seed's forearm (K ch. 4: spindle afferents excite their own
# muscle's motoneurons, K 4.7, through a conduction delay, K 4.4 case 4) on the second seed's
# arm (P ch. 2-3): a passive elbow extension is imposed on the relaxed arm at rest, and the
# biceps heads' Ia (P 3.1) feeds back to their own excitation after the loop delay d:
#   u_m = α_m + g (Ia_m(t − d) − Ia_m(0))⁺,  m ∈ {bicep_lh, bicep_sh}
# (spindle_reflex/README.md). α = 0 for every muscle (the body's excitation_pattern default:
# the arm relaxed, a = a_min), loop delay d = 4 ms Ia conduction + 16 ms central = 20 ms,
# g = 0.0025 per imp/s.
# The motion: the elbow held at 90° (1.5708 rad) until 0.1 s, then extended by 30° in 0.1 s
# on a minimum-jerk profile (at rest exactly before 0.1 s, so the stretch has a sharp onset);
# every other joint held at 0. The plant follows the prescribed motion whatever the muscles
# pull (arm_dynamics README, prescribed joints).
# The body is the .osim's macaque arm; the seed-scaled `macaque-arm` has the same joint and
# muscle names (switching is the one line `body:`).
description: "K ch. 4's stretch reflex on P's arm: imposed elbow extension, biceps Ia → biceps α after 20 ms"
body: macaque-arm
controller: excitation_pattern
roles: [plant, muscles, sensors, cns, mapper]
# 2 ms: the delays (4, 8, 4, 16 ms) must be whole steps (1, 2 or 4 ms); at 2 and 4 ms the
# acceptance holds (reflex force 0 through t0 + d, 1 % of F_max 6 ms / 8 ms after it, bound
# 20 ms); 2 ms keeps one admissible step of margin and ten steps in the 20 ms window
# (benchmarks/README.md, "Exchange step").
step_size: 0.002
duration: 0.3
parameters:
  arm_dynamics:
    initial_position: [0.0, 0.0, 0.0, 1.5708, 0.0, 0.0, 0.0]
    initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    prescribed_joints: [shoulder_adduction, shoulder_rotation, shoulder_flexion, elbow_flexion,
                        radial_pronation, wrist_flexion, wrist_abduction]
    prescribed_function: [constant, constant, constant, minimum_jerk, constant, constant, constant]
    prescribed_start_time: [0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0]
    prescribed_duration: [0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0]
    prescribed_start: [0.0, 0.0, 0.0, 1.5708, 0.0, 0.0, 0.0]
    prescribed_amplitude: [0.0, 0.0, 0.0, -0.5236, 0.0, 0.0, 0.0]
  muscle_model:
    initial_activation: 0.01          # a_min: at rest with α = 0 (P 2.3 gives ȧ = 0 exactly)
  spindle_reflex:                     # delays: spindle_reflex/README.md (P gives none)
    ia_conduction_delay: 0.004        # s, muscle → cord (also what the C5-T1 maps see)
    ii_conduction_delay: 0.008
    ib_conduction_delay: 0.004
    stretch_reflex_central_delay: 0.016   # s, synapse + efferent, lumped: a 20 ms loop
    stretch_reflex_muscles: [bicep_lh, bicep_sh]
    stretch_reflex_gain: 0.0025       # excitation per imp/s above the rest rate
default_case: 1
cases:
  1:
    description: "biceps stretch reflex on: 30° elbow extension at 0.1-0.2 s, reflex after 20 ms"
  2:
    description: "the same extension with the reflex off (gain 0): the passive, length-driven force"
    set:
      spindle_reflex:
        stretch_reflex_gain: 0.0
