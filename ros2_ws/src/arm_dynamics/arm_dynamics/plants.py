"""The plants a plant node can run, with their parameter tables (ROS-free).

``PLANT_PARAMETERS[model]`` lists the parameters of each model; ``build_plant(model, values)``
builds it. The plant node and the in-process runner both go through here.
"""
from __future__ import annotations

from typing import Any, Mapping

from neuromuscular_common.parameters import (Param, check_choice, check_finite, check_float_list,
                                             check_names, check_non_negative, check_positive,
                                             check_string_list)

from .forearm import ForearmParameters, ForearmPlant

PLANT_PARAMETERS: dict[str, dict[str, Param]] = {
    "forearm": {
        "inertia": Param(0.2, check_positive, "I, moment of inertia about the elbow, kg m^2 (K Table 4.1)"),
        "mass": Param(1.85, check_positive, "m, forearm mass, kg (K Table 4.1)"),
        "gravity": Param(9.8, check_non_negative, "g, m/s^2 (K Table 4.1)"),
        "weight_lever_arm": Param(0.25, check_positive, "l, elbow to centre of mass, m (K Table 4.1)"),
        "external_force": Param(0.0, check_finite, "F_ext at the wrist, N, + resists extension (K 4.4 case 5)"),
        "external_force_lever_arm": Param(0.30, check_positive, "elbow to wrist, m (not in K: chosen)"),
    },
}


#: Parameters of the plant node itself, whatever the model.
PLANT_NODE_PARAMETERS: dict[str, Param] = {
    "model": Param("forearm", check_choice(*PLANT_PARAMETERS), "plant model"),
    "joint_names": Param(["elbow"], check_names, "joint names, in state order"),
    "step_size": Param(0.001, check_positive, "exchange step, s"),
    "duration": Param(2.0, check_positive, "run length, s (steps 0..duration/step_size)"),
    "initial_position": Param([0.0], check_float_list, "q(0), rad"),
    "initial_velocity": Param([0.0], check_float_list, "q_dot(0), rad/s"),
    "mode": Param("lockstep", check_choice("lockstep", "free_running"), "stepping mode"),
    "lockstep_participants": Param([""], check_string_list,
                                   "'node:/topic[:max_lag_steps]' the plant waits for"),
    "lockstep_timeout": Param(10.0, check_positive, "wall s to wait for a step's answers"),
    "expected_subscribers": Param(0, None, "wait for this many /joint_states subscribers"),
    "startup_timeout": Param(30.0, check_positive, "wall s to wait for the graph to be ready"),
    "real_time_factor": Param(1.0, check_positive, "free_running: sim s per wall s"),
    "progress_every": Param(0.25, check_non_negative, "print progress every this many sim s"),
}


def plant_node_parameters(model: str) -> dict[str, Param]:
    """Every parameter of a plant node running ``model``."""
    return {**PLANT_NODE_PARAMETERS, **PLANT_PARAMETERS[model]}


def build_plant(model: str, values: Mapping[str, Any]) -> ForearmPlant:
    """Build the plant ``model`` from its validated parameter values."""
    if model == "forearm":
        params = ForearmParameters(inertia=values["inertia"], mass=values["mass"],
                                   gravity=values["gravity"],
                                   weight_lever_arm=values["weight_lever_arm"],
                                   external_force_lever_arm=values["external_force_lever_arm"])
        return ForearmPlant(params, external_force=values["external_force"])
    raise ValueError(f"unknown plant model {model!r}; known: {sorted(PLANT_PARAMETERS)}")
