# The forearm plant (K ch. 4, Table 4.1 in the body file neuromuscular_common/bodies/forearm.yaml).
# Units SI, angles rad.
arm_dynamics:
  ros__parameters:
    body: forearm
    step_size: 0.001          # exchange step, s
    duration: 2.0             # K 4.4: every case runs 2 s
    initial_position: [0.0]   # θ(0), rad (0 = forearm vertical)
    initial_velocity: [0.0]
    external_force: [0.0]     # N at the wrist, + resists extension (case 5: 2 N)
    mode: lockstep
    lockstep_timeout: 10.0    # wall s before the plant names the silent node
