"""The plant kinds a plant node can run, with their parameter tables (ROS-free).

A body file names its plant kind (``plant.kind``) and gives defaults for the kind's
parameters; :data:`neuromuscular_common.registry.KINDS` maps the kind to :data:`PENDULUM` or
:data:`TORSO` here. The plant node and the in-process runner both build plants through
:func:`build_plant`. A plant has the interface of :class:`.joint_plant.JointPlant`
(``joint_names``, ``outputs``, ``output_values``, ``step(q, q̇, τ, dt, t)``,
``initial_state``, ``joint_effort``, ``check_run``).
"""
from __future__ import annotations

from typing import Any, Mapping

from neuromuscular_common import registry, topics
from neuromuscular_common.registry import ModelKind
from neuromuscular_common.body import Body
from neuromuscular_common.parameters import (Param, ParameterError, check_choice, check_float_list,
                                             check_non_negative, check_positive, check_required,
                                             check_string_list,
                                             float_list, with_defaults)

from .passive_joints import DEFAULT_LIGAMENT_STIFFNESS, SEED_DAMPING
from .pendulum import PendulumParameters, PendulumPlant
from .torso import TorsoParameters, TorsoPlant
from .torso_joints import TorsoJointPlant


#: Every plant kind's sub-step (integrators.substeps): the exchange step ``step_size`` is
#: integrated in ⌈step_size / max_substep⌉ equal RK4 sub-steps with the input held.
MAX_SUBSTEP = Param(0.001, check_positive, "RK4 sub-steps of at most this inside the exchange "
                    "step, s (the torque held over them; one sub-step when step_size <= it)")


def _build_pendulum(body: Body, values: Mapping[str, Any]) -> PendulumPlant:
    params = PendulumParameters(inertia=tuple(values["inertia"]), mass=tuple(values["mass"]),
                                gravity=values["gravity"],
                                weight_lever_arm=tuple(values["weight_lever_arm"]),
                                external_force_lever_arm=tuple(values["external_force_lever_arm"]))
    try:
        return PendulumPlant(body.joint_names, params, tuple(values["external_force"]),
                             values["max_substep"])
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


PENDULUM = ModelKind({
    "inertia": Param([0.2], float_list(positive=True),
                     "I per joint, moment of inertia about the joint, kg m^2 (K Table 4.1)"),
    "mass": Param([1.85], float_list(positive=True), "m per joint, link mass, kg (K Table 4.1)"),
    "gravity": Param(9.8, check_non_negative, "g, m/s^2 (K Table 4.1)"),
    "weight_lever_arm": Param([0.25], float_list(positive=True),
                              "l per joint, joint to centre of mass, m (K Table 4.1)"),
    "external_force": Param([0.0], check_float_list,
                            "F_ext per joint, N, + resists extension (K 4.4 case 5)"),
    "external_force_lever_arm": Param([0.30], float_list(positive=True),
                                      "joint to where F_ext acts, m (not in K: chosen)"),
    "max_substep": MAX_SUBSTEP,
}, _build_pendulum, "K 4.1: one independent link per joint under gravity")


def _build_torso(body: Body, values: Mapping[str, Any]) -> TorsoJointPlant:
    if body.joint_names != TorsoJointPlant.joint_names:
        raise ParameterError(f"{body.path}: plant kind 'torso' has the joints "
                             f"{list(TorsoJointPlant.joint_names)}, the body lists "
                             f"{list(body.joint_names)}")
    params = TorsoParameters(mass=values["mass"], base_to_com=values["base_to_com"],
                             principal_inertia=tuple(values["principal_inertia"]),
                             gravity=values["gravity"])
    if values["gravity_moment"] > 0:
        params = params.with_gravity_moment(values["gravity_moment"])
    if values["restitution"] > 1.0:
        raise ParameterError(f"parameter 'restitution' = {values['restitution']} must be <= 1")
    return TorsoJointPlant(TorsoPlant(params, formulation=values["formulation"],
                                      self_rotation_stop=bool(values["self_rotation_stop"]),
                                      restitution=values["restitution"]),
                           values["max_substep"])


