"""The torso plant (K ch. 3) seen through joint states, as the plant node runs it.

The graph's joint state of the torso is (q, q̇) = (θ, θ̇): the three Euler angles theta1..3
(rad) and their rates (rad/s) — not the body angular velocity W; W = B⁻¹(θ) θ̇ (K 3.4). The
torque input (JointState effort, one value per joint name) is the **body-axes torque N**
(N m, components along body X, Y, Z: the three rotation axes of θ1, θ2, θ3 at upright); the
seed's inertial-axes torques M become N = B⁻¹(θ) M (K 3.10) before they reach the plant.

Each step also yields the base reaction r (inertial axes, N, formulation (a), K 3.57) and the
hard-stop constraint torque τ (N m, ≥ 0, 0 out of contact), for the state and torque of the
step (published by the plant node on /plant/reaction and /plant/constraint).
"""
from __future__ import annotations

import numpy as np

from neuromuscular_common import topics
from neuromuscular_common.outputs import Output

from .euler import inverse_rate_matrix, rate_matrix
from .integrators import substeps
from .joint_plant import JointPlant
from .torso import TorsoParameters, TorsoPlant


class TorsoJointPlant(JointPlant):
    """:class:`arm_dynamics.torso.TorsoPlant` with the (q, q̇) interface of the forearm plant."""

    joint_names = TorsoPlant.joint_names
    #: The extra per-step outputs the plant node publishes (stamped with the step of q, q̇, N).
    outputs = (Output(topics.PLANT_REACTION, entities=("base",), fields=("fx", "fy", "fz")),
               Output(topics.PLANT_CONSTRAINT, entities=("theta2_stop",),
                      fields=("torque", "in_contact")))

    def __init__(self, plant: TorsoPlant, max_substep: float = 0.001) -> None:
        if not max_substep > 0.0:
            raise ValueError(f"parameter 'max_substep' = {max_substep} must be > 0")
        self.plant = plant
        self.max_substep = float(max_substep)

    @property
    def params(self) -> TorsoParameters:
        return self.plant.params

    @staticmethod
    def state(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """x = [θ, W] from θ and θ̇."""
        q = np.asarray(q, dtype=np.float64)
        return np.concatenate([q, inverse_rate_matrix(q) @ np.asarray(qd, dtype=np.float64)])

    def step(self, q: np.ndarray, qd: np.ndarray, torque: np.ndarray,
             dt: float, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Advance by ``dt`` s with the body torque N held: ⌈dt/max_substep⌉ equal RK4
        sub-steps of TorsoPlant.step, each deciding the stop's contact mode at its start and
        projecting onto the stop after it (time-invariant: ``t`` is not used)."""
        n, h = substeps(dt, self.max_substep)
        x = self.state(q, qd)
        for _ in range(n):
            x = self.plant.step(x, torque, h)
        theta = x[:3].copy()
        return theta, rate_matrix(theta) @ x[3:]

    def output_values(self, q: np.ndarray, qd: np.ndarray,
                      torque: np.ndarray) -> dict[str, np.ndarray]:
        """Topic → value: base reaction [fx, fy, fz] (N, inertial) and [τ, in_contact] of the
        stop at (q, q̇, N)."""
        x = self.state(q, qd)
        tau = self.plant.stop_torque(x, torque)
        contact = 1.0 if (self.plant.on_stop(x)
                          and self.plant.stop_torque_unclipped(x, torque) >= 0.0) else 0.0
        return {topics.PLANT_REACTION: self.plant.reaction(x, torque),
                topics.PLANT_CONSTRAINT: np.array([tau, contact])}
