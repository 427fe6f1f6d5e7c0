"""The muscle models a muscle node can run, with their parameter tables (ROS-free).

A muscle model turns joint states into muscle kinematics (published before the reflex drive
of the step is known) and, given the descending α command and the reflex drive of the step,
into muscle forces, activations and joint torques.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from neuromuscular_common import registry
from neuromuscular_common.body import Body, BodyError
from neuromuscular_common.joint_state import JointSample
from neuromuscular_common.parameters import Param, check_positive, check_required, with_defaults
from neuromuscular_common.registry import ModelKind
from neuromuscular_common.stamped_array import StampedArray, column_table

from .linear_hill import LinearHillParameters, linear_hill_force
from .moment_arm_geometry import ConstantMomentArmGeometry, MuscleKinematics

KINEMATICS_FIELDS = ("length", "velocity", "stretch", "stretch_velocity")
STATE_FIELDS = ("force", "activation", "fibre_length", "fibre_velocity", "optimal_length",
                "max_isometric_force", "drive")

_HILL_PARAMETERS: dict[str, Param] = {
    "recruitment_gain": Param(8000.0, check_positive, "F0 (K 4.3, Table 4.2) / K0 (K 5.8), N"),
    "viscosity": Param(80.0, check_positive, "B, N s/m (K 4.3) or N s/rad (K 5.8)"),
    "clip_negative_force": Param(True, None, "muscles only pull: clip F < 0 to 0"),
}

MUSCLE_NODE_PARAMETERS: dict[str, Param] = {
    "body": Param("", check_required, "body name (bodies/ search path) or body file path"),
}


@dataclass(frozen=True)
class MuscleOutput:
    """One step of muscle forces and what the afferent models need; each shape (n_muscles,)."""

    force: np.ndarray
    activation: np.ndarray
    fibre_length: np.ndarray
    fibre_velocity: np.ndarray
    optimal_length: np.ndarray
    max_isometric_force: np.ndarray
    drive: np.ndarray
    joint_torque: np.ndarray  # shape (n_joints,)
    #: B = −∂τ/∂q̇ over the coming exchange step, (n_joints, n_joints), N m s/rad, for the
    #: plant's semi-implicit coupling (hill_mtu: :meth:`.hill_muscles.HillMuscles.forces`);
    #: None: the torque is held explicitly over the step
    joint_damping: np.ndarray | None = None

    def state(self) -> np.ndarray:
        """The /muscle/state table, muscles x STATE_FIELDS."""
        return column_table(*(getattr(self, f) for f in STATE_FIELDS))


def _constant(values: np.ndarray) -> np.ndarray:
    """A per-muscle constant handed out every step (read-only: no step can change it)."""
    values.setflags(write=False)
    return values


class LinearHillMuscles:
    """Linear Hill muscles with constant moment arms: K 4.1 geometry, K 4.3 force, K 4.7-4.8
    drive (the forearm's flexor/extensor pair; any number of muscles on any joints).

    Per muscle the body gives ``joint``, ``moment_arm`` (m, signed: − pulls toward −θ) and
    ``resting_length`` (m). Mapping to the afferent models (documented choice): fibre length =
    muscle length (no tendon in K's model), optimal length = resting length, fibre velocity =
    stretch velocity, activation = the total α drive clipped to [0, 1], max isometric force =
    F0 (the force at unit drive).
    """

    def __init__(self, body: Body, values: Mapping[str, Any]) -> None:
        self.geometry = ConstantMomentArmGeometry(
            body.muscle_names, body.joint_names, [body.joint_index(m) for m in body.muscles],
            body.muscle_parameter("moment_arm"), body.muscle_parameter("resting_length"))
        self.hill = LinearHillParameters(values["recruitment_gain"], values["viscosity"],
                                         bool(values["clip_negative_force"]))
        self.muscle_names = self.geometry.muscle_names
        self.joint_names = self.geometry.joint_names
        self._max_force = _constant(np.full(len(self.muscle_names), self.hill.recruitment_gain))
        self._kinematics: MuscleKinematics | None = None
        self._position: np.ndarray | None = None

    def kinematics(self, position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Muscle kinematics of the step (kept for :meth:`forces`), muscles x KINEMATICS_FIELDS."""
        self._position = np.asarray(position, dtype=np.float64)
        self._kinematics = k = self.geometry.kinematics(position, velocity)
        return column_table(k.length, k.velocity, k.stretch, k.stretch_velocity)

    def forces(self, alpha_drive: np.ndarray, stiffness: np.ndarray,
               reflex_drive: np.ndarray) -> MuscleOutput:
        """K 4.7-4.8: F = F0 (U + reflex) + K x + B ẋ for the kinematics of this step."""
        if self._kinematics is None:
            raise RuntimeError("forces() called before kinematics() for this step")
        k = self._kinematics
        drive = np.asarray(alpha_drive) + np.asarray(reflex_drive)
        force = linear_hill_force(drive, stiffness, k.stretch, k.stretch_velocity, self.hill)
        return MuscleOutput(force=force, activation=drive.clip(0.0, 1.0),
                            fibre_length=k.length, fibre_velocity=k.velocity,
                            optimal_length=self.geometry.resting_lengths,
                            max_isometric_force=self._max_force,
                            drive=drive,
                            joint_torque=self.geometry.joint_torques(self._position, force))


class TorsoMuscles:
    """The six torso muscles of K ch. 5 (Table 5.4 order, :mod:`.torso_geometry`).

    Kinematics: length L = ‖o − A(θ) p‖ (K 5.1-5.2, m) and its rate (m/s); the *stretch* of
    K 5.8-5.9 is written on the plane's angle, s = σ θj (rad) and ṡ (rad/s)
    (:func:`.torso_geometry.angular_stretch`), so the stiffness K is in N/rad and the spindle
    gains in 1/rad, s/rad. Force K 5.8: F = K0 (U + MS − MS′) + K s + B ṡ (the reflex drive
    MS − MS′ comes from spindle_reflex), clipped at 0. Joint torque: the K 5.7 moments M in
    the seed's axes, sent to the plant as the body-axes torque N = B⁻¹(θ) M (K 3.10).
    Afferent inputs as the forearm: fibre length = L, optimal length = Table 5.4 resting
    length, fibre velocity = L̇, activation = drive clipped to [0, 1], max force = K0.
    """

    def __init__(self, body: Body, values: Mapping[str, Any]) -> None:
        from .torso_geometry import RESTING_LENGTHS, TORSO_MUSCLES

        self.muscle_names = tuple(m.name for m in TORSO_MUSCLES)
        self.joint_names = ("theta1", "theta2", "theta3")
        if (body.muscle_names, body.joint_names) != (self.muscle_names, self.joint_names):
            raise BodyError(f"{body.path}: muscle kind 'torso_linear_hill' is Table 5.4: muscles "
                            f"{list(self.muscle_names)} on joints {list(self.joint_names)}, in "
                            f"this order; the body lists {list(body.muscle_names)} on "
                            f"{list(body.joint_names)}")
        self.resting_lengths = _constant(RESTING_LENGTHS.copy())
        self.hill = LinearHillParameters(values["recruitment_gain"], values["viscosity"],
                                         bool(values["clip_negative_force"]))
        self._max_force = _constant(np.full(len(self.muscle_names), self.hill.recruitment_gain))
        self._state: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None

    def kinematics(self, position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        from arm_dynamics.euler import inverse_rate_matrix

        from .torso_geometry import angular_stretch, muscle_length_rates, muscle_lengths

        q = np.asarray(position, dtype=np.float64)
        qd = np.asarray(velocity, dtype=np.float64)
        length = muscle_lengths(q)
        rate = muscle_length_rates(q, inverse_rate_matrix(q) @ qd)
        s, s_dot = angular_stretch(q, qd)
        self._state = (q, length, rate, s, s_dot)
        return column_table(length, rate, s, s_dot)

    def forces(self, alpha_drive: np.ndarray, stiffness: np.ndarray,
               reflex_drive: np.ndarray) -> MuscleOutput:
        from arm_dynamics.torso import body_torque_from_moment

        from .torso_geometry import muscle_moments

        if self._state is None:
            raise RuntimeError("forces() called before kinematics() for this step")
        q, length, rate, s, s_dot = self._state
        drive = np.asarray(alpha_drive) + np.asarray(reflex_drive)
        force = linear_hill_force(drive, stiffness, s, s_dot, self.hill)
        return MuscleOutput(force=force, activation=drive.clip(0.0, 1.0),
                            fibre_length=length, fibre_velocity=rate,
                            optimal_length=self.resting_lengths,
                            max_isometric_force=self._max_force,
                            drive=drive,
                            joint_torque=body_torque_from_moment(q, muscle_moments(q, force)))


LINEAR_HILL = ModelKind(_HILL_PARAMETERS, LinearHillMuscles,
                        "K 4.3: linear Hill muscles, constant moment arms")
TORSO_LINEAR_HILL = ModelKind(_HILL_PARAMETERS, TorsoMuscles,
                              "K 5.1-5.8: the six torso muscles of Table 5.4")


def muscle_kind(body: Body) -> ModelKind:
    if body.muscle_model is None:
        raise BodyError(f"{body.path}: body {body.name!r} has no muscles")
    return registry.kind("muscles", body.muscle_model.kind)


def muscle_parameters(body: Body) -> dict[str, Param]:
    """The muscle kind's parameters with the body's defaults (``muscles.parameters``)."""
    return with_defaults(muscle_kind(body).parameters, body.muscle_model.parameters,
                         f"{body.path}: muscles.parameters")


def build_muscles(body: Body, values: Mapping[str, Any]) -> LinearHillMuscles | TorsoMuscles:
    return muscle_kind(body).build(body, values)


def kinematics_table(model: Any, sample: JointSample) -> np.ndarray:
    """/muscle/kinematics of a step from its /joint_states (muscles × KINEMATICS_FIELDS)."""
    return model.kinematics(sample.position, sample.velocity)


def forces_from(model: Any, command: StampedArray, reflex: StampedArray) -> MuscleOutput:
    """The step's muscle output from /cns/command (α drive, stiffness) and /reflex/drive."""
    return model.forces(command.column("alpha_drive"), command.column("stiffness"),
                        reflex.column("reflex_drive"))
