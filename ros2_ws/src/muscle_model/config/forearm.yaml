# Flexor/extensor pair of K ch. 4: linear Hill muscles (K 4.3), reciprocal drive (K 4.7-4.8).
muscle_model:
  ros__parameters:
    model: forearm
    muscle_names: [biceps, triceps]
    joint_name: elbow
    moment_arms: [-0.05, 0.05]        # m; flexor -a, extensor +a (K Table 4.1: a = 0.05)
    resting_lengths: [0.1157, 0.134]  # m; not in K (OpenSim upper-limb BIClong/TRIlong)
    recruitment_gain: 8000.0          # F0, N (K Table 4.2)
    viscosity: 80.0                   # B, N s/m
    clip_negative_force: true         # muscles only pull
