"""The CNS models a controller node can run, with their parameter tables (ROS-free)."""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from neuromuscular_common.parameters import (Param, ParameterError, check_choice, check_finite,
                                             check_names, check_non_negative, check_positive)

from .forearm_cns import ForearmCNS
from .gain_programming import (DelayAmplification, DelayedHold, InternalModel,
                               VelocityGainSchedule)
from .torso_cns import TorsoCNS


def _three(name: str, values: Any) -> list[float]:
    values = [check_finite(f"{name}[{i}]", v) for i, v in enumerate(values)]
    if len(values) != 3:
        raise ParameterError(f"parameter '{name}' has {len(values)} values, expected 3")
    return values


def _three_positive(name: str, values: Any) -> list[float]:
    values = _three(name, values)
    if any(v <= 0 for v in values):
        raise ParameterError(f"parameter '{name}' = {values} must be > 0")
    return values


def _poles(name: str, values: Any) -> list[float]:
    values = [check_finite(f"{name}[{i}]", v) for i, v in enumerate(values)]
    if values and (len(values) != 2 or any(v >= 0 for v in values)):
        raise ParameterError(f"parameter '{name}' = {values} must be two negative real poles "
                             "(or [] for no feedback on the plane)")
    return values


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
        "spindle_delay": Param(0.0, check_non_negative,
                               "internal model: conduction delay of the spindle afferents, s; "
                               "> 0: at the end of the movement hold with the Bsp (and "
                               "amplification 1) that make the delayed loop stable "
                               "(delayed_loop.design_hold); 0 = no hold gains (K 4.4 case 4: 0.05)"),
    },
    "torso": {
        "law": Param("lyapunov", check_choice("lyapunov", "soft", "muscles"),
                     "lyapunov (K 3.73), soft (K 3.99) or muscles (K 5.5)"),
        "reference_source": Param("generator", check_choice("generator", "topic"),
                                  "law muscles: generator (quintic to target_position) or topic "
                                  "(follow /reference/joint_states, e.g. from bag_player)"),
        "mass": Param(41.0, check_positive, "internal model: m, kg (K Table 3.1)"),
        "base_to_com": Param(0.42, check_positive, "internal model: l, m"),
        "principal_inertia": Param([2.7, 0.4, 2.7], _three_positive,
                                   "internal model: J1, J2, J3, kg m^2"),
        "gravity": Param(9.81, check_positive, "internal model: g, m/s^2"),
        "position_gain": Param([100.0, 100.0, 100.0], _three_positive,
                               "lyapunov: diagonal K1, N m/rad (K 3.80: 100 I); K2 = J0"),
        "soft_sagittal_stiffness": Param(53.24, check_finite, "soft: S12, N m/rad (K 3.99)"),
        "soft_coronal_stiffness": Param(13.3, check_finite, "soft: S22, N m/rad (K 3.99)"),
        "soft_damping": Param(2.7, check_finite, "soft: K, N m s/rad (K 3.99)"),
        "soft_c0": Param(22.6, check_finite, "soft: C0 as printed (K 3.99)"),
        "soft_g0": Param(0.9, check_finite, "soft: G0, m/s^2 (K 3.99)"),
        "target_position": Param([0.2, 0.0, 0.0], _three,
                                 "muscles: target θ, rad (K 5.5 case 1: θ1 = 0.2)"),
        "reference_start": Param([0.0, 0.0, 0.0], _three, "muscles: reference θ at t = 0, rad"),
        "reference_duration": Param(0.5, check_positive,
                                    "muscles: quintic reference rise time, s (Fig. 5.9: ≈0.5 s)"),
        "recruitment_gain": Param(8000.0, check_positive, "muscles: K0, N (Table 5.1)"),
        "muscle_stiffness": Param(38.26, check_positive, "muscles: K, N/rad (Table 5.1)"),
        "muscle_viscosity": Param(80.0, check_positive, "muscles: B, N s/rad (Table 5.1)"),
        "spindle_position_gain": Param(0.1546, check_finite, "muscles: Ksp, 1/rad (Table 5.1)"),
        "spindle_velocity_gain": Param(0.01, check_finite, "muscles: Bsp, s/rad (Table 5.1)"),
        "design_gravity_moment": Param(176.1, check_positive,
                                       "muscles: gravity stiffness of the pole-placement model, "
                                       "N m (K ch. 5 tables; Table 3.1 gives 168.9)"),
        "design_base_inertia": Param([10.0, 0.4, 10.0], _three_positive,
                                     "muscles: J0 of the pole-placement model, kg m^2 (Table 3.1)"),
        "sagittal_poles": Param([-2.128, -2.128], _poles,
                                "muscles: closed-loop θ1 poles, 1/s (K 5.5: k1 = 0.0383, k2 = 0.018)"),
        "transversal_poles": Param([-20.0, -46.37], _poles,
                                   "muscles: closed-loop θ2 poles (K prints no θ2 gains: the slow "
                                   "spindle-loop pole −9.62 moved to −20 keeps abs(θ2) < 0.01 in 3-D)"),
        "coronal_poles": Param([-2.128, -2.128], _poles, "muscles: closed-loop θ3 poles, 1/s"),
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


def build_torso_controller(values: Mapping[str, Any]) -> TorsoCNS:
    from arm_dynamics.torso import TorsoParameters
    from muscle_model.torso_muscles import TorsoMuscleParameters

    from .lyapunov import SoftConstraintGains

    params = TorsoParameters(mass=values["mass"], base_to_com=values["base_to_com"],
                             principal_inertia=tuple(values["principal_inertia"]),
                             gravity=values["gravity"])
    try:
        design = TorsoParameters.from_base_inertia(
            values["design_base_inertia"], values["mass"], values["base_to_com"]
        ).with_gravity_moment(values["design_gravity_moment"])
    except ValueError as exc:
        raise ParameterError(f"parameter 'design_base_inertia': {exc}") from None
    poles = {j: tuple(values[f"{plane}_poles"])
             for j, plane in enumerate(("sagittal", "transversal", "coronal"))
             if values[f"{plane}_poles"]}
    return TorsoCNS(
        law=values["law"], params=params, position_gain=np.array(values["position_gain"]),
        soft=SoftConstraintGains(values["soft_sagittal_stiffness"], values["soft_coronal_stiffness"],
                                 values["soft_damping"], values["soft_c0"], values["soft_g0"],
                                 values["gravity"]),
        muscles=TorsoMuscleParameters(values["recruitment_gain"], values["muscle_stiffness"],
                                      values["muscle_viscosity"]),
        spindle_position_gain=values["spindle_position_gain"],
        spindle_velocity_gain=values["spindle_velocity_gain"],
        target=np.array(values["target_position"]),
        reference_start=np.array(values["reference_start"]),
        reference_duration=values["reference_duration"], design_params=design, poles=poles)


def build_controller(model: str, values: Mapping[str, Any]) -> ForearmCNS | TorsoCNS:
    if model == "torso":
        return build_torso_controller(values)
    if model != "forearm":
        raise ValueError(f"unknown CNS model {model!r}; known: {sorted(CONTROLLER_PARAMETERS)}")
    try:
        cns = ForearmCNS(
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
                                             values["delayed_gain_time_constant"]),
            hold=DelayedHold(values["spindle_delay"], values["arrival_tolerance"]))
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
    if (cns.programs_hold and values.get("reference_source", "generator") == "generator"
            and values["target_position"] >= 0.0):
        # design the generated target's hold now (cached): a delay that no gain holds is an
        # error before the run, and the node does not pause for the design at arrival
        try:
            cns.hold.gains(values["target_position"], cns.model, cns.velocity_gain.maximum)
        except ValueError as exc:
            raise ParameterError(f"parameter 'spindle_delay' = {values['spindle_delay']}: "
                                 f"{exc}") from None
    return cns
