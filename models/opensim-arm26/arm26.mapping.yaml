# Marker mapping (nmloop import; format: neuromuscular_bringup/mocap/mapping.py): OpenSim's
# arm26 tutorial markers (arm26_elbow_flex.trc, already in the model's ground frame, mm) onto
# the arm26 model's markers, one to one.
model: arm26
markers:
  r_acromion: r_acromion
  r_humerus_epicondyle: r_humerus_epicondyle
  r_radius_styloid: r_radius_styloid
frame:
  matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  offset: [0.0, 0.0, 0.0]
