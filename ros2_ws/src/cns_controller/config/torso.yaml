# The torso CNS (K ch. 3 and 5); executable torso_cns_node. Internal model = Table 3.1.
cns_controller:
  ros__parameters:
    model: torso
    law: lyapunov                     # lyapunov (K 3.73) | soft (K 3.99) | muscles (K 5.5)
    reference_source: generator       # law muscles: generator (quintic) | topic (/reference/joint_states, bag replay)
    mass: 41.0
    base_to_com: 0.42
    principal_inertia: [2.7, 0.4, 2.7]
    gravity: 9.81
    position_gain: [100.0, 100.0, 100.0]   # K1 (K 3.80); K2 = J0
    soft_sagittal_stiffness: 53.24    # S12, N m/rad
    soft_coronal_stiffness: 13.3      # S22, N m/rad
    soft_damping: 2.7                 # K, N m s/rad
    soft_c0: 22.6                     # C0 as printed
    soft_g0: 0.9                      # G0, m/s^2
    target_position: [0.2, 0.0, 0.0]  # muscles: target theta, rad
    reference_start: [0.0, 0.0, 0.0]
    reference_duration: 0.5           # s, quintic (Fig. 5.9)
    recruitment_gain: 8000.0          # K0, N (Table 5.1)
    muscle_stiffness: 38.26           # K, N/rad
    muscle_viscosity: 80.0            # B, N s/rad
    spindle_position_gain: 0.1546     # Ksp, 1/rad
    spindle_velocity_gain: 0.01       # Bsp, s/rad
    design_gravity_moment: 176.1      # N m, the pole-placement model of K ch. 5
    design_base_inertia: [10.0, 0.4, 10.0]
    sagittal_poles: [-2.128, -2.128]  # -> k1 = 0.0383, k2 = 0.018 (K 5.5)
    transversal_poles: [-20.0, -46.37]  # spindle loop alone: -9.62, -46.37 (Table 5.3b)
    coronal_poles: [-2.128, -2.128]
