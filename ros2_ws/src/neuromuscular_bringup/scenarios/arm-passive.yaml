# The seed's macaque arm (P ch. 2) as a passive plant: the skeleton of the limblab model,
# released at rest from the pose below, under gravity, with the seed's joint dampers and the
# ligament springs beyond the joint ranges (P ch. 2). No muscles yet (they come with the
# Hill-type MTU kind); the scenario shows the 7-DoF Pinocchio plant in the graph.
description: "P ch. 2: the macaque arm's skeleton released under gravity, dampers and ligaments (no muscles yet)"
body: limblab-arm
roles: [plant]
step_size: 0.001
duration: 1.0
cases:
  1:
    description: "released from shoulder flexion 0.5 rad, elbow 1.2 rad, the other joints at 0"
    set:
      arm_dynamics:
        initial_position: [0.0, 0.0, 0.5, 1.2, 0.0, 0.0, 0.0]
        initial_velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
