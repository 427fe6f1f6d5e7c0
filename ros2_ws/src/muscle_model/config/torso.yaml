# The six torso muscles of K ch. 5 (Table 5.4 geometry, K 5.7 moments, K 5.8 forces).
muscle_model:
  ros__parameters:
    model: torso
    recruitment_gain: 8000.0          # K0, N (Table 5.1)
    viscosity: 80.0                   # B, N s/rad (Table 5.1)
    clip_negative_force: true         # muscles only pull
