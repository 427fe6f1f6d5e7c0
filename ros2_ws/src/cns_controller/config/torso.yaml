# The torso CNS (K ch. 3 and 5). The controller kind (lyapunov, soft_constraint,
# bias_pole_placement) is chosen by the scenario; each kind's parameters and the internal model
# (Table 3.1, Table 5.1) are the body file's controllers section (bodies/torso.yaml).
cns_controller:
  ros__parameters:
    body: torso
    controller: bias_pole_placement
    reference_source: generator       # bias_pole_placement: or topic (/reference/joint_states, bag replay)
