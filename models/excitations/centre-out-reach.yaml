# The built-in reach of `arm-excitation` (written to centre-out-reach.sto by
# tools/excitations/reach_pattern.py; a test keeps the two equal). The seed's centre-out task
# (P 2.2: ≈ 1 s, shoulder and elbow flexion) as open-loop excitations with the triphasic
# shape of fast goal-directed movements (Hallett, Shahani & Young 1975, J Neurol Neurosurg
# Psychiatry 38:1154): a first agonist burst accelerates, an antagonist burst brakes, a second
# agonist burst and then a tonic agonist level hold the arm at the target against gravity.
# Groups by the sign of the moment arms at the start pose (nmloop inspect macaque-arm
# --q 0 0 0.3 1.2 0 0 0): shoulder/elbow flexors are the agonists, extensors the antagonists.
# Levels and timings are this project's choice (the seed publishes no excitations).
body: macaque-arm          # only for the column order and names (limblab-arm shares them)
sample_rate: 100.0         # Hz, the seed's kinematic rate
duration: 1.0              # s
background: 0.02           # every muscle, the whole time
groups:
  agonist: [deltoid_ant, pectoralis_sup, pectoralis_inf, coracobrachialis, supraspinatus,
            bicep_lh, bicep_sh, brachialis, brachioradialis]
  antagonist: [deltoid_pos, teres_major, lat_dorsi_sup, lat_dorsi_cen, lat_dorsi_inf,
               tricep_lat, tricep_lon, tricep_sho, anconeus, dorsoepitrochlearis]
phases:                    # burst: raised cosine from start to end, peak at the middle;
                           # hold: raised-cosine rise over `rise` s from start, then level
  - {group: agonist, kind: burst, start: 0.10, end: 0.22, peak: 0.30}
  - {group: antagonist, kind: burst, start: 0.19, end: 0.31, peak: 0.20}
  - {group: agonist, kind: burst, start: 0.29, end: 0.39, peak: 0.15}
  - {group: agonist, kind: hold, start: 0.30, rise: 0.08, level: 0.06}
