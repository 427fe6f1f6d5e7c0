# Marker mapping (nmloop import; format: neuromuscular_bringup/mocap/mapping.py): the pyomeca
# Vicon recording (markers_analogs.c3d, a human right shoulder) onto the thoracoscapular shoulder
# model's markers (body tsm-shoulder; its .osim MarkerSet, plus the forearm and hand markers of
# tsm-shoulder.markers.xml, which the scale settings add). The ISB landmarks correspond one to
# one (the model's README, Seth et al. 2019); c7 and t8 are recorded at T1 and T10.
model: tsm-shoulder
markers:
  ij: "Daphnee:STER"                 # incisura jugularis
  px: "Daphnee:XIPH"                 # processus xiphoideus
  c7: "Daphnee:T1"                   # spinous process: recorded at T1, the model's at C7
  t8: "Daphnee:T10"                  # spinous process: recorded at T10, the model's at T8
  sc: "Daphnee:CLAV_SC"              # sternoclavicular joint
  ac: "Daphnee:CLAV_AC"              # acromioclavicular joint
  aa: "Daphnee:SCAP_AA"              # angulus acromialis
  ts: "Daphnee:SCAP_RS"              # trigonum spinae (root of the spine)
  ai: "Daphnee:SCAP_IA"              # angulus inferior
  EpL: "Daphnee:EPICl"               # lateral epicondyle
  EpM: "Daphnee:EPICm"               # medial epicondyle
  # the study's virtual markers (IKSetup_2019.xml): midpoints, as the model defines them
  centijc7: ["Daphnee:STER", "Daphnee:T1"]
  centpxt8: ["Daphnee:XIPH", "Daphnee:T10"]
  centelbow: ["Daphnee:EPICl", "Daphnee:EPICm"]
  # forearm and hand (tsm-shoulder.markers.xml): bony landmarks fixed on the bones, skin
  # markers placed from the static frame by the scale settings' MarkerPlacer. STYLu, LARMl,
  # MEDH have gaps longer than 0.1 s (14, 45, 20 frames) and are not used.
  LARM_elb: "Daphnee:LARM_elb"       # olecranon
  STYLr: "Daphnee:STYLr"             # radial styloid
  STYLr_up: "Daphnee:STYLr_up"
  WRIST: "Daphnee:WRIST"
  LARMm: "Daphnee:LARMm"
  LARM_ant: "Daphnee:LARM_ant"
  INDEX: "Daphnee:INDEX"
  LATH: "Daphnee:LATH"
  LASTC: "Daphnee:LASTC"             # 4 frames at most missing: filled
frame:
  # this lab's axes (z up, the subject facing −x, right side +y) → OpenSim's (x forward, y up,
  # z to the right): x_m = −x_v, y_m = z_v, z_m = y_v
  matrix: [[-1, 0, 0], [0, 0, 1], [0, 1, 0]]
  # the sternal notch's first position onto the model's ij, rounded to the mm
  offset: [0.721, -0.599, -0.193]
  # the thorax, locked in the model, moves in the lab (STER 79 mm, T1 70 mm): every frame is
  # moved rigidly so that its ISB thorax frame (of IJ, PX, C7, T8: Wu et al. 2005) is the
  # model's at its default pose (tsm-shoulder's ij, px, c7, t8 in ground, m: the test checks
  # them); the recorded T1 and T10 lie along the spine from the model's C7 and T8
  register:
    method: isb_thorax
    markers:
      ij: [-0.00022, -0.00018, 0.00010]
      px: [0.03812, -0.17404, -0.01053]
      c7: [-0.09183, 0.05446, -0.00282]
      t8: [-0.14850, -0.12863, -0.01920]
gaps:
  max_gap_s: 0.1
emg:                                 # surface and intramuscular EMG (V, 2000 Hz) → the model's muscles
  DeltoideusClavicle_A: "Delt_ant.EMG1"
  DeltoideusScapula_M: "Delt_med.EMG2"
  DeltoideusScapula_P: "Delt_post.EMG3"
  BIC_long: "Biceps.EMG4"
  TRIlong: "Triceps.EMG5"
  TrapeziusClavicle_S: "Trap_sup.EMG6"
  TrapeziusScapula_I: "Trap_inf.EMG7"
  SerratusAnterior_M: "Gd_dent.EMG8"  # serratus anterior ("grand dentelé")
  Supraspinatus_A: "Supra.EMG9"
  Infraspinatus_I: "Infra.EMG10"
  Subscapularis_M: "Subscap.EMG11"
  PectoralisMajorThorax_M: "Pec.IM EMG12"
  LatissimusDorsi_M: "Gd_dors.IM EMG13"  # latissimus dorsi ("grand dorsal")
