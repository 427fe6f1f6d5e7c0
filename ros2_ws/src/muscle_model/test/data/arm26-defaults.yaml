# arm26 as the hill_mtu tests drive it: OpenSim's arm26 (models/opensim-arm26) with the curve
# set's defaults (none of the muscles' own .osim properties, the kind's rigid tendon and seed
# activation) on the OpenSim-sampled path surrogate opensim-arm26 — the body shipped as arm26
# before it was re-made by nmloop model import (bodies/arm26/: these MTUs on the import's own fit).
# (neuromuscular_bringup.model_import.body_description(..., own_properties=False) of the model.)
name: arm26-defaults
description: 'OpenSim arm26 (Holzbaur 2005; CC BY 3.0): shoulder and elbow of a human right arm, six Thelen
  2003 MTUs'
joints:
- name: r_shoulder_elev
  lower: -1.57079633
  upper: 3.14159265
- name: r_elbow_flex
  lower: 0.0
  upper: 2.26892803
plant:
  kind: osim_skeleton
  parameters:
    model_file: opensim-arm26/arm26.osim
    ligament_stiffness: 500.0
muscles:
  kind: hill_mtu
  parameters:
    paths: opensim-arm26
    curve_set: thelen2003
  list:
  - name: TRIlong
    spindle_law: heaviside
    spinal_row: triceps
    max_isometric_force: 798.52
    optimal_fibre_length: 0.134
    tendon_slack_length: 0.143
    pennation_at_optimal: 0.20943951
  - name: TRIlat
    spindle_law: heaviside
    spinal_row: triceps
    max_isometric_force: 624.3
    optimal_fibre_length: 0.1138
    tendon_slack_length: 0.098
    pennation_at_optimal: 0.15707963
  - name: TRImed
    spindle_law: heaviside
    spinal_row: triceps
    max_isometric_force: 624.3
    optimal_fibre_length: 0.1138
    tendon_slack_length: 0.0908
    pennation_at_optimal: 0.15707963
  - name: BIClong
    spindle_law: heaviside
    spinal_row: biceps
    max_isometric_force: 624.3
    optimal_fibre_length: 0.1157
    tendon_slack_length: 0.2723
    pennation_at_optimal: 0.0
  - name: BICshort
    spindle_law: heaviside
    spinal_row: biceps
    max_isometric_force: 435.56
    optimal_fibre_length: 0.1321
    tendon_slack_length: 0.1923
    pennation_at_optimal: 0.0
  - name: BRA
    spindle_law: heaviside
    spinal_row: null
    max_isometric_force: 987.26
    optimal_fibre_length: 0.0858
    tendon_slack_length: 0.0535
    pennation_at_optimal: 0.0
controllers:
  excitation_pattern:
    excitation:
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
  computed_muscle_control: {}
default_controller: excitation_pattern
