"""The forearm: one rigid link on the elbow, pulled by a flexor and an extensor (K ch. 4).

Angle convention (K 4.1): θ = 0 with the forearm vertical, positive = extension; gravity
acts to extend (the weight's moment is + m g l sin θ). SI units throughout.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .integrators import rk4_step


@dataclass(frozen=True)
class ForearmParameters:
    """Table 4.1 of K, plus the external-force lever arm (not in the seed).

    Attributes:
        inertia: moment of inertia about the elbow, kg m^2 (0.2).
        mass: forearm mass, kg (1.85).
        gravity: m/s^2 (9.8, as K uses).
        weight_lever_arm: elbow to centre of mass, m (0.25).
        external_force_lever_arm: elbow to the wrist, where the external force acts, m.
            K does not print it (K 4.4 case 5 says only "at the wrist"); 0.30 m is chosen,
            a typical human elbow-to-wrist distance.
    """

    inertia: float = 0.2
    mass: float = 1.85
    gravity: float = 9.8
    weight_lever_arm: float = 0.25
    external_force_lever_arm: float = 0.30

    @property
    def gravity_moment(self) -> float:
        """m g l, N m: the weight's moment at θ = π/2."""
        return self.mass * self.gravity * self.weight_lever_arm


class ForearmPlant:
    """K 4.1: I θ̈ = τ_muscle + m g l sin θ − L_w F_ext.

    ``τ_muscle`` is the net muscle torque a·Fe − a·Ff computed by the muscle model;
    ``F_ext`` is a constant force at the wrist, perpendicular to the forearm, positive when
    it resists extension (K 4.4 case 5).
    """

    joint_names = ("elbow",)

    def __init__(self, params: ForearmParameters = ForearmParameters(),
                 external_force: float = 0.0) -> None:
        self.params = params
        self.external_force = float(external_force)

    def acceleration(self, position: np.ndarray, velocity: np.ndarray,
                     joint_torque: np.ndarray) -> np.ndarray:
        """θ̈ (rad/s^2), shape (1,), from θ, θ̇ and the applied muscle torque (N m)."""
        p = self.params
        moment = (joint_torque + p.gravity_moment * np.sin(position)
                  - p.external_force_lever_arm * self.external_force)
        return moment / p.inertia

    def step(self, position: np.ndarray, velocity: np.ndarray, joint_torque: np.ndarray,
             dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Advance (θ, θ̇) by ``dt`` seconds with the muscle torque held over the step."""
        return rk4_step(self.acceleration, position, velocity, joint_torque, dt)
