# Generated from models/limblab-monkey-arm/monkeyArm_current.osim by arm_dynamics.skeleton.body_description (the test
# test_skeleton_bodies.py keeps them equal). Joints = the model's coordinates with their
# .osim ranges (rad); plant kind osim_skeleton. Muscles: to come with the Hill MTU kind.
name: limblab-arm
description: 'the seed''s macaque right arm (limblab, MIT): 7 coordinates of P Fig. 2.2, skeleton'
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
