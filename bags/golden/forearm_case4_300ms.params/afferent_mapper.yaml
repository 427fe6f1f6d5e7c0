afferent_mapper:
  ros__parameters:
    body: forearm
    segments:
    - C5
    - C6
    - C7
    - C8
    - T1
