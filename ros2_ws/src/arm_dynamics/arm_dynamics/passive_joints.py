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

No Pinocchio, so parameter tables can use the constants without loading it; the seed's two
laws are one compiled kernel (:func:`_seed_passive`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from neuromuscular_common.kernels import kernel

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

    def __post_init__(self) -> None:
        for name in ("lower", "upper", "stiffness", "damping"):       # what the kernel reads
            object.__setattr__(self, name, np.ascontiguousarray(getattr(self, name), dtype=float))


def ligament_torques(q: np.ndarray, p: PassiveJoints) -> np.ndarray:
    """P ch. 2 ligaments: −k (q − upper) above the upper limit, −k (q − lower) below, else 0."""
    return _seed_laws(q, q, p, p.ligaments, False)


def damper_torques(v: np.ndarray, p: PassiveJoints) -> np.ndarray:
    """P ch. 2 dampers: −c q̇ on every joint."""
    return _seed_laws(v, v, p, False, p.dampers)


def _seed_laws(q, v, p: PassiveJoints, ligaments: bool, dampers: bool) -> np.ndarray:
    """:func:`_seed_passive` on (n_coordinates,) arrays, or row by row on (..., n_coordinates)."""
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    n = p.lower.shape[0]
    if q.shape[-1:] != (n,) or v.shape != q.shape:
        raise ValueError(f"q {q.shape} and q̇ {v.shape} must be (..., {n}): one value per coordinate")
    out = np.empty(q.shape)
    if q.ndim == 1:
        _seed_passive(q, v, p.lower, p.upper, p.stiffness, p.damping, ligaments, dampers, out)
        return out
    for qr, vr, o in zip(q.reshape(-1, n), v.reshape(-1, n), out.reshape(-1, n)):
        _seed_passive(qr, vr, p.lower, p.upper, p.stiffness, p.damping, ligaments, dampers, o)
    return out


@kernel("void(f8[:], f8[:], f8[:], f8[:], f8[:], f8[:], b1, b1, f8[:])")
def _seed_passive(q, v, lower, upper, stiffness, damping, ligaments, dampers, out):
    """τ_ligament(q) (if ``ligaments``) + τ_damper(q̇) (if ``dampers``) per coordinate into
    ``out`` (P ch. 2): −k_i (max(q_i − upper_i, 0) + min(q_i − lower_i, 0)) − c_i q̇_i (max
    and min as numpy's: NaN propagates)."""
    for i in range(q.shape[0]):
        tau = 0.0
        if ligaments:
            above, below = q[i] - upper[i], q[i] - lower[i]
            above = 0.0 if above < 0.0 else above
            below = 0.0 if below > 0.0 else below
            tau = -stiffness[i] * (above + below)
        if dampers:
            tau = tau + -damping[i] * v[i]
        out[i] = tau


def passive_torques(q: np.ndarray, v: np.ndarray, p: PassiveJoints) -> np.ndarray:
    """τ_passive(q, q̇) = τ_ligament(q) + τ_damper(q̇) (+ the model's limit forces and other
    passive forces)."""
    tau = _seed_laws(q, v, p, p.ligaments, p.dampers)
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    if p.limit_forces:
        from .osim_forces import coordinate_limit_force

        for i, force, rotational in p.limit_forces:
            tau[..., i] += coordinate_limit_force(force, q[..., i], v[..., i], rotational)
    if p.model_forces is not None:
        tau = tau + p.model_forces(q, v)
    return tau
