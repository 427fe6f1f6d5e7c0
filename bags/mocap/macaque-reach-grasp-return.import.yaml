# nmloop import: what was read, mapped and filled (neuromuscular_bringup.mocap.importer)
source: data/macaque-tasks/reach-grasp-return.trc
format: trc
mapping: data/macaque-tasks/macaque-arm.mapping.yaml
frames: 451
rate_hz: 100.0
duration_s: 4.5
markers:
  Marker_8:
  - Marker_8
  Marker_7:
  - Marker_7
  Marker_6:
  - Marker_6
  Marker_4:
  - Marker_4
  Marker_5:
  - Marker_5
  Marker_2:
  - Marker_2
  Marker_3:
  - Marker_3
  Marker_1:
  - Marker_1
  Shoulder_JC:
  - Shoulder_JC
  Elbow_JC:
  - Elbow_JC
  Pronation_Pt1:
  - Pronation_Pt1
  Wrist_JC:
  - Wrist_JC
  Pronation_Pt2:
  - Pronation_Pt2
frame:
  matrix:
  - - 1.0
    - 0.0
    - 0.0
  - - 0.0
    - 0.0
    - 1.0
  - - 0.0
    - -1.0
    - 0.0
  offset:
  - 0.17
  - 0.25
  - 0.05
max_gap_s: 0.1
gaps_filled:
- 'marker Marker_8: 5 frames missing, frames 425-429 (t = 4.240-4.280 s)'
- 'marker Marker_5: 5 frames missing, frames 181-185 (t = 1.800-1.840 s)'
- 'marker Pronation_Pt1: 5 frames missing, frames 130-134 (t = 1.290-1.330 s)'
emg: {}
emg_rate_hz: 0.0
bag: bags/mocap/macaque-reach-grasp-return
messages:
  /mocap/markers: 451
