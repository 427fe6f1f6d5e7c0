"""The CNS models a controller node can run, with their parameter tables (ROS-free)."""
from __future__ import annotations

from typing import Any, Mapping

from neuromuscular_common.parameters import (Param, ParameterError, check_choice, check_finite,
                                             check_names, check_positive)

from .forearm_cns import ForearmCNS
from .gain_programming import DelayAmplification, InternalModel, VelocityGainSchedule


def _check_gain_at_least_one(name: str, value: float) -> float:
    value = check_finite(name, value)
    if value < 1.0:
        raise ParameterError(f"parameter '{name}' = {value} must be >= 1 (an amplification)")
    return value


CONTROLLER_PARAMETERS: dict[str, dict[str, Param]] = {
    "forearm": {
        "muscle_names": Param(["biceps", "triceps"], check_names, "muscles, in array order"),
        "flexor": Param("biceps", None, "the flexor muscle (K: f)"),
        "extensor": Param("triceps", None, "the extensor muscle (K: e)"),
        "target_position": Param(0.2, check_finite,
                                 "generated reference: target elbow angle θp, rad"),
        "inertia": Param(0.2, check_positive, "internal model: I, kg m^2"),
        "mass": Param(1.85, check_positive, "internal model: m, kg"),
        "gravity": Param(9.8, check_positive, "internal model: g, m/s^2"),
        "weight_lever_arm": Param(0.25, check_positive, "internal model: l, m"),
        "muscle_moment_arm": Param(0.05, check_positive, "internal model: a, m"),
        "recruitment_gain": Param(8000.0, check_positive, "internal model: F0, N"),
        "viscosity": Param(80.0, check_positive, "internal model: B, N s/m"),
        "external_force": Param(0.0, check_finite,
                                "internal model: anticipated wrist force resisting extension, N"),
        "external_force_lever_arm": Param(0.30, check_positive, "internal model: its lever arm, m"),
        "dynamic_gain_initial": Param(0.01, check_positive, "Bsp floor at onset, s/m"),
        "dynamic_gain_time_constant": Param(0.5, check_positive, "Bsp floor rise time constant, s"),
        "dynamic_gain_maximum": Param(1.4, check_positive, "Bsp cap, s/m (K Fig 4.8)"),
        "arrival_tolerance": Param(1e-4, check_positive, "target reached within this, rad"),
        "delayed_gain_initial": Param(1.0, _check_gain_at_least_one,
                                      "amplification of the delayed spindle signal at onset "
                                      "(1 = none; K 4.4 case 4 uses 2)"),
        "delayed_gain_time_constant": Param(0.2, check_positive, "its decay to 1, s"),
    },
}

CNS_NODE_PARAMETERS: dict[str, Param] = {
    "model": Param("forearm", check_choice(*CONTROLLER_PARAMETERS), "CNS model"),
    "reference_source": Param("generator", check_choice("generator", "topic"),
                              "generator: constant target_position; topic: follow "
                              "/reference/joint_states (e.g. replayed from a bag)"),
}


def cns_node_parameters(model: str) -> dict[str, Param]:
    return {**CNS_NODE_PARAMETERS, **CONTROLLER_PARAMETERS[model]}


def build_controller(model: str, values: Mapping[str, Any]) -> ForearmCNS:
    if model != "forearm":
        raise ValueError(f"unknown CNS model {model!r}; known: {sorted(CONTROLLER_PARAMETERS)}")
    try:
        return ForearmCNS(
            muscle_names=values["muscle_names"], flexor=values["flexor"],
            extensor=values["extensor"],
            model=InternalModel(values["inertia"], values["mass"], values["gravity"],
                                values["weight_lever_arm"], values["muscle_moment_arm"],
                                values["recruitment_gain"], values["viscosity"],
                                values["external_force"], values["external_force_lever_arm"]),
            velocity_gain=VelocityGainSchedule(values["dynamic_gain_initial"],
                                               values["dynamic_gain_time_constant"],
                                               values["dynamic_gain_maximum"],
                                               values["arrival_tolerance"]),
            amplification=DelayAmplification(values["delayed_gain_initial"],
                                             values["delayed_gain_time_constant"]))
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
