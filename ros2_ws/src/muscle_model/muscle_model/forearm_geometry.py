"""Muscle geometry of K's forearm (K 4.1-4.3): constant moment arms, stretch a sin θ."""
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


class ElbowMomentArmGeometry:
    """Muscles spanning one joint with signed constant moment arms r_i (m).

    K's forearm: the flexor has r = −a (it pulls toward flexion, θ < 0) and the extensor
    r = +a. Stretch x_i = −r_i sin θ, so the flexor lengthens as the arm extends
    (x_f = a sin θ) and x_e = −x_f (K 4.3). Joint torque τ = Σ r_i F_i, i.e. a·Fe − a·Ff
    (K 4.1). (K uses the constant arm a in the torque but a sin θ for the stretch; the
    seed's equations are kept as printed: the mismatch is cos θ ≥ 0.92 for |θ| ≤ 0.4.)
    """

    def __init__(self, muscle_names: Sequence[str], moment_arms: Sequence[float],
                 resting_lengths: Sequence[float], joint_name: str = "elbow") -> None:
        self.muscle_names = tuple(muscle_names)
        self.joint_names = (joint_name,)
        self.moment_arms = np.asarray(moment_arms, dtype=np.float64)
        self.resting_lengths = np.asarray(resting_lengths, dtype=np.float64)
        n = len(self.muscle_names)
        if self.moment_arms.shape != (n,) or self.resting_lengths.shape != (n,):
            raise ValueError(f"need one moment arm and one resting length per muscle "
                             f"({n} muscles: {list(self.muscle_names)})")

    def kinematics(self, position: np.ndarray, velocity: np.ndarray) -> MuscleKinematics:
        """Muscle kinematics from the joint angle θ (rad) and rate θ̇ (rad/s), shape (1,)."""
        theta, omega = float(position[0]), float(velocity[0])
        stretch = -self.moment_arms * np.sin(theta)
        stretch_velocity = -self.moment_arms * np.cos(theta) * omega
        return MuscleKinematics(self.resting_lengths + stretch, stretch_velocity,
                                stretch, stretch_velocity)

    def joint_torques(self, position: np.ndarray, force: np.ndarray) -> np.ndarray:
        """τ = Σ r_i F_i (N m), shape (1,)."""
        return np.array([float(self.moment_arms @ np.asarray(force, dtype=np.float64))])
