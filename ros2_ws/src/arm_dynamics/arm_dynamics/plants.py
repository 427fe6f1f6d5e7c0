"""The plants a plant node can run, with their parameter tables (ROS-free).

``PLANT_PARAMETERS[model]`` lists the parameters of each model; ``build_plant(model, values)``
builds it. The plant node and the in-process runner both go through here.
"""
from __future__ import annotations

from typing import Any, Mapping

from neuromuscular_common.parameters import (Param, check_choice, check_finite, check_float_list,
                                             check_names, check_non_negative, check_positive,
                                             ParameterError,
                                             check_string_list)

from .forearm import ForearmParameters, ForearmPlant
from .torso import TorsoParameters, TorsoPlant
from .torso_joints import TorsoJointPlant


def _check_three(name: str, values: Any) -> list[float]:
    values = check_float_list(name, values)
    if len(values) != 3 or any(v <= 0 for v in values):
        raise ParameterError(f"parameter '{name}' = {values} must be three positive numbers")
    return values

PLANT_PARAMETERS: dict[str, dict[str, Param]] = {
    "forearm": {
        "inertia": Param(0.2, check_positive, "I, moment of inertia about the elbow, kg m^2 (K Table 4.1)"),
        "mass": Param(1.85, check_positive, "m, forearm mass, kg (K Table 4.1)"),
        "gravity": Param(9.8, check_non_negative, "g, m/s^2 (K Table 4.1)"),
        "weight_lever_arm": Param(0.25, check_positive, "l, elbow to centre of mass, m (K Table 4.1)"),
        "external_force": Param(0.0, check_finite, "F_ext at the wrist, N, + resists extension (K 4.4 case 5)"),
        "external_force_lever_arm": Param(0.30, check_positive, "elbow to wrist, m (not in K: chosen)"),
    },
    "torso": {
        "mass": Param(41.0, check_positive, "m, torso mass, kg (K Table 3.1)"),
        "base_to_com": Param(0.42, check_positive, "l, hip (base) to centre of mass, m (K Table 3.1)"),
        "principal_inertia": Param([2.7, 0.4, 2.7], _check_three,
                                   "J1, J2, J3 about the centre of mass, kg m^2 (K Table 3.1)"),
        "gravity": Param(9.81, check_non_negative, "g, m/s^2"),
        "gravity_moment": Param(0.0, check_non_negative,
                                "m g l override, N m (0: m g l of the above; 176.1 = K ch. 5 tables)"),
        "formulation": Param("eliminated", check_choice("eliminated", "reactions"),
                             "eliminated (K 3.72) or reactions (K 3.57) equations of motion"),
        "self_rotation_stop": Param(False, None, "hard unilateral stop theta2 >= 0 (K 3.82-3.91)"),
        "restitution": Param(0.0, check_non_negative, "coefficient of restitution at the stop (0: plastic)"),
    },
}


#: Parameters of the plant node itself, whatever the model.
PLANT_NODE_PARAMETERS: dict[str, Param] = {
    "model": Param("forearm", check_choice(*PLANT_PARAMETERS), "plant model"),
    "joint_names": Param(["elbow"], check_names, "joint names, in state order"),
    "torque_topic": Param("/muscle/joint_torques",
                          check_choice("/muscle/joint_torques", "/cns/joint_torques"),
                          "JointState topic whose effort drives the plant"),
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


def build_plant(model: str, values: Mapping[str, Any]) -> ForearmPlant | TorsoJointPlant:
    """Build the plant ``model`` from its validated parameter values."""
    if model == "forearm":
        params = ForearmParameters(inertia=values["inertia"], mass=values["mass"],
                                   gravity=values["gravity"],
                                   weight_lever_arm=values["weight_lever_arm"],
                                   external_force_lever_arm=values["external_force_lever_arm"])
        return ForearmPlant(params, external_force=values["external_force"])
    if model == "torso":
        params = TorsoParameters(mass=values["mass"], base_to_com=values["base_to_com"],
                                 principal_inertia=tuple(values["principal_inertia"]),
                                 gravity=values["gravity"])
        if values["gravity_moment"] > 0:
            params = params.with_gravity_moment(values["gravity_moment"])
        if values["restitution"] > 1.0:
            raise ParameterError(f"parameter 'restitution' = {values['restitution']} must be <= 1")
        return TorsoJointPlant(TorsoPlant(params, formulation=values["formulation"],
                                          self_rotation_stop=bool(values["self_rotation_stop"]),
                                          restitution=values["restitution"]))
    raise ValueError(f"unknown plant model {model!r}; known: {sorted(PLANT_PARAMETERS)}")
