# Marker mapping (nmloop import; format: neuromuscular_bringup/mocap/mapping.py):
# the pyomeca Vicon recording's right arm (markers_analogs.c3d) onto the macaque-arm model's
# markers (models/macaque-arm/macaque-arm.osim MarkerSet). A human arm on a macaque's marker
# set: the correspondences are anatomical and approximate (documented in data/README.md).
model: macaque-arm
markers:
  Shoulder_JC: "Daphnee:ACRO_tip"             # acromion tip ≈ above the shoulder centre
  Marker_8: "Daphnee:DELT"                    # proximal upper arm (deltoid)
  Marker_7: "Daphnee:ARMl"                    # distal lateral upper arm
  Elbow_JC: ["Daphnee:EPICl", "Daphnee:EPICm"]  # mid-epicondyles = elbow centre
  Marker_6: "Daphnee:LARM_elb"                # proximal ulna (olecranon side)
  Marker_4: "Daphnee:STYLr"                   # radial styloid
  Marker_5: "Daphnee:WRIST"                   # wrist, ulnar side of Marker_4
  Marker_2: "Daphnee:LATH"                    # hand, lateral
  Marker_3: "Daphnee:LASTC"                   # hand, medial (4 frames at most missing: filled)
  Marker_1: "Daphnee:INDEX"                   # hand, distal
frame:
  # this lab's axes (Vicon Nexus, z up, the subject facing −x, right side +y) → model (x
  # forward, y up, z to the right): x_m = −x_v, y_m = z_v, z_m = y_v (a rotation; P 2.12's
  # matrix is that of the seed's lab, where the subject faced +x).
  matrix: [[-1, 0, 0], [0, 0, 1], [0, 1, 0]]
  # chosen so that the acromion's mean position lands on the model's Shoulder_JC at its
  # default pose (0, 0.002, 0.005) m, rounded to the mm
  offset: [0.718, -0.674, -0.348]
gaps:
  max_gap_s: 0.1
emg:                                          # surface EMG (V, 2000 Hz), names of the model's MTUs
  deltoid_ant: "Delt_ant.EMG1"
  deltoid_med: "Delt_med.EMG2"
  deltoid_pos: "Delt_post.EMG3"
  bicep_lh: "Biceps.EMG4"
  tricep_lon: "Triceps.EMG5"
  infraspinatus: "Infra.EMG10"
  subscapularis: "Subscap.EMG11"
  supraspinatus: "Supra.EMG9"
  pectoralis_sup: "Pec.IM EMG12"
  lat_dorsi_cen: "Gd_dors.IM EMG13"
