# The torso of K ch. 3 and 5: one rigid body on the hip, three Euler angles (K 3.1), and six
# identical muscles in three antagonist pairs (Table 5.4 geometry, K 5.7-5.9).
# Joint state: theta1..3 = Euler angles, velocity = their rates; effort = body-axes torque N.
name: torso
description: "K ch. 3/5: 3-DoF torso on the hip, six muscles in three antagonist pairs"
definitions:
  table_3_1: &table_3_1
    mass: 41.0                   # m, kg
    base_to_com: 0.42            # l, m
    principal_inertia: [2.7, 0.4, 2.7]   # J1, J2, J3 about the centre of mass, kg m^2
    gravity: 9.81                # m/s^2 (Table 3.1's 405 N would be 9.88)
  table_5_1: &table_5_1
    recruitment_gain: 8000.0     # K0, N
    muscle_stiffness: 38.26      # K, N/rad
    muscle_viscosity: 80.0       # B, N s/rad
    spindle_position_gain: 0.1546   # Ksp, 1/rad
    spindle_velocity_gain: 0.01  # Bsp, s/rad
joints:
  - {name: theta1}               # sagittal (flexion), rotation about body X
  - {name: theta2}               # transversal (self-rotation), body Y
  - {name: theta3}               # coronal (lateral bending), body Z
plant:
  kind: torso
  parameters: *table_3_1
muscles:
  kind: torso_linear_hill        # Table 5.4 geometry; the list order is Table 5.4's
  parameters:
    recruitment_gain: 8000.0     # K0, N (Table 5.1)
    viscosity: 80.0              # B, N s/rad (Table 5.1)
    clip_negative_force: true
  list:
    - {name: rectus_abdominis, joint: theta1, spindle_law: stretched_side}
    - {name: sacrospinalis, joint: theta1, spindle_law: stretched_side}
    - {name: right_lateral_flexor, joint: theta3, spindle_law: stretched_side}
    - {name: left_lateral_flexor, joint: theta3, spindle_law: stretched_side}
    - {name: right_transverse, joint: theta2, spindle_law: stretched_side}
    - {name: left_transverse, joint: theta2, spindle_law: stretched_side}
antagonist_pairs:
  - [rectus_abdominis, sacrospinalis]
  - [right_lateral_flexor, left_lateral_flexor]
  - [right_transverse, left_transverse]
controllers:
  lyapunov:                      # K 3.73: body torque on /cns/joint_torques
    <<: *table_3_1
    position_gain: [100.0, 100.0, 100.0]   # K1 (K 3.80); K2 = J0
  soft_constraint:               # K 3.99 (also the feedback of the hard-stop case)
    gravity: 9.81
  bias_pole_placement:           # K 5.5: bias + pole-placed feedback to the six muscles
    <<: [*table_3_1, *table_5_1]
    design_gravity_moment: 176.1 # N m, the pole-placement model of K ch. 5 (Table 3.1: 168.9)
    design_base_inertia: [10.0, 0.4, 10.0]
default_controller: bias_pole_placement
analysis: torso_linear
