# nmloop import: what was read, mapped and filled (neuromuscular_bringup.mocap.importer)
source: models/opensim-arm26/arm26_elbow_flex.trc
format: trc
mapping: models/opensim-arm26/arm26.mapping.yaml
frames: 121
rate_hz: 120.0
duration_s: 1.0
markers:
  r_acromion:
  - r_acromion
  r_humerus_epicondyle:
  - r_humerus_epicondyle
  r_radius_styloid:
  - r_radius_styloid
frame:
  matrix:
  - - 1.0
    - 0.0
    - 0.0
  - - 0.0
    - 1.0
    - 0.0
  - - 0.0
    - 0.0
    - 1.0
  offset:
  - 0.0
  - 0.0
  - 0.0
max_gap_s: 0.1
gaps_filled: []
emg: {}
emg_rate_hz: 0.0
bag: bags/mocap/arm26-elbow-flex
messages:
  /mocap/markers: 121
