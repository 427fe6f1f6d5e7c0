muscle_model:
  ros__parameters:
    body: forearm
