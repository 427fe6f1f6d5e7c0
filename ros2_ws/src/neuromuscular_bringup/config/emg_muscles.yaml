# EMG channel → model muscles, for the EMG comparison of `nmloop report` (P 2.2, P 2.22;
# neuromuscular_bringup/emg_comparison.py).
#
# Keys are channel labels; a bag's /mocap/emg entity matches by the part of its label before
# the first '.', case-insensitive (the C3D of data/vicon-pyomeca labels its analogs
# "Delt_ant.EMG1", "Biceps.EMG4", "Pec.IM EMG12", "Gd_dors.IM EMG13", ...; its README lists
# them). `muscles` may name muscles of several bodies: the ones the bag's /muscle/state holds
# are used (macaque-arm and limblab-arm names first, then OpenSim arm26's). `combine`: how
# several muscles make the one signal an electrode sees — max_force_weighted
# (Σ F_max a / Σ F_max: the electrode samples motor units across the whole muscle, and F_max ∝
# PCSA measures each part's share), mean, or max. A channel with no muscle is not modelled and
# is left out of the comparison (listed here so that the choice is visible).
channels:
  Delt_ant:
    muscles: [deltoid_ant]
  Delt_med:
    muscles: [deltoid_med]
  Delt_post:
    muscles: [deltoid_pos]
  Biceps:
    muscles: [bicep_lh, bicep_sh, BIClong, BICshort]
    note: surface electrode over the muscle belly records both heads
  Triceps:
    muscles: [tricep_lat, tricep_lon, tricep_sho, TRIlong, TRIlat, TRImed]
    note: one electrode for the three heads (tricep_sho = the seed's medial head)
  Pec:
    muscles: [pectoralis_sup, pectoralis_inf]
    note: pectoralis major, the model's two parts
  Infra:
    muscles: [infraspinatus]
  Subscap:
    muscles: [subscapularis]
  Supra:
    muscles: [supraspinatus]
  Gd_dors:
    muscles: [lat_dorsi_sup, lat_dorsi_cen, lat_dorsi_inf]
    note: latissimus dorsi ("grand dorsal"), the model's three parts
  Trap_sup:
    muscles: []
    note: trapezius is not in the arm models (scapula fixed)
  Trap_inf:
    muscles: []
    note: trapezius is not in the arm models (scapula fixed)
  Gd_dent:
    muscles: []
    note: serratus anterior ("grand dentelé") is not in the arm models
