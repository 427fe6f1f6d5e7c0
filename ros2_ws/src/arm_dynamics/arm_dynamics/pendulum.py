"""Links hinged on independent joints, each a pendulum under gravity (K 4.1 per joint).

K's forearm is one such link on the elbow (K ch. 4, Table 4.1); a body with several joints of
this kind has one independent link per joint (no inertial coupling between them). Angle
convention (K 4.1): θ = 0 with the link vertical, positive = extension; gravity acts to
extend (the weight's moment is + m g l sin θ). SI units; every array has shape (n_joints,).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .integrators import rk4_substeps
from .joint_plant import JointPlant


def _one(value: float) -> tuple[float, ...]:
    return (value,)


@dataclass(frozen=True)
class PendulumParameters:
    """Per-joint link parameters; defaults are K Table 4.1 (one joint, the forearm).

    Attributes:
        inertia: moment of inertia about the joint, kg m^2 (0.2).
        mass: link mass, kg (1.85).
        gravity: m/s^2 (9.8, as K uses), one value for the body.
        weight_lever_arm: joint to centre of mass, m (0.25).
        external_force_lever_arm: joint to where the external force acts, m. K does not
            print it for the forearm (K 4.4 case 5 says only "at the wrist"); 0.30 m is
            chosen, a typical human elbow-to-wrist distance.
    """

    inertia: tuple[float, ...] = field(default_factory=lambda: _one(0.2))
    mass: tuple[float, ...] = field(default_factory=lambda: _one(1.85))
    gravity: float = 9.8
    weight_lever_arm: tuple[float, ...] = field(default_factory=lambda: _one(0.25))
    external_force_lever_arm: tuple[float, ...] = field(default_factory=lambda: _one(0.30))

    @property
    def gravity_moment(self) -> np.ndarray:
        """m g l per joint, N m: the weight's moment at θ = π/2."""
        return np.array([m * self.gravity * l for m, l in zip(self.mass, self.weight_lever_arm)])


class PendulumPlant(JointPlant):
    """K 4.1 per joint: I θ̈ = τ_muscle + m g l sin θ − L_w F_ext.

    ``τ_muscle`` is the net muscle torque (a·Fe − a·Ff for K's pair) computed by the muscle
    model; ``F_ext`` a constant force per joint, perpendicular to the link at L_w, positive
    when it resists extension (K 4.4 case 5). Each exchange step is integrated by RK4 in
    sub-steps of at most ``max_substep`` s (:func:`.integrators.substeps`), the torque held.
    """

    def __init__(self, joint_names: tuple[str, ...],
                 params: PendulumParameters = PendulumParameters(),
                 external_force: tuple[float, ...] = (0.0,), max_substep: float = 0.001) -> None:
        self.joint_names = tuple(joint_names)
        n = len(self.joint_names)
        for name in ("inertia", "mass", "weight_lever_arm", "external_force_lever_arm"):
            if len(getattr(params, name)) != n:
                raise ValueError(f"parameter '{name}' has {len(getattr(params, name))} values, "
                                 f"expected {n} (one per joint {list(self.joint_names)})")
        if len(external_force) != n:
            raise ValueError(f"parameter 'external_force' has {len(external_force)} values, "
                             f"expected {n} (one per joint {list(self.joint_names)})")
        if not max_substep > 0.0:
            raise ValueError(f"parameter 'max_substep' = {max_substep} must be > 0")
        self.max_substep = float(max_substep)
        self.params = params
        self.external_force = np.asarray(external_force, dtype=np.float64)
        self._gravity_moment = params.gravity_moment
        self._inertia = np.asarray(params.inertia, dtype=np.float64)
        self._load = np.asarray(params.external_force_lever_arm) * self.external_force

    def acceleration(self, position: np.ndarray, velocity: np.ndarray,
                     joint_torque: np.ndarray) -> np.ndarray:
        """θ̈ (rad/s^2) from θ, θ̇ and the applied muscle torque (N m), all (n_joints,)."""
        moment = joint_torque + self._gravity_moment * np.sin(position) - self._load
        return moment / self._inertia

    def step(self, position: np.ndarray, velocity: np.ndarray, joint_torque: np.ndarray,
             dt: float, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Advance (θ, θ̇) by ``dt`` seconds with the muscle torque held over the step: RK4 in
        ⌈dt/max_substep⌉ equal sub-steps (time-invariant: ``t`` is not used)."""
        return rk4_substeps(self.acceleration, position, velocity, joint_torque, dt,
                            self.max_substep)
