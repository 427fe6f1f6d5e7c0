# Generated from models/opensim-arm26/arm26.osim by arm_dynamics.skeleton.body_description (the test
# test_skeleton_bodies.py keeps them equal). Joints = the model's coordinates with their
# .osim ranges (rad); plant kind osim_skeleton. Muscles: to come with the Hill MTU kind.
name: arm26
description: 'OpenSim arm26 (Holzbaur 2005; CC BY 3.0): shoulder and elbow of a human right arm, skeleton'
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
