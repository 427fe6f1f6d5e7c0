# Marker mapping (nmloop import; format: neuromuscular_bringup/mocap/mapping.py): the generated
# macaque tasks (nmloop generate; neuromuscular_bringup/mocap/tasks.py) onto the macaque-arm
# model. The generated markers are the model's own 13 (models/macaque-arm/macaque-arm.osim
# MarkerSet), one to one, written in the seed's Vicon frame (mm, Vicon axes).
model: macaque-arm
markers:
  Marker_8: Marker_8
  Marker_7: Marker_7
  Marker_6: Marker_6
  Marker_4: Marker_4
  Marker_5: Marker_5
  Marker_2: Marker_2
  Marker_3: Marker_3
  Marker_1: Marker_1
  Shoulder_JC: Shoulder_JC
  Elbow_JC: Elbow_JC
  Pronation_Pt1: Pronation_Pt1
  Wrist_JC: Wrist_JC
  Pronation_Pt2: Pronation_Pt2
frame:
  # P 2.12-2.13 (the default): mm → m (the TRC's units), y and z swapped, z inverted
  # (a left arm recorded, a right arm modelled), offset in the model frame (y up), m
  matrix: [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
  offset: [0.17, 0.25, 0.05]
gaps:
  max_gap_s: 0.1          # the generated gaps are 5 frames (0.05 s): all filled
