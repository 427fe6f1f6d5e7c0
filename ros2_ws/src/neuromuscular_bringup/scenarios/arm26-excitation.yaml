# OpenSim's arm26 (six Thelen 2003 MTUs on its wrapped paths, as polynomial surrogates) driven
# by prescribed excitations: the forward half of the primate-arm chain of P ch. 2-3
# (excitation → activation → MTU forces → skeleton → afferents → spinal segments). The same
# scenario as arm-excitation on another body: only the body and its excitation file differ.
description: "arm26: prescribed excitations → Hill MTUs → skeleton → Ia/II/Ib → C5-T1 map"
body: arm26
controller: excitation_pattern
roles: [plant, muscles, sensors, cns, mapper]
step_size: 0.001
duration: 1.0
parameters:
  arm_dynamics:
    initial_position: [0.0, 0.3]
    initial_velocity: [0.0, 0.0]
  muscle_model:
    initial_activation: 0.05
default_case: 1
cases:
  1:
    description: "reach: triphasic shoulder and elbow flexion from models/excitations/arm26-reach.sto"
    set:
      muscle_model:
        initial_activation: 0.02
      cns_controller:
        excitation_file: excitations/arm26-reach.sto
  2:
    description: "elbow flexion: BIClong, BICshort and BRA excited to 0.3 from 0.1 to 0.5 s over a 0.05 baseline"
    set:
      cns_controller:
        excitation: [0.05, 0.05, 0.05, 0.05, 0.05, 0.05]
        pulse_excitation: [0.0, 0.0, 0.0, 0.25, 0.25, 0.25]
        pulse_start: 0.1
        pulse_end: 0.5
