# A generated macaque task (format: neuromuscular_bringup/mocap/tasks.py; generate with
# `nmloop generate centre-out --out FILE.trc`). Angles in degrees, inside P Table A.1.
name: centre-out
description: >
  Frontal centre-out (P 2.2.4, Figs 2.12-2.13; the limblab recordings of L. E. Miller): about
  1 s at 100 Hz, a static preparation phase in the first half, then the reaching phase in
  which essentially two joints move, the shoulder flexion and the elbow flexion. Chosen
  direction: the hand pushes the handle away from the body (model +x, 3.5 cm forward and
  2.8 cm up at the wrist centre): shoulder flexion 15 -> 40 deg, elbow flexion 100 -> 80 deg.
  (P's Fig. 2.13 caption reads "elbow flexion and shoulder extension", the opposite signs, in
  its own convention; with this model's coordinates that pair pulls the hand back.)
model: macaque-arm/macaque-arm.osim
rate_hz: 100
duration_s: 1.0
phases:
  - {name: preparation, start_s: 0.0, end_s: 0.5}
  - {name: reaching, start_s: 0.5, end_s: 1.0}
joints:
  shoulder_adduction: {start_deg: -10}
  shoulder_rotation: {start_deg: 10}
  shoulder_flexion:
    start_deg: 15
    segments:
      - {end_deg: 40, onset_s: 0.5, duration_s: 0.4, phase: reaching}
  elbow_flexion:
    start_deg: 100
    segments:
      - {end_deg: 80, onset_s: 0.5, duration_s: 0.4, phase: reaching}
  radial_pronation: {start_deg: 30}
  wrist_flexion: {start_deg: 0}
  wrist_abduction: {start_deg: 0}
locked: []
capture: {noise_mm: 0.5, gaps: 3, gap_frames: 5}
