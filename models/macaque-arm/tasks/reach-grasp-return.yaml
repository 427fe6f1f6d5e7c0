# A generated macaque task (format: neuromuscular_bringup/mocap/tasks.py; generate with
# `nmloop generate reach-grasp-return --out FILE.trc`). Angles in degrees, inside P Table A.1.
name: reach-grasp-return
description: >
  Three-dimensional reaching and grasping (P 2.2.4 and 3.2, Fig. 3.2; the Fribourg
  recording): 4.5 s at 100 Hz in four phases, preparation, reaching, grasping and returning,
  with significant changes of the shoulder adduction, shoulder flexion, elbow flexion and
  radial pronation, and the wrist locked (P: its markers do not allow monitoring it). Reaching
  raises the arm forward and abducts it (shoulder flexion 15 -> 55, adduction -5 -> -20 deg),
  extends the elbow (100 -> 60) and pronates (20 -> 35); grasping the handle flexes the elbow
  and extends the shoulder (P 3.2: "a flexed elbow and an extended shoulder": elbow 60 -> 85,
  shoulder flexion 55 -> 45); returning goes back to the rest posture, held to the end.
  Pronation ends at 35 deg, not 50: with the elbow at 60 deg the stretched biceps,
  brachioradialis and ext_carpi_rad_longus supinate passively (0.045 N m at 35 deg, 0.091 N m
  at 50 deg), and the model's pronating capacity (pronator_quad at 0.58 l_opt; pronator_teres's
  moment arm changes sign between 20 and 35 deg) falls to 0.13 / 0.072 N m: at 50 deg the muscles cannot
  hold the pose (cns_controller README, "CMC on the generated macaque tasks").
model: macaque-arm/macaque-arm.osim
rate_hz: 100
duration_s: 4.5
phases:
  - {name: preparation, start_s: 0.0, end_s: 1.0}
  - {name: reaching, start_s: 1.0, end_s: 2.0}
  - {name: grasping, start_s: 2.0, end_s: 3.0}
  - {name: returning, start_s: 3.0, end_s: 4.5}
joints:
  shoulder_adduction:
    start_deg: -5
    segments:
      - {end_deg: -20, onset_s: 1.1, duration_s: 0.8, phase: reaching}
      - {end_deg: -5, onset_s: 3.1, duration_s: 1.0, phase: returning}
  shoulder_rotation: {start_deg: 10}
  shoulder_flexion:
    start_deg: 15
    segments:
      - {end_deg: 55, onset_s: 1.1, duration_s: 0.8, phase: reaching}
      - {end_deg: 45, onset_s: 2.15, duration_s: 0.7, phase: grasping}
      - {end_deg: 15, onset_s: 3.1, duration_s: 1.0, phase: returning}
  elbow_flexion:
    start_deg: 100
    segments:
      - {end_deg: 60, onset_s: 1.1, duration_s: 0.8, phase: reaching}
      - {end_deg: 85, onset_s: 2.15, duration_s: 0.7, phase: grasping}
      - {end_deg: 100, onset_s: 3.1, duration_s: 1.0, phase: returning}
  radial_pronation:
    start_deg: 20
    segments:
      - {end_deg: 35, onset_s: 1.1, duration_s: 0.8, phase: reaching}
      - {end_deg: 20, onset_s: 3.1, duration_s: 1.0, phase: returning}
  wrist_flexion: {start_deg: 0}
  wrist_abduction: {start_deg: 0}
locked: [wrist_flexion, wrist_abduction]
capture: {noise_mm: 0.5, gaps: 3, gap_frames: 5}
