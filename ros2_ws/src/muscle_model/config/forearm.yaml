# The muscles of K ch. 4 (linear Hill, K 4.3): listed with their parameters in the body file
# neuromuscular_common/bodies/forearm.yaml; add a line here to override one for a run.
muscle_model:
  ros__parameters:
    body: forearm