TORSO = ModelKind({
    "mass": Param(41.0, check_positive, "m, torso mass, kg (K Table 3.1)"),
    "base_to_com": Param(0.42, check_positive, "l, hip (base) to centre of mass, m (K Table 3.1)"),
    "principal_inertia": Param([2.7, 0.4, 2.7], float_list(3, positive=True),
                               "J1, J2, J3 about the centre of mass, kg m^2 (K Table 3.1)"),
    "gravity": Param(9.81, check_non_negative, "g, m/s^2"),
    "gravity_moment": Param(0.0, check_non_negative,
                            "m g l override, N m (0: m g l of the above; 176.1 = K ch. 5 tables)"),
    "formulation": Param("eliminated", check_choice("eliminated", "reactions"),
                         "eliminated (K 3.72) or reactions (K 3.57) equations of motion"),
    "self_rotation_stop": Param(False, None, "hard unilateral stop theta2 >= 0 (K 3.82-3.91)"),
    "restitution": Param(0.0, check_non_negative, "coefficient of restitution at the stop (0: plastic)"),
    "max_substep": MAX_SUBSTEP,
}, _build_torso, "K ch. 3: rigid torso on the hip, Euler angles, base reaction, θ2 stop")


def _build_skeleton(body: Body, values: Mapping[str, Any]):
    """The ``osim_skeleton`` plant: the URDF path when the model fits it, else the general one
    (:func:`.skeleton.plant_model`); the body's joints must be the plant's
    (:func:`.skeleton.joint_names_of`: the coordinates, minus the locked ones on the general
    path)."""
    from .osim import OsimError
    from .prescribed import prescribed_motion
    from .skeleton import find_model_file, joint_names_of, plant_model, skeleton_plant

    locked = [n for n in values["locked_coordinates"] if n]
    if len(locked) != len(values["locked_coordinates"]) and values["locked_coordinates"] != [""]:
        raise ParameterError(f"{body.path}: plant parameter 'locked_coordinates' = "
                             f"{list(values['locked_coordinates'])} has an empty name")
    try:
        model, general = plant_model(find_model_file(values["model_file"]), locked, body.markers)
    except (OSError, OsimError) as exc:
        raise ParameterError(f"{body.path}: plant parameter 'model_file': {exc}") from None
    unknown = [n for n in locked if n not in model.coordinate_names]
    if unknown:
        raise ParameterError(f"{body.path}: plant parameter 'locked_coordinates': {unknown} are not "
                             f"coordinates of {values['model_file']} {list(model.coordinate_names)}")
    joints = joint_names_of(model, general, locked)
    if body.joint_names != joints:
        raise ParameterError(f"{body.path}: joints {list(body.joint_names)} are not the "
                             f"coordinates of {values['model_file']} {list(joints)}"
                             + (" (the unlocked ones)" if general and len(joints) < len(model.coordinate_names)
                                else ""))
    try:
        prescribed = prescribed_motion(body.joint_names, values["prescribed_joints"],
                                       values["prescribed_function"],
                                       values["prescribed_start_time"],
                                       values["prescribed_duration"], values["prescribed_start"],
                                       values["prescribed_amplitude"])
    except ParameterError as exc:
        raise ParameterError(f"body {body.name!r} (plant kind 'osim_skeleton'): {exc}") from None
    try:
        return skeleton_plant(model, values["ligament_stiffness"], values["damping"],
                              bool(values["ligaments"]), bool(values["dampers"]), prescribed,
                              values["max_substep"], general, locked)
    except (ValueError, OsimError) as exc:
        raise ParameterError(f"body {body.name!r} (plant kind 'osim_skeleton'): {exc}") from None


