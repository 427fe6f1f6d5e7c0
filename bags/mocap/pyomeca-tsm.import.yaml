# nmloop import: what was read, mapped and filled (neuromuscular_bringup.mocap.importer)
source: data/vicon-pyomeca/markers_analogs.c3d
format: c3d
mapping: data/vicon-pyomeca/tsm-shoulder.mapping.yaml
frames: 580
rate_hz: 100.0
duration_s: 5.79
markers:
  ij:
  - Daphnee:STER
  px:
  - Daphnee:XIPH
  c7:
  - Daphnee:T1
  t8:
  - Daphnee:T10
  sc:
  - Daphnee:CLAV_SC
  ac:
  - Daphnee:CLAV_AC
  aa:
  - Daphnee:SCAP_AA
  ts:
  - Daphnee:SCAP_RS
  ai:
  - Daphnee:SCAP_IA
  EpL:
  - Daphnee:EPICl
  EpM:
  - Daphnee:EPICm
  centijc7:
  - Daphnee:STER
  - Daphnee:T1
  centpxt8:
  - Daphnee:XIPH
  - Daphnee:T10
  centelbow:
  - Daphnee:EPICl
  - Daphnee:EPICm
  LARM_elb:
  - Daphnee:LARM_elb
  STYLr:
  - Daphnee:STYLr
  STYLr_up:
  - Daphnee:STYLr_up
  WRIST:
  - Daphnee:WRIST
  LARMm:
  - Daphnee:LARMm
  LARM_ant:
  - Daphnee:LARM_ant
  INDEX:
  - Daphnee:INDEX
  LATH:
  - Daphnee:LATH
  LASTC:
  - Daphnee:LASTC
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
  - 0.721
  - -0.599
  - -0.193
registration:
  method: isb_thorax
  markers:
  - ij
  - px
  - c7
  - t8
  rms_mm:
    mean: 53.901771638851564
    max: 59.142621587573515
max_gap_s: 0.1
gaps_filled:
- 'marker LASTC (recorded Daphnee:LASTC): 4 frames missing, frames 119-122 (t = 1.180-1.210 s)'
- 'marker LASTC (recorded Daphnee:LASTC): 4 frames missing, frames 150-153 (t = 1.490-1.520 s)'
- 'marker LASTC (recorded Daphnee:LASTC): 1 frames missing, frames 167-167 (t = 1.660-1.660 s)'
- 'marker LASTC (recorded Daphnee:LASTC): 1 frames missing, frames 169-169 (t = 1.680-1.680 s)'
- 'marker LASTC (recorded Daphnee:LASTC): 2 frames missing, frames 171-172 (t = 1.700-1.710 s)'
- 'marker LASTC (recorded Daphnee:LASTC): 3 frames missing, frames 178-180 (t = 1.770-1.790 s)'
- 'marker LASTC (recorded Daphnee:LASTC): 4 frames missing, frames 184-187 (t = 1.830-1.860 s)'
- 'marker LASTC (recorded Daphnee:LASTC): 4 frames missing, frames 189-192 (t = 1.880-1.910 s)'
emg:
  DeltoideusClavicle_A: Delt_ant.EMG1
  DeltoideusScapula_M: Delt_med.EMG2
  DeltoideusScapula_P: Delt_post.EMG3
  BIC_long: Biceps.EMG4
  TRIlong: Triceps.EMG5
  TrapeziusClavicle_S: Trap_sup.EMG6
  TrapeziusScapula_I: Trap_inf.EMG7
  SerratusAnterior_M: Gd_dent.EMG8
  Supraspinatus_A: Supra.EMG9
  Infraspinatus_I: Infra.EMG10
  Subscapularis_M: Subscap.EMG11
  PectoralisMajorThorax_M: Pec.IM EMG12
  LatissimusDorsi_M: Gd_dors.IM EMG13
emg_rate_hz: 2000.0
bag: bags/mocap/pyomeca-tsm
messages:
  /mocap/markers: 580
  /mocap/emg: 11600
