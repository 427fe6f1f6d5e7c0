# nmloop import: what was read, mapped and filled (neuromuscular_bringup.mocap.importer)
source: data/macaque-tasks/centre-out.trc
format: trc
mapping: data/macaque-tasks/macaque-arm.mapping.yaml
frames: 101
rate_hz: 100.0
duration_s: 1.0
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
- 'marker Marker_6: 5 frames missing, frames 50-54 (t = 0.490-0.530 s)'
- 'marker Marker_2: 5 frames missing, frames 25-29 (t = 0.240-0.280 s)'
- 'marker Pronation_Pt1: 5 frames missing, frames 62-66 (t = 0.610-0.650 s)'
emg: {}
emg_rate_hz: 0.0
bag: bags/mocap/macaque-centre-out
messages:
  /mocap/markers: 101
