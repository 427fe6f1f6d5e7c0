"""An OpenSim model's skeleton as a plant: Pinocchio dynamics with the seed's passive joints.

The plant kind ``osim_skeleton`` (registry role ``plant``) reads the body's ``.osim`` file
(:mod:`.osim`), builds its URDF and Pinocchio model (:mod:`.urdf`, :mod:`.rigid_body`) and
integrates M(q) q̈ + C + G = τ + τ_ligament(q) + τ_damper(q̇) (SPEC §4, P 2.15, 2.19) with
RK4 and the joint torque τ held over the exchange step, like every plant of the graph. Joint
state = the model's coordinates in its own order (rad, rad/s); effort = generalized force per
coordinate (N m).

Model files: a relative ``model_file`` is looked up in the directories of
``$NMLOOP_MODEL_PATH`` and then in the repository's ``models/`` folder (the third-party models
with their licences); an absolute path is used as is.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from neuromuscular_common import search_path

from .integrators import rk4_step
from .osim import OsimModel, load_osim
from .rigid_body import PassiveJoints, RigidBody, forward_dynamics, from_osim

MODEL_PATH_ENV = "NMLOOP_MODEL_PATH"


def repository_models() -> Path:
    """The repository's ``models/`` folder, found above this file (source or install tree)."""
    for parent in Path(__file__).resolve().parents:
        if (parent / "models").is_dir() and (parent / "ros2_ws").is_dir():
            return parent / "models"
    return Path("models").resolve()


def find_model_file(model_file: str) -> Path:
    """An ``.osim`` file by absolute path, or relative to $NMLOOP_MODEL_PATH / ``models/``."""
    path = Path(model_file).expanduser()
    if path.is_absolute():
        if not path.is_file():
            raise FileNotFoundError(f"model file {path} does not exist")
        return path
    dirs = search_path.directories(MODEL_PATH_ENV, repository_models())
    for directory in dirs:
        if (directory / path).is_file():
            return (directory / path).resolve()
    raise FileNotFoundError(f"model file {model_file!r} is in none of {[str(d) for d in dirs]}")


def joint_limits(model: OsimModel) -> dict[str, tuple[float, float]]:
    """Coordinate name → (lower, upper) range of the .osim, rad."""
    return {c.name: (float(c.range[0]), float(c.range[1])) for c in model.coordinates}


class SkeletonPlant:
    """The rigid skeleton of an OpenSim model under joint torques (the plant kind
    ``osim_skeleton``)."""

    def __init__(self, rigid_body: RigidBody) -> None:
        self.rigid_body = rigid_body
        self.joint_names = rigid_body.coordinate_names

    def acceleration(self, position: np.ndarray, velocity: np.ndarray,
                     joint_torque: np.ndarray) -> np.ndarray:
        """q̈ (rad/s²) with the passive ligament and damper torques (ABA)."""
        return forward_dynamics(self.rigid_body, position, velocity, joint_torque, True)

    def step(self, position: np.ndarray, velocity: np.ndarray, joint_torque: np.ndarray,
             dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Advance (q, q̇) by ``dt`` s with the joint torque held over the step (RK4)."""
        return rk4_step(self.acceleration, position, velocity, joint_torque, dt)


def skeleton_plant(model: OsimModel, ligament_stiffness: float, damping: float,
                   ligaments: bool = True, dampers: bool = True) -> SkeletonPlant:
    """The plant of ``model``: ligaments beyond the .osim coordinate ranges, dampers on every
    coordinate (SPEC §4)."""
    limits = joint_limits(model)
    n = len(limits)
    lower = np.array([limits[c][0] for c in model.coordinate_names])
    upper = np.array([limits[c][1] for c in model.coordinate_names])
    passive = PassiveJoints(lower, upper, np.full(n, float(ligament_stiffness)),
                            np.full(n, float(damping)), ligaments, dampers)
    return SkeletonPlant(from_osim(model, passive))
