# Any body at a constant excitation: every muscle at 0.2 from the body's default pose, so a
# new body (nmloop model import) can be seen moving in one command:
#   nmloop run body-excitation --body DIR/NAME.yaml      (or --body NAME, a body on the path)
# The excitation and the start are written once for any number of muscles and joints (a
# number for every muscle, the .osim's default values: scenarios.SCALAR_PER_ENTITY and
# DEFAULT_POSE). The muscles start at activation 0.05, OpenSim's default_activation (what
# its forward simulation starts from: tools/opensim/tsm_forward_reference.py). No spinal map
# role: an imported body's muscles need not have rows of P Table 3.3.
description: "any body (--body): every muscle at constant excitation 0.2 from the default pose"
body: arm26
controller: excitation_pattern
roles: [plant, muscles, sensors, cns]
step_size: 0.001
duration: 0.3
parameters:
  arm_dynamics:
    initial_position: default_pose
    initial_velocity: 0.0
  muscle_model:
    initial_activation: 0.05
  cns_controller:
    excitation: 0.2
    pulse_excitation: 0.0
    excitation_file: ""
default_case: 1
cases:
  1:
    description: "every muscle at excitation 0.2 for 0.3 s from the default pose"
