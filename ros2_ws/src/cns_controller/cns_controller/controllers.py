"""The controller kinds the CNS node runs, with their parameter tables (ROS-free).

Every controller is stepped the same way, ``step(t, state, reference) -> {topic: value}``
(``state``/``reference`` are :class:`~neuromuscular_common.joint_state.JointSample`;
``reference`` is None unless it comes from a topic), and declares what it publishes
(``outputs``) and which of its topics closes the loop (``lockstep_topic``). A body file names
the kinds it supports (``controllers:``) with the defaults of their parameters, and the
registry maps kinds to the :class:`~neuromuscular_common.registry.ModelKind` objects here:

================== ============================================ =============================
kind               law                                          publishes
================== ============================================ =============================
gain_programming   K 4.11-4.15, on-line Bsp, delay amplification /cns/command (+ reference)
lyapunov           K 3.73, body torque                          /cns/joint_torques, /cns/lyapunov
soft_constraint    K 3.99, body torque                          /cns/joint_torques
bias_pole_placement K 5.5: gravity bias + pole-placed feedback  /cns/command, /cns/plane_control
                                                                (+ reference)
================== ============================================ =============================
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from neuromuscular_common import registry, topics
from neuromuscular_common.body import Body, BodyError
from neuromuscular_common.joint_state import JointSample
from neuromuscular_common.outputs import JointValues, Output
from neuromuscular_common.parameters import (Param, ParameterError, check_at_least, check_choice,
                                             check_finite, check_required,
                                             check_float_list, check_non_negative,
                                             check_positive, float_list,
                                             with_defaults)
from neuromuscular_common.registry import ModelKind

from . import excitation_courses
from .gain_programming import (DelayAmplification, DelayedHold, InternalModel,
                               VelocityGainSchedule)
from .programmed_cns import COMMAND_FIELDS, ProgrammedCNS, ProgrammedJoint
from .torso_cns import LYAPUNOV_FIELDS, PLANE_FIELDS, TABLE_5_1, TorsoCNS
from .torso_muscle_model import PLANES

_REFERENCE = Output(topics.REFERENCE_JOINT_STATES, topics.JOINT_STATE_TYPE)
_TORQUES = Output(topics.CNS_JOINT_TORQUES, topics.JOINT_STATE_TYPE)


def _poles(name: str, values: Any) -> list[float]:
    values = check_float_list(name, values)
    if values and (len(values) != 2 or any(v >= 0 for v in values)):
        raise ParameterError(f"parameter '{name}' = {values} must be two negative real poles "
                             "(or [] for no feedback on the plane)")
    return values


#: Parameters of the CNS node itself, whatever the controller.
CNS_NODE_PARAMETERS: dict[str, Param] = {
    "body": Param("", check_required, "body name (bodies/ search path) or body file path"),
    "controller": Param("", None, "controller kind (empty: the body's default_controller)"),
    "reference_source": Param("generator", check_choice("generator", "topic"),
                              "generator: the controller's own reference (published on "
                              "/reference/joint_states); topic: follow /reference/joint_states "
                              "(e.g. replayed from a bag)"),
}


class _Controller:
    """Common shape of the controllers: outputs, loop-closing topic, reference handling."""

    lockstep_topic = topics.CNS_COMMAND
    can_follow_reference = True

    def __init__(self, body: Body, reference_source: str, outputs: tuple[Output, ...]) -> None:
        self.body = body
        self.follows_reference = reference_source == "topic"
        if self.follows_reference and not self.can_follow_reference:
            raise ParameterError(f"reference_source: topic needs a controller that follows a "
                                 f"reference; {type(self).__name__} follows none")
        generated = (_REFERENCE,) if self.can_follow_reference and not self.follows_reference else ()
        self.outputs = outputs + generated


class GainProgramming(_Controller):
    """K 4.5-4.15 for each joint's flexor/extensor pair (:class:`.programmed_cns.ProgrammedCNS`).

    Each joint of the body needs one antagonist pair spanning it; the muscle with the negative
    moment arm (pulling toward −θ) is its flexor. The reference is the target position per
    joint (``target_position``), held from t = 0.
    """

    def __init__(self, body: Body, values: Mapping[str, Any], reference_source: str) -> None:
        super().__init__(body, reference_source,
                         (Output(topics.CNS_COMMAND, entities=body.muscle_names,
                                 fields=COMMAND_FIELDS),))
        names = body.joint_names
        for key in ("target_position", "inertia", "mass", "weight_lever_arm", "muscle_moment_arm",
                    "external_force", "external_force_lever_arm"):
            if len(values[key]) != len(names):
                raise ParameterError(f"parameter '{key}' has {len(values[key])} values, expected "
                                     f"{len(names)} (one per joint {list(names)})")
        joints = []
        for j, joint in enumerate(names):
            flexor, extensor = self._pair(body, joint)
            model = InternalModel(values["inertia"][j], values["mass"][j], values["gravity"],
                                  values["weight_lever_arm"][j], values["muscle_moment_arm"][j],
                                  values["recruitment_gain"], values["viscosity"],
                                  values["external_force"][j], values["external_force_lever_arm"][j])
            joints.append(ProgrammedJoint(joint, flexor, extensor, model))
        self.target = np.array(values["target_position"])
        self.cns = ProgrammedCNS(
            body.muscle_names, joints,
            velocity_gain=VelocityGainSchedule(values["dynamic_gain_initial"],
                                               values["dynamic_gain_time_constant"],
                                               values["dynamic_gain_maximum"],
                                               values["arrival_tolerance"]),
            amplification=DelayAmplification(values["delayed_gain_initial"],
                                              values["delayed_gain_time_constant"]),
            hold=DelayedHold(values["spindle_delay"], values["arrival_tolerance"]))
        if not self.follows_reference and np.all(self.target >= 0.0):
            try:
                self.cns.design_holds(self.target)
            except ValueError as exc:
                raise ParameterError(f"parameter 'spindle_delay' = {values['spindle_delay']}: "
                                     f"{exc}") from None

    @staticmethod
    def _pair(body: Body, joint: str) -> tuple[int, int]:
        names = body.muscle_names
        on_joint = [(a, b) for a, b in body.antagonist_pairs
                    if body.muscles[names.index(a)].joint == joint
                    and body.muscles[names.index(b)].joint == joint]
        if len(on_joint) != 1:
            raise BodyError(f"{body.path}: gain_programming needs exactly one antagonist pair on "
                            f"joint {joint!r}, found {on_joint}")
        arms = dict(zip(names, body.muscle_parameter("moment_arm")))
        a, b = on_joint[0]
        if arms[a] * arms[b] >= 0:
            raise BodyError(f"{body.path}: the pair {a}/{b} on {joint!r} needs moment arms of "
                            f"opposite signs (flexor < 0 < extensor), got {arms[a]}, {arms[b]}")
        flexor, extensor = (a, b) if arms[a] < 0 else (b, a)
        return names.index(flexor), names.index(extensor)

    def step(self, t: float, state: JointSample, reference: JointSample | None) -> dict[str, Any]:
        target = self.target if reference is None else reference.position
        out = {topics.CNS_COMMAND: self.cns.step(t, target, state.position, state.velocity).command()}
        if not self.follows_reference:
            n = len(target)
            out[topics.REFERENCE_JOINT_STATES] = JointValues(list(target), [0.0] * n, [0.0] * n)
        return out


GAIN_PROGRAMMING_PARAMETERS: dict[str, Param] = {
    "target_position": Param([0.2], check_float_list,
                             "generated reference: target angle θp per joint, rad"),
    "inertia": Param([0.2], float_list(positive=True), "internal model: I per joint, kg m^2"),
    "mass": Param([1.85], float_list(positive=True), "internal model: m per joint, kg"),
    "gravity": Param(9.8, check_positive, "internal model: g, m/s^2"),
    "weight_lever_arm": Param([0.25], float_list(positive=True), "internal model: l per joint, m"),
    "muscle_moment_arm": Param([0.05], float_list(positive=True), "internal model: a per joint, m"),
    "recruitment_gain": Param(8000.0, check_positive, "internal model: F0, N"),
    "viscosity": Param(80.0, check_positive, "internal model: B, N s/m"),
    "external_force": Param([0.0], check_float_list,
                            "internal model: anticipated force per joint resisting extension, N"),
    "external_force_lever_arm": Param([0.30], float_list(positive=True),
                                      "internal model: its lever arm per joint, m"),
    "dynamic_gain_initial": Param(0.01, check_positive, "Bsp floor at onset, s/m"),
    "dynamic_gain_time_constant": Param(0.5, check_positive, "Bsp floor rise time constant, s"),
    "dynamic_gain_maximum": Param(1.4, check_positive, "Bsp cap, s/m (K Fig 4.8)"),
    "arrival_tolerance": Param(1e-4, check_positive, "target reached within this, rad"),
    "delayed_gain_initial": Param(1.0, check_at_least(1.0, "an amplification"),
                                  "amplification of the delayed spindle signal at onset "
                                  "(1 = none; K 4.4 case 4 uses 2)"),
    "delayed_gain_time_constant": Param(0.2, check_positive, "its decay to 1, s"),
    "spindle_delay": Param(0.0, check_non_negative,
                           "internal model: conduction delay of the spindle afferents, s; "
                           "> 0: at the end of the movement hold with the Bsp (and "
                           "amplification 1) that make the delayed loop stable "
                           "(delayed_loop.design_hold); 0 = no hold gains (K 4.4 case 4: 0.05)"),
}


class ExcitationPattern(_Controller):
    """Prescribed muscle excitations u_m(t) (the input of P 2.3), without feedback: a constant
    level per muscle, plus one rectangular pulse per muscle from ``pulse_start`` to
    ``pulse_end``, plus the time course of ``excitation_file`` (an OpenSim ``.sto``, a CSV or
    a bag's topic, interpolated linearly: :mod:`.excitation_courses`), clipped to [0, 1]; the
    γ drive is zero (spindle path silent), the amplification 1."""

    can_follow_reference = False

    def __init__(self, body: Body, values: Mapping[str, Any], reference_source: str) -> None:
        super().__init__(body, reference_source,
                         (Output(topics.CNS_COMMAND, entities=body.muscle_names,
                                 fields=COMMAND_FIELDS),))
        for key in ("excitation", "pulse_excitation"):
            if len(values[key]) != len(body.muscle_names):
                raise ParameterError(f"parameter '{key}' has {len(values[key])} values, expected "
                                     f"{len(body.muscle_names)} (one per muscle "
                                     f"{list(body.muscle_names)})")
        if values["pulse_end"] < values["pulse_start"]:
            raise ParameterError(f"parameter 'pulse_end' = {values['pulse_end']} is before "
                                 f"'pulse_start' = {values['pulse_start']}")
        self.baseline = np.array(values["excitation"])
        self.pulse = np.array(values["pulse_excitation"])
        self.window = (values["pulse_start"], values["pulse_end"])
        self.course = (excitation_courses.load_for_body(
            values["excitation_file"], body.muscle_names, values["excitation_topic"],
            values["excitation_field"]) if values["excitation_file"] else None)

    def step(self, t: float, state: JointSample, reference: JointSample | None) -> dict[str, Any]:
        u = self.baseline + (self.pulse if self.window[0] <= t < self.window[1] else 0.0)
        if self.course is not None:
            u = u + self.course.at(t)
        n = len(u)
        return {topics.CNS_COMMAND: np.column_stack([np.clip(u, 0.0, 1.0), np.zeros(n),
                                                     np.zeros(n), np.zeros(n), np.ones(n)])}


EXCITATION_PATTERN_PARAMETERS: dict[str, Param] = {
    "excitation": Param([0.0], float_list(), "constant excitation u per muscle, 0..1 (P 2.3)"),
    "pulse_excitation": Param([0.0], float_list(), "added during the pulse, per muscle"),
    "pulse_start": Param(0.1, check_non_negative, "pulse start, s"),
    "pulse_end": Param(0.3, check_non_negative, "pulse end, s"),
    "excitation_file": Param("", None,
                             "added time course u_m(t): an OpenSim .sto/.mot, a .csv or a bag "
                             "(directory, .mcap, .db3); absolute, relative to the working "
                             "directory, or looked up like model files ($NMLOOP_MODEL_PATH, "
                             "models/); empty: none"),
    "excitation_topic": Param("/cns/command", None,
                              "for a bag: the stamped array topic whose entities are muscles"),
    "excitation_field": Param("alpha_drive", None, "for a bag: the field holding u"),
}


class _TorsoLaw(_Controller):
    """A law of :class:`.torso_cns.TorsoCNS` (K ch. 3 and 5) as a controller kind."""

    law = ""

    def __init__(self, body: Body, values: Mapping[str, Any], reference_source: str,
                 outputs: tuple[Output, ...]) -> None:
        super().__init__(body, reference_source, outputs)
        self.cns = build_torso_law(self.law, values)

    def step(self, t: float, state: JointSample, reference: JointSample | None) -> dict[str, Any]:
        ref = None if reference is None else (reference.position, reference.velocity)
        return self.publish(self.cns.step(t, state.position, state.velocity, ref))


class Lyapunov(_TorsoLaw):
    """K 3.73: body torque N on /cns/joint_torques, and V, V̇ (K 3.74, 3.79)."""

    law = "lyapunov"
    lockstep_topic = topics.CNS_JOINT_TORQUES
    can_follow_reference = False

    def __init__(self, body: Body, values: Mapping[str, Any], reference_source: str) -> None:
        super().__init__(body, values, reference_source,
                         (_TORQUES, Output(topics.CNS_LYAPUNOV, entities=("lyapunov",),
                                           fields=LYAPUNOV_FIELDS)))

    def publish(self, out) -> dict[str, Any]:
        return {topics.CNS_JOINT_TORQUES: JointValues(effort=out.torque),
                topics.CNS_LYAPUNOV: out.lyapunov[None, :]}


class SoftConstraint(_TorsoLaw):
    """K 3.99: the soft self-rotation law, body torque N on /cns/joint_torques."""

    law = "soft"
    lockstep_topic = topics.CNS_JOINT_TORQUES
    can_follow_reference = False

    def __init__(self, body: Body, values: Mapping[str, Any], reference_source: str) -> None:
        super().__init__(body, values, reference_source, (_TORQUES,))

    def publish(self, out) -> dict[str, Any]:
        return {topics.CNS_JOINT_TORQUES: JointValues(effort=out.torque)}


class BiasPolePlacement(_TorsoLaw):
    """K 5.5: gravity bias + pole-placed feedback per plane, α and γ drive to the six muscles."""

    law = "muscles"

    def __init__(self, body: Body, values: Mapping[str, Any], reference_source: str) -> None:
        super().__init__(body, values, reference_source,
                         (Output(topics.CNS_COMMAND, entities=body.muscle_names,
                                 fields=COMMAND_FIELDS),
                          Output(topics.CNS_PLANE_CONTROL, entities=PLANES, fields=PLANE_FIELDS)))

    def publish(self, out) -> dict[str, Any]:
        values = {topics.CNS_COMMAND: out.command, topics.CNS_PLANE_CONTROL: out.planes}
        if not self.follows_reference:
            ref, ref_dot = out.reference
            values[topics.REFERENCE_JOINT_STATES] = JointValues(ref, ref_dot, [0.0] * len(ref))
        return values


_TORSO_MODEL: dict[str, Param] = {
    "mass": Param(41.0, check_positive, "internal model: m, kg (K Table 3.1)"),
    "base_to_com": Param(0.42, check_positive, "internal model: l, m"),
    "principal_inertia": Param([2.7, 0.4, 2.7], float_list(3, positive=True),
                               "internal model: J1, J2, J3, kg m^2"),
    "gravity": Param(9.81, check_positive, "internal model: g, m/s^2"),
}

LYAPUNOV_PARAMETERS: dict[str, Param] = {
    **_TORSO_MODEL,
    "position_gain": Param([100.0, 100.0, 100.0], float_list(3, positive=True),
                           "diagonal K1, N m/rad (K 3.80: 100 I); K2 = J0"),
}

SOFT_CONSTRAINT_PARAMETERS: dict[str, Param] = {
    "soft_sagittal_stiffness": Param(53.24, check_finite, "S12, N m/rad (K 3.99)"),
    "soft_coronal_stiffness": Param(13.3, check_finite, "S22, N m/rad (K 3.99)"),
    "soft_damping": Param(2.7, check_finite, "K, N m s/rad (K 3.99)"),
    "soft_c0": Param(22.6, check_finite, "C0 as printed (K 3.99)"),
    "soft_g0": Param(0.9, check_finite, "G0, m/s^2 (K 3.99)"),
    "gravity": Param(9.81, check_positive, "g, m/s^2"),
}

BIAS_POLE_PLACEMENT_PARAMETERS: dict[str, Param] = {
    **_TORSO_MODEL,
    "target_position": Param([0.2, 0.0, 0.0], float_list(3),
                             "target θ, rad (K 5.5 case 1: θ1 = 0.2)"),
    "reference_start": Param([0.0, 0.0, 0.0], float_list(3), "reference θ at t = 0, rad"),
    "reference_duration": Param(0.5, check_positive,
                                "quintic reference rise time, s (Fig. 5.9: ≈0.5 s)"),
    "recruitment_gain": Param(TABLE_5_1.recruitment_gain, check_positive, "K0, N (Table 5.1)"),
    "muscle_stiffness": Param(TABLE_5_1.stiffness, check_positive, "K, N/rad (Table 5.1)"),
    "muscle_viscosity": Param(TABLE_5_1.viscosity, check_positive, "B, N s/rad (Table 5.1)"),
    "spindle_position_gain": Param(TABLE_5_1.spindle_position_gain, check_finite,
                                   "Ksp, 1/rad (Table 5.1)"),
    "spindle_velocity_gain": Param(TABLE_5_1.spindle_velocity_gain, check_finite,
                                   "Bsp, s/rad (Table 5.1)"),
    "design_gravity_moment": Param(176.1, check_positive,
                                   "gravity stiffness of the pole-placement model, N m "
                                   "(K ch. 5 tables; Table 3.1 gives 168.9)"),
    "design_base_inertia": Param([10.0, 0.4, 10.0], float_list(3, positive=True),
                                 "J0 of the pole-placement model, kg m^2 (Table 3.1)"),
    "sagittal_poles": Param([-2.128, -2.128], _poles,
                            "closed-loop θ1 poles, 1/s (K 5.5: k1 = 0.0383, k2 = 0.018)"),
    "transversal_poles": Param([-20.0, -46.37], _poles,
                               "closed-loop θ2 poles (K prints no θ2 gains: the slow "
                               "spindle-loop pole −9.62 moved to −20 keeps abs(θ2) < 0.01 in 3-D)"),
    "coronal_poles": Param([-2.128, -2.128], _poles, "closed-loop θ3 poles, 1/s"),
}


def build_torso_law(law: str, values: Mapping[str, Any]) -> TorsoCNS:
    """The :class:`TorsoCNS` of one law from its kind's parameter values (others: defaults)."""
    from arm_dynamics.torso import TorsoParameters
    from muscle_model.torso_muscles import TorsoMuscleParameters

    from .lyapunov import SoftConstraintGains

    v = {name: spec.default for table in (_TORSO_MODEL, LYAPUNOV_PARAMETERS,
                                           SOFT_CONSTRAINT_PARAMETERS,
                                           BIAS_POLE_PLACEMENT_PARAMETERS)
         for name, spec in table.items()}
    v.update(values)
    params = TorsoParameters(mass=v["mass"], base_to_com=v["base_to_com"],
                             principal_inertia=tuple(v["principal_inertia"]), gravity=v["gravity"])
    design, poles = None, {}
    if law == "muscles":
        try:
            design = TorsoParameters.from_base_inertia(
                v["design_base_inertia"], v["mass"], v["base_to_com"]
            ).with_gravity_moment(v["design_gravity_moment"])
        except ValueError as exc:
            raise ParameterError(f"parameter 'design_base_inertia': {exc}") from None
        poles = {j: tuple(v[f"{plane}_poles"]) for j, plane in enumerate(PLANES)
                 if v[f"{plane}_poles"]}
    return TorsoCNS(
        law=law, params=params, position_gain=np.array(v["position_gain"]),
        soft=SoftConstraintGains(v["soft_sagittal_stiffness"], v["soft_coronal_stiffness"],
                                 v["soft_damping"], v["soft_c0"], v["soft_g0"], v["gravity"]),
        muscles=TorsoMuscleParameters(recruitment_gain=v["recruitment_gain"],
                                      stiffness=v["muscle_stiffness"],
                                      viscosity=v["muscle_viscosity"],
                                      spindle_position_gain=v["spindle_position_gain"],
                                      spindle_velocity_gain=v["spindle_velocity_gain"]),
        spindle_position_gain=v["spindle_position_gain"],
        spindle_velocity_gain=v["spindle_velocity_gain"],
        target=np.array(v["target_position"]), reference_start=np.array(v["reference_start"]),
        reference_duration=v["reference_duration"], design_params=design, poles=poles)


GAIN_PROGRAMMING = ModelKind(GAIN_PROGRAMMING_PARAMETERS, GainProgramming,
                             "K 4.11-4.15: gain programming of flexor/extensor pairs")
LYAPUNOV = ModelKind(LYAPUNOV_PARAMETERS, Lyapunov, "K 3.73: Lyapunov feedback torque")
SOFT_CONSTRAINT = ModelKind(SOFT_CONSTRAINT_PARAMETERS, SoftConstraint,
                            "K 3.99: soft self-rotation constraint torque")
EXCITATION_PATTERN = ModelKind(EXCITATION_PATTERN_PARAMETERS, ExcitationPattern,
                               "P 2.3: prescribed muscle excitations (constant + one pulse + a file or bag)")
BIAS_POLE_PLACEMENT = ModelKind(BIAS_POLE_PLACEMENT_PARAMETERS, BiasPolePlacement,
                                "K 5.5: gravity bias + pole-placed feedback to muscles")


def controller_name(body: Body, controller: str) -> str:
    """The controller kind a node runs: the parameter, else the body's default."""
    name = controller or body.default_controller
    if not name:
        raise BodyError(f"{body.path}: body {body.name!r} names no controller; set 'controller'")
    body.controller_defaults(name)   # the body must support it
    return name


def controller_parameters(body: Body, controller: str) -> dict[str, Param]:
    """The controller kind's parameters with the body's defaults (``controllers.<kind>``)."""
    name = controller_name(body, controller)
    return with_defaults(registry.kind("controller", name).parameters,
                         body.controller_defaults(name), f"{body.path}: controllers.{name}")


def build_controller(body: Body, controller: str, values: Mapping[str, Any],
                     reference_source: str = "generator") -> Any:
    """The controller ``controller`` (or the body's default) for ``body``."""
    name = controller_name(body, controller)
    try:
        return registry.kind("controller", name).build(body, values, reference_source)
    except ValueError as exc:
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError(str(exc)) from None
