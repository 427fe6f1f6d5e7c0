# Generated from models/limblab-monkey-arm/monkeyArm_current.osim by neuromuscular_bringup.osim_bodies (test_arm_bodies.py
# keeps it equal). Joints = the model's coordinates with their .osim ranges (rad).
name: limblab-arm
description: 'the seed''s macaque right arm (limblab, MIT): 7 coordinates of P Fig. 2.2, 39 MTUs of the
  .osim (Millard 2012 curves for its deprecated Schutte muscle)'
joints:
- name: shoulder_adduction
  lower: -1.74532925
  upper: 0.87266463
- name: shoulder_rotation
  lower: -1.3962634
  upper: 1.57079633
- name: shoulder_flexion
  lower: -1.30899694
  upper: 1.57079633
- name: elbow_flexion
  lower: 0.34906585
  upper: 2.44346095
- name: radial_pronation
  lower: -1.57079633
  upper: 1.57079633
- name: wrist_flexion
  lower: -1.30899694
  upper: 1.57079633
- name: wrist_abduction
  lower: -1.04719755
  upper: 0.78539816
plant:
  kind: osim_skeleton
  parameters:
    model_file: limblab-monkey-arm/monkeyArm_current.osim
muscles:
  kind: hill_mtu
  parameters:
    paths: limblab-monkey-arm
    curve_set: millard2012
  list:
  - name: abd_poll_longus
    spindle_law: heaviside
    spinal_row: abd_poll_longus
    max_isometric_force: 30.0
    optimal_fibre_length: 0.089754
    tendon_slack_length: 0.0285
    pennation_at_optimal: 0.0
  - name: anconeus
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 30.0
    optimal_fibre_length: 0.010206
    tendon_slack_length: 0.019627
    pennation_at_optimal: 0.0
  - name: bicep_lh
    spindle_law: heaviside
    spinal_row: biceps
    max_isometric_force: 58.2
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.070845
    pennation_at_optimal: 0.12217305
  - name: bicep_sh
    spindle_law: heaviside
    spinal_row: biceps
    max_isometric_force: 38.7
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.042526
    pennation_at_optimal: 0.0
  - name: brachialis
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 135.6
    optimal_fibre_length: 0.057
    tendon_slack_length: 0.03502
    pennation_at_optimal: 0.0
  - name: brachioradialis
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 38.7
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.04335
    pennation_at_optimal: 0.0
  - name: coracobrachialis
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 38.7
    optimal_fibre_length: 0.085942
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.2268928
  - name: deltoid_ant
    spindle_law: heaviside
    spinal_row: deltoid
    max_isometric_force: 135.6
    optimal_fibre_length: 0.0455
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.0
  - name: deltoid_med
    spindle_law: heaviside
    spinal_row: deltoid
    max_isometric_force: 116.1
    optimal_fibre_length: 0.051036
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.34906585
  - name: deltoid_pos
    spindle_law: heaviside
    spinal_row: deltoid
    max_isometric_force: 406.5
    optimal_fibre_length: 0.06898635
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.0
  - name: dorsoepitrochlearis
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 44.8
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.039172
    pennation_at_optimal: 0.0
  - name: ext_carpi_rad_longus
    spindle_law: heaviside
    spinal_row: ext_carpi_radialis
    max_isometric_force: 72.0
    optimal_fibre_length: 0.1173
    tendon_slack_length: 0.055
    pennation_at_optimal: 0.1553343
  - name: ext_carp_rad_brevis
    spindle_law: heaviside
    spinal_row: ext_carpi_radialis
    max_isometric_force: 30.0
    optimal_fibre_length: 0.1225
    tendon_slack_length: 0.0365
    pennation_at_optimal: 0.01745329
  - name: ext_carpi_ulnaris
    spindle_law: heaviside
    spinal_row: ext_carpi_ulnaris
    max_isometric_force: 30.0
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.050385
    pennation_at_optimal: 0.06108652
  - name: ext_digitorum
    spindle_law: heaviside
    spinal_row: ext_digitorum
    max_isometric_force: 30.0
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.0457
    pennation_at_optimal: 0.05235988
  - name: ext_digiti
    spindle_law: heaviside
    spinal_row: ext_digiti
    max_isometric_force: 30.0
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.0603
    pennation_at_optimal: 0.04537856
  - name: ext_indicis
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 30.0
    optimal_fibre_length: 0.044047
    tendon_slack_length: 0.030981
    pennation_at_optimal: 0.10995574
  - name: flex_carpi_radialis
    spindle_law: heaviside
    spinal_row: flex_carpi_radialis
    max_isometric_force: 60.0
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.042532
    pennation_at_optimal: 0.05410521
  - name: flex_carpi_ulnaris
    spindle_law: heaviside
    spinal_row: flex_carpi_ulnaris
    max_isometric_force: 96.0
    optimal_fibre_length: 0.044632
    tendon_slack_length: 0.122492
    pennation_at_optimal: 0.21118484
  - name: flex_digit_profundus
    spindle_law: heaviside
    spinal_row: flex_digit_profundus
    max_isometric_force: 30.0
    optimal_fibre_length: 0.06132958
    tendon_slack_length: 0.04029373
    pennation_at_optimal: 0.12042772
  - name: flex_digit_superficialis
    spindle_law: heaviside
    spinal_row: flex_digit_superficialis
    max_isometric_force: 30.0
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.072174
    pennation_at_optimal: 0.09599311
  - name: flex_poll_longus
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 30.0
    optimal_fibre_length: 0.028065
    tendon_slack_length: 0.060818
    pennation_at_optimal: 0.12095132
  - name: infraspinatus
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 174.3
    optimal_fibre_length: 0.049413
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.26179939
  - name: lat_dorsi_sup
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 129.0
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.0
  - name: lat_dorsi_cen
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 129.0
    optimal_fibre_length: 0.1119
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.0
  - name: lat_dorsi_inf
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 129.0
    optimal_fibre_length: 0.1225
    tendon_slack_length: 0.0087
    pennation_at_optimal: 0.0
  - name: palmaris_longus
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 27.0
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.023407
    pennation_at_optimal: 0.06108652
  - name: pectoralis_sup
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 154.8
    optimal_fibre_length: 0.0541
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.0
  - name: pectoralis_inf
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 116.1
    optimal_fibre_length: 0.0648
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.0
  - name: pronator_quad
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 33.3
    optimal_fibre_length: 0.025284
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.1727876
  - name: pronator_teres
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 48.3
    optimal_fibre_length: 0.0416
    tendon_slack_length: 0.01254
    pennation_at_optimal: 0.2268928
  - name: subscapularis
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 290.4
    optimal_fibre_length: 0.05239
    tendon_slack_length: 0.008831
    pennation_at_optimal: 0.38397244
  - name: supinator
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 30.0
    optimal_fibre_length: 0.045107
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.29670597
  - name: supraspinatus
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 135.0
    optimal_fibre_length: 0.069278
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.26179939
  - name: teres_major
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 77.4
    optimal_fibre_length: 0.0815
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.2443461
  - name: teres_minor
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 174.0
    optimal_fibre_length: 0.04029481
    tendon_slack_length: 0.002
    pennation_at_optimal: 0.20943951
  - name: tricep_lat
    spindle_law: heaviside
    spinal_row: triceps
    max_isometric_force: 135.6
    optimal_fibre_length: 0.122492
    tendon_slack_length: 0.018409
    pennation_at_optimal: 0.36651914
  - name: tricep_lon
    spindle_law: heaviside
    spinal_row: triceps
    max_isometric_force: 116.1
    optimal_fibre_length: 0.106152
    tendon_slack_length: 0.036031
    pennation_at_optimal: 0.54105207
  - name: tricep_sho
    spindle_law: heaviside
    spinal_row: triceps
    max_isometric_force: 135.6
    optimal_fibre_length: 0.093578
    tendon_slack_length: 0.010198
    pennation_at_optimal: 0.31415927
controllers:
  excitation_pattern:
    excitation:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    pulse_excitation:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
  computed_muscle_control: {}
default_controller: excitation_pattern
