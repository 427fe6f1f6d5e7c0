"""Muscles with constant moment arms about one joint each (K 4.1-4.3, the forearm's geometry)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class MuscleKinematics:
    """Muscle-space kinematics at one instant, each of shape (n_muscles,).

    length: muscle length (m) = resting length + stretch; velocity: its rate (m/s);
    stretch: x, elongation from the resting length (m); stretch_velocity: ẋ (m/s).
    """

    length: np.ndarray
    velocity: np.ndarray
    stretch: np.ndarray
    stretch_velocity: np.ndarray


class ConstantMomentArmGeometry:
    """Muscles each spanning one joint with a signed constant moment arm r_i (m).

    K's forearm: the flexor has r = −a (it pulls toward flexion, θ < 0) and the extensor
    r = +a. Stretch x_i = −r_i sin θ_j(i), so the flexor lengthens as the arm extends
    (x_f = a sin θ) and x_e = −x_f (K 4.3). Joint torque τ_j = Σ_{i on j} r_i F_i, i.e.
    a·Fe − a·Ff (K 4.1). (K uses the constant arm a in the torque but a sin θ for the stretch;
    the seed's equations are kept as printed: the mismatch is cos θ ≥ 0.92 for |θ| ≤ 0.4.)

    Args:
        muscle_names: the muscles, in array order; joint_names: the joints, in state order.
        joint_of_muscle: index into ``joint_names`` of the joint each muscle spans.
        moment_arms, resting_lengths: one per muscle, m.
    """

    def __init__(self, muscle_names: Sequence[str], joint_names: Sequence[str],
                 joint_of_muscle: Sequence[int], moment_arms: Sequence[float],
                 resting_lengths: Sequence[float]) -> None:
        self.muscle_names = tuple(muscle_names)
        self.joint_names = tuple(joint_names)
        self.joint_of_muscle = np.asarray(joint_of_muscle, dtype=int)
        self.moment_arms = np.asarray(moment_arms, dtype=np.float64)
        self.resting_lengths = np.asarray(resting_lengths, dtype=np.float64)
        n = len(self.muscle_names)
        if (self.moment_arms.shape != (n,) or self.resting_lengths.shape != (n,)
                or self.joint_of_muscle.shape != (n,)):
            raise ValueError(f"need one joint, moment arm and resting length per muscle "
                             f"({n} muscles: {list(self.muscle_names)})")
        self._minus_moment_arms = -self.moment_arms   # −r_i of the stretch (K 4.3)
        #: R (n_joints, n_muscles): τ = R F.
        self.moment_arm_matrix = np.zeros((len(self.joint_names), n))
        self.moment_arm_matrix[self.joint_of_muscle, np.arange(n)] = self.moment_arms

    def kinematics(self, position: np.ndarray, velocity: np.ndarray) -> MuscleKinematics:
        """Muscle kinematics from the joint angles θ (rad) and rates θ̇ (rad/s), (n_joints,)."""
        theta = np.asarray(position, dtype=np.float64)[self.joint_of_muscle]
        omega = np.asarray(velocity, dtype=np.float64)[self.joint_of_muscle]
        stretch = self._minus_moment_arms * np.sin(theta)                 # x = −r sin θ
        stretch_velocity = self._minus_moment_arms * np.cos(theta) * omega  # ẋ = −r cos θ θ̇
        return MuscleKinematics(self.resting_lengths + stretch, stretch_velocity,
                                stretch, stretch_velocity)

    def joint_torques(self, position: np.ndarray, force: np.ndarray) -> np.ndarray:
        """τ = R F (N m), shape (n_joints,)."""
        return self.moment_arm_matrix @ np.asarray(force, dtype=np.float64)
