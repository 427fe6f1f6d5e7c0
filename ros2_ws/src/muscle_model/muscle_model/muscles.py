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


def build_muscles(model: str, values: Mapping[str, Any]) -> LinearHillForearmMuscles:
    if model == "forearm":
        return LinearHillForearmMuscles(values)
    raise ValueError(f"unknown muscle model {model!r}; known: {sorted(MUSCLE_PARAMETERS)}")
