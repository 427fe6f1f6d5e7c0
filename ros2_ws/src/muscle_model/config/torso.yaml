# The six torso muscles of K ch. 5 (Table 5.4 geometry, K 5.7 moments, K 5.8 forces): listed
# with their parameters in the body file neuromuscular_common/bodies/torso.yaml.
muscle_model:
  ros__parameters:
    body: torso