OSIM_SKELETON = ModelKind({
    "model_file": Param("", check_required, "the .osim file (absolute, or relative to "
                        "$NMLOOP_MODEL_PATH / the repository's models/)"),
    "ligament_stiffness": Param(DEFAULT_LIGAMENT_STIFFNESS, check_non_negative,
                                "N m/rad beyond the .osim coordinate ranges (P ch. 2; not in P: chosen)"),
    "damping": Param(SEED_DAMPING, check_non_negative,
                     "joint damper, N m s/rad (P ch. 2: 1.745e-4 N m s/deg)"),
    "max_substep": MAX_SUBSTEP,
    "ligaments": Param(True, None, "ligament springs beyond the joint limits on"),
    "dampers": Param(True, None, "joint dampers on"),
    "locked_coordinates": Param([""], check_string_list,
                                "coordinates held at their .osim default_value and left out of the "
                                "joints (e.g. the TSM's ground_thorax_*; the .osim's locked ones "
                                "always are; [''] = none)"),
    "prescribed_joints": Param([""], check_string_list,
                               "joints that follow a function of time instead of the dynamics "
                               "(OpenSim's prescribed coordinates; [''] = none)"),
    "prescribed_function": Param([""], check_string_list,
                                 "per prescribed joint: sigmoid (P 2.3.1, App. C), minimum_jerk "
                                 "(at rest outside its span) or constant"),
    "prescribed_start_time": Param([0.0], check_float_list,
                                   "per prescribed joint: start time, s (sigmoid: 5 % of the rise)"),
    "prescribed_duration": Param([0.0], check_float_list,
                                 "per prescribed joint: rise time, s (> 0; sigmoid: 5 %-95 %)"),
    "prescribed_start": Param([0.0], check_float_list,
                              "per prescribed joint: angle before the motion (constant: held), rad"),
    "prescribed_amplitude": Param([0.0], check_float_list,
                                  "per prescribed joint: amplitude, rad"),
}, _build_skeleton, "P 2.15-2.19: an OpenSim model's skeleton, Pinocchio dynamics, ligaments, dampers")


#: Parameters of the plant node itself, whatever the body.
PLANT_NODE_PARAMETERS: dict[str, Param] = {
    "body": Param("", check_required, "body name (bodies/ search path) or body file path"),
    "torque_topic": Param(topics.MUSCLE_JOINT_TORQUES,
                          check_choice(topics.MUSCLE_JOINT_TORQUES, topics.CNS_JOINT_TORQUES),
                          "JointState topic whose effort drives the plant"),
    "extra_torque_topic": Param("", check_choice("", topics.CNS_RESERVE_TORQUES),
                                "JointState topic whose effort is added to torque_topic's at the "
                                "same step (CMC's reserve torques); '' = none"),
    "damping_topic": Param("", check_choice("", topics.MUSCLE_JOINT_DAMPING),
                           "joints x joints B = -dtau/dqdot of the step, applied implicitly "
                           "with the torque ('' = none: the torque held explicitly)"),
    "step_size": Param(0.001, check_positive, "exchange step, s"),
    "duration": Param(2.0, check_positive, "run length, s (steps 0..duration/step_size)"),
    "initial_position": Param([0.0], check_float_list, "q(0) per joint, rad"),
    "initial_velocity": Param([0.0], check_float_list, "q_dot(0) per joint, rad/s"),
    "mode": Param("lockstep", check_choice("lockstep", "free_running"), "stepping mode"),
    "lockstep_participants": Param([""], check_string_list,
                                   "'node:/topic[:max_lag_steps]' the plant waits for"),
    "lockstep_timeout": Param(10.0, check_positive,
                              "wall s to wait for a step's answers, once every participant has "
                              "answered a first step"),
    "expected_subscribers": Param(0, None, "wait for this many /joint_states subscribers"),
    "startup_timeout": Param(30.0, check_positive,
                             "wall s to wait for the graph to be ready and to answer step 0"),
    "real_time_factor": Param(1.0, check_positive, "free_running: sim s per wall s"),
    "progress_every": Param(0.25, check_non_negative, "log progress every this many sim s"),
    "pace": Param(0.0, check_non_negative,
                  "lockstep: publish step k no earlier than (k-1)*step_size/pace wall s after "
                  "step 1 (sim s per wall s; 0 = as fast as the graph answers)"),
    "pace_warn_lag": Param(0.0, check_non_negative,
                           "pace: warn when a step is published this many wall s late "
                           "(0 = max(10*step_size/pace, 0.02))"),
    "pace_report": Param("", None, "pace: write the lag report (JSON) to this file at the end "
                                   "('' = log it)"),
}


def plant_kind(body: Body) -> ModelKind:
    return registry.kind("plant", body.plant.kind)


def plant_parameters(body: Body) -> dict[str, Param]:
    """The plant kind's parameters with the body's defaults (``plant.parameters``)."""
    return with_defaults(plant_kind(body).parameters, body.plant.parameters,
                         f"{body.path}: plant.parameters")


def build_plant(body: Body, values: Mapping[str, Any]) -> Any:
    """The plant of ``body`` from its validated kind parameter values."""
    return plant_kind(body).build(body, values)
