# nmloop import: what was read, mapped and filled (neuromuscular_bringup.mocap.importer)
source: data/vicon-pyomeca/markers_analogs.c3d
format: c3d
mapping: data/vicon-pyomeca/macaque-arm.mapping.yaml
frames: 580
rate_hz: 100.0
duration_s: 5.79
markers:
  Shoulder_JC:
  - Daphnee:ACRO_tip
  Marker_8:
  - Daphnee:DELT
  Marker_7:
  - Daphnee:ARMl
  Elbow_JC:
  - Daphnee:EPICl
  - Daphnee:EPICm
  Marker_6:
  - Daphnee:LARM_elb
  Marker_4:
  - Daphnee:STYLr
  Marker_5:
  - Daphnee:WRIST
  Marker_2:
  - Daphnee:LATH
  Marker_3:
  - Daphnee:LASTC
  Marker_1:
  - Daphnee:INDEX
frame:
  matrix:
  - - -1.0
    - 0.0
    - 0.0
  - - 0.0
    - 0.0
    - 1.0
  - - 0.0
    - 1.0
    - 0.0
  offset:
  - 0.718
  - -0.674
  - -0.348
max_gap_s: 0.1
gaps_filled:
- 'marker Marker_3 (recorded Daphnee:LASTC): 4 frames missing, frames 119-122 (t = 1.180-1.210 s)'
- 'marker Marker_3 (recorded Daphnee:LASTC): 4 frames missing, frames 150-153 (t = 1.490-1.520 s)'
- 'marker Marker_3 (recorded Daphnee:LASTC): 1 frames missing, frames 167-167 (t = 1.660-1.660 s)'
- 'marker Marker_3 (recorded Daphnee:LASTC): 1 frames missing, frames 169-169 (t = 1.680-1.680 s)'
- 'marker Marker_3 (recorded Daphnee:LASTC): 2 frames missing, frames 171-172 (t = 1.700-1.710 s)'
- 'marker Marker_3 (recorded Daphnee:LASTC): 3 frames missing, frames 178-180 (t = 1.770-1.790 s)'
- 'marker Marker_3 (recorded Daphnee:LASTC): 4 frames missing, frames 184-187 (t = 1.830-1.860 s)'
- 'marker Marker_3 (recorded Daphnee:LASTC): 4 frames missing, frames 189-192 (t = 1.880-1.910 s)'
emg:
  deltoid_ant: Delt_ant.EMG1
  deltoid_med: Delt_med.EMG2
  deltoid_pos: Delt_post.EMG3
  bicep_lh: Biceps.EMG4
  tricep_lon: Triceps.EMG5
  infraspinatus: Infra.EMG10
  subscapularis: Subscap.EMG11
  supraspinatus: Supra.EMG9
  pectoralis_sup: Pec.IM EMG12
  lat_dorsi_cen: Gd_dors.IM EMG13
emg_rate_hz: 2000.0
bag: bags/mocap/pyomeca-arm
messages:
  /mocap/markers: 580
  /mocap/emg: 11600
