# The forearm plant (K ch. 4, Table 4.1). Units SI, angles rad.
arm_dynamics:
  ros__parameters:
    model: forearm
    joint_names: [elbow]
    step_size: 0.001          # exchange step, s
    duration: 2.0             # K 4.4: every case runs 2 s
    initial_position: [0.0]   # θ(0), rad (0 = forearm vertical)
    initial_velocity: [0.0]
    inertia: 0.2              # I, kg m^2
    mass: 1.85                # m, kg
    gravity: 9.8              # g, m/s^2
    weight_lever_arm: 0.25    # l, m
    external_force: 0.0       # N at the wrist, + resists extension (case 5: 2 N)
    external_force_lever_arm: 0.30  # m; not in K, chosen (elbow-to-wrist distance)
    mode: lockstep
    lockstep_timeout: 10.0    # wall s before the plant names the silent node
