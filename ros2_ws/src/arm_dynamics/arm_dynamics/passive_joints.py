"""The seed's passive joint torques (P ch. 2): ligament springs beyond the limits, dampers;
and an OpenSim model's own CoordinateLimitForces.

τ_passive = τ_ligament(q) + τ_damper(q̇) + τ_limit(q, q̇), one value per coordinate:

* ligaments: a linear spring active only beyond a joint limit, τ_lig,i = −k_i (q_i − upper_i)
  above, −k_i (q_i − lower_i) below, 0 inside;
* dampers on every joint, always active: τ_damp,i = −c_i q̇_i, c = 1.745e−4 N·m·s/deg;
* the model's ``CoordinateLimitForce``s (OpenSim's, :func:`.osim_forces.coordinate_limit_force`)
  on the coordinates they name, when the plant is built from a model that has them;
* the model's other passive forces (SpringGeneralizedForce, Ligament, PathSpring,
  BushingForce: a :class:`.model_forces.ModelForces`), likewise.

Plain numpy (no Pinocchio), so parameter tables can use the constants without loading it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

SEED_DAMPING_PER_DEG = 1.745e-4
"""P ch. 2 joint damper, N·m·s/deg."""
SEED_DAMPING = SEED_DAMPING_PER_DEG * 180.0 / math.pi
"""The same in N·m·s/rad (0.0099982)."""
DEFAULT_LIGAMENT_STIFFNESS = 20.0
"""N·m/rad beyond a limit (chosen, not in the seed): the macaque's largest static load, the
shoulder's gravity torque with the arm held out (≈ 0.5 N·m), then penetrates ≈ 1.4°; the
stiffest mode it adds (the wrist, ≈ 7e−5 kg m²) has ω ≈ 530 rad/s, ω·dt ≈ 0.5 at the 1 ms
exchange step, well inside RK4's stability limit (2.8)."""


@dataclass(frozen=True)
class PassiveJoints:
    """Ligament (beyond-limit spring) and damper parameters, one value per coordinate.

    ``lower`` / ``upper``: limits, rad; ``stiffness``: N·m/rad beyond a limit; ``damping``:
    N·m·s/rad. ``ligaments`` / ``dampers`` switch either off. ``limit_forces``: (coordinate
    index, :class:`~arm_dynamics.osim.CoordinateLimitForce`, rotational) of the model's own
    limit forces (none by default). ``model_forces``: None, or a callable τ(q, q̇) (joint
    order; :class:`~arm_dynamics.model_forces.ModelForces`) of the model's other passive forces.
    """

    lower: np.ndarray
    upper: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    ligaments: bool = True
    dampers: bool = True
    limit_forces: tuple = ()
    model_forces: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None


def ligament_torques(q: np.ndarray, p: PassiveJoints) -> np.ndarray:
    """P ch. 2 ligaments: −k (q − upper) above the upper limit, −k (q − lower) below the lower, else 0."""
    if not p.ligaments:
        return np.zeros_like(np.asarray(q, dtype=float))
    q = np.asarray(q, dtype=float)
    return -p.stiffness * (np.maximum(q - p.upper, 0.0) + np.minimum(q - p.lower, 0.0))


def damper_torques(v: np.ndarray, p: PassiveJoints) -> np.ndarray:
    """P ch. 2 dampers: −c q̇ on every joint."""
    v = np.asarray(v, dtype=float)
    return -p.damping * v if p.dampers else np.zeros_like(v)


def passive_torques(q: np.ndarray, v: np.ndarray, p: PassiveJoints) -> np.ndarray:
    """τ_passive(q, q̇) = τ_ligament(q) + τ_damper(q̇) (+ the model's limit forces and other
    passive forces)."""
    tau = ligament_torques(q, p) + damper_torques(v, p)
    if p.limit_forces:
        from .osim_forces import coordinate_limit_force

        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        tau = np.array(tau, dtype=float)
        for i, force, rotational in p.limit_forces:
            tau[..., i] += coordinate_limit_force(force, q[..., i], v[..., i], rotational)
    if p.model_forces is not None:
        tau = tau + p.model_forces(q, v)
    return tau
