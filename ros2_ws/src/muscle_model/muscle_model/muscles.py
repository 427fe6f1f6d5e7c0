"""The muscle models a muscle node can run, with their parameter tables (ROS-free).

A muscle model turns joint states into muscle kinematics (published before the reflex drive
of the step is known) and, given the descending α command and the reflex drive of the step,
into muscle forces, activations and joint torques.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from neuromuscular_common.parameters import (Param, ParameterError, check_choice, check_float_list,
                                             check_names, check_positive)

from .forearm_geometry import ElbowMomentArmGeometry, MuscleKinematics
from .linear_hill import LinearHillParameters, linear_hill_force

KINEMATICS_FIELDS = ("length", "velocity", "stretch", "stretch_velocity")
STATE_FIELDS = ("force", "activation", "fibre_length", "fibre_velocity", "optimal_length",
                "max_isometric_force", "drive")

MUSCLE_PARAMETERS: dict[str, dict[str, Param]] = {
    "forearm": {
        "muscle_names": Param(["biceps", "triceps"], check_names, "muscles, in array order"),
        "joint_name": Param("elbow", None, "the joint the muscles span"),
        "moment_arms": Param([-0.05, 0.05], check_float_list,
                             "signed moment arm per muscle, m (flexor -a, extensor +a; K Table 4.1)"),
        "resting_lengths": Param([0.1157, 0.134], check_float_list,
                                 "resting (= optimal fibre) length per muscle, m (not in K: "
                                 "BIClong/TRIlong of the OpenSim upper-limb model)"),
        "recruitment_gain": Param(8000.0, check_positive, "F0, N (K 4.3, Table 4.2)"),
        "viscosity": Param(80.0, check_positive, "B, N s/m (K 4.3)"),
        "clip_negative_force": Param(True, None, "muscles only pull: clip F < 0 to 0"),
    },
    "torso": {
        "recruitment_gain": Param(8000.0, check_positive, "K0, N (K 5.8, Table 5.1)"),
        "viscosity": Param(80.0, check_positive, "B, N s/rad (K 5.8, Table 5.1)"),
        "clip_negative_force": Param(True, None, "muscles only pull: clip F < 0 to 0"),
    },
}

MUSCLE_NODE_PARAMETERS: dict[str, Param] = {
    "model": Param("forearm", check_choice(*MUSCLE_PARAMETERS), "muscle model"),
}


def muscle_node_parameters(model: str) -> dict[str, Param]:
    return {**MUSCLE_NODE_PARAMETERS, **MUSCLE_PARAMETERS[model]}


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

    def state(self) -> np.ndarray:
        """The /muscle/state table, muscles x STATE_FIELDS."""
        return np.column_stack([getattr(self, f) for f in STATE_FIELDS])


class LinearHillForearmMuscles:
    """The forearm's flexor/extensor pair: K 4.1 geometry, K 4.3 force, K 4.7-4.8 drive.

    Mapping to the afferent models (documented choice): fibre length = muscle length
    (no tendon in K's model), optimal length = resting length, fibre velocity = stretch
    velocity, activation = the total α drive clipped to [0, 1], max isometric force = F0
    (the force at unit drive).
    """

    def __init__(self, values: Mapping[str, Any]) -> None:
        names = values["muscle_names"]
        for key in ("moment_arms", "resting_lengths"):
            if len(values[key]) != len(names):
                raise ParameterError(f"parameter '{key}' has {len(values[key])} values, expected "
                                     f"{len(names)} (one per muscle {list(names)})")
        self.geometry = ElbowMomentArmGeometry(names, values["moment_arms"],
                                               values["resting_lengths"], values["joint_name"])
        self.hill = LinearHillParameters(values["recruitment_gain"], values["viscosity"],
                                         bool(values["clip_negative_force"]))
        self.muscle_names = self.geometry.muscle_names
        self.joint_names = self.geometry.joint_names
        self._kinematics: MuscleKinematics | None = None
        self._position: np.ndarray | None = None

    def kinematics(self, position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Muscle kinematics of the step (kept for :meth:`forces`), muscles x KINEMATICS_FIELDS."""
        self._position = np.asarray(position, dtype=np.float64)
        self._kinematics = k = self.geometry.kinematics(position, velocity)
        return np.column_stack([k.length, k.velocity, k.stretch, k.stretch_velocity])

    def forces(self, alpha_drive: np.ndarray, stiffness: np.ndarray,
               reflex_drive: np.ndarray) -> MuscleOutput:
        """K 4.7-4.8: F = F0 (U + reflex) + K x + B ẋ for the kinematics of this step."""
        if self._kinematics is None:
            raise RuntimeError("forces() called before kinematics() for this step")
        k = self._kinematics
        drive = np.asarray(alpha_drive) + np.asarray(reflex_drive)
        force = linear_hill_force(drive, stiffness, k.stretch, k.stretch_velocity, self.hill)
        n = len(self.muscle_names)
        return MuscleOutput(force=force, activation=np.clip(drive, 0.0, 1.0),
                            fibre_length=k.length, fibre_velocity=k.velocity,
                            optimal_length=self.geometry.resting_lengths,
                            max_isometric_force=np.full(n, self.hill.recruitment_gain),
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

    def __init__(self, values: Mapping[str, Any]) -> None:
        from .torso_geometry import RESTING_LENGTHS, TORSO_MUSCLES

        self.muscle_names = tuple(m.name for m in TORSO_MUSCLES)
        self.joint_names = ("theta1", "theta2", "theta3")
        self.resting_lengths = RESTING_LENGTHS.copy()
        self.hill = LinearHillParameters(values["recruitment_gain"], values["viscosity"],
                                         bool(values["clip_negative_force"]))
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
        return np.column_stack([length, rate, s, s_dot])

    def forces(self, alpha_drive: np.ndarray, stiffness: np.ndarray,
               reflex_drive: np.ndarray) -> MuscleOutput:
        from arm_dynamics.torso import body_torque_from_moment

        from .torso_geometry import muscle_moments

        if self._state is None:
            raise RuntimeError("forces() called before kinematics() for this step")
        q, length, rate, s, s_dot = self._state
        drive = np.asarray(alpha_drive) + np.asarray(reflex_drive)
        force = linear_hill_force(drive, stiffness, s, s_dot, self.hill)
        n = len(self.muscle_names)
        return MuscleOutput(force=force, activation=np.clip(drive, 0.0, 1.0),
                            fibre_length=length, fibre_velocity=rate,
                            optimal_length=self.resting_lengths,
                            max_isometric_force=np.full(n, self.hill.recruitment_gain),
                            drive=drive,
                            joint_torque=body_torque_from_moment(q, muscle_moments(q, force)))


def build_muscles(model: str, values: Mapping[str, Any]) -> LinearHillForearmMuscles | TorsoMuscles:
    if model == "forearm":
        return LinearHillForearmMuscles(values)
    if model == "torso":
        return TorsoMuscles(values)
    raise ValueError(f"unknown muscle model {model!r}; known: {sorted(MUSCLE_PARAMETERS)}")
