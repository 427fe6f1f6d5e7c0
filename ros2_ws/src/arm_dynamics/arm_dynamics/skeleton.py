"""An OpenSim model's skeleton as a plant: Pinocchio dynamics with the seed's passive joints.

The plant kind ``osim_skeleton`` (registry role ``plant``) reads the body's ``.osim`` file
(:mod:`.osim`), builds its URDF and Pinocchio model (:mod:`.urdf`, :mod:`.rigid_body`) and
integrates M(q) q̈ + C + G = τ + τ_ligament(q) + τ_damper(q̇) (P ch. 2, P 2.15, 2.19) with
RK4 and the joint torque τ held over the exchange step, like every plant of the graph, in
sub-steps of at most ``max_substep`` (1 ms: the light distal segments' ligament and damper
modes need it; at a 1 ms exchange step one sub-step), and, when the muscles give their joint
damping B = −∂τ/∂q̇ with the torque, the step's end corrected implicitly to
τ − B (q̇_k+1 − q̇_k) (:func:`.integrators.implicit_damper_correction`; muscle_model's
hill_mtu, "Coupling"). Joint
state = the model's coordinates in its own order (rad, rad/s); effort = generalized force per
coordinate (N m). Joints may be prescribed (``prescribed_*`` parameters, :mod:`.prescribed`):
they follow their functions of time, the others the partitioned dynamics, and their effort is
the inverse-dynamics torque the motion needs (:meth:`SkeletonPlant.joint_effort`).

Model files: a relative ``model_file`` is looked up in the directories of
``$NMLOOP_MODEL_PATH`` and then in the repository's ``models/`` folder (the third-party models
with their licences); an absolute path is used as is.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from neuromuscular_common import search_path

from .integrators import implicit_damper_correction, rk4_substeps, rk4_step_timed, substeps
from .joint_plant import JointPlant
from .osim import OsimModel, load_osim
from .prescribed import PrescribedMotion, partitioned_acceleration, required_torque
from .rigid_body import PassiveJoints, RigidBody, forward_dynamics, from_osim, mass_matrix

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


class SkeletonPlant(JointPlant):
    """The rigid skeleton of an OpenSim model under joint torques (the plant kind
    ``osim_skeleton``), optionally with prescribed joints (:mod:`.prescribed`).

    Without prescribed joints: RK4 with the torque held on ABA (P 2.15, 2.19). With them: the
    prescribed joints' (q, q̇) are their functions' values at every step end (and at t = 0),
    the free joints integrate the partitioned dynamics by RK4 (stages at t, t + dt/2, t + dt;
    :func:`.prescribed.partitioned_acceleration`), and the effort published for a prescribed
    joint is the inverse-dynamics torque τ_ID at the state's time (:meth:`joint_effort`).
    """

    def __init__(self, rigid_body: RigidBody, prescribed: PrescribedMotion | None = None,
                 max_substep: float = 0.001) -> None:
        self.rigid_body = rigid_body
        self.max_substep = float(max_substep)
        self.joint_names = rigid_body.coordinate_names
        self.prescribed = prescribed

    def acceleration(self, position: np.ndarray, velocity: np.ndarray,
                     joint_torque: np.ndarray) -> np.ndarray:
        """q̈ (rad/s²) with the passive ligament and damper torques (ABA), no prescription."""
        return forward_dynamics(self.rigid_body, position, velocity, joint_torque, True)

    def prescribed_acceleration(self, t: float, position: np.ndarray, velocity: np.ndarray,
                                joint_torque: np.ndarray) -> np.ndarray:
        """q̈ at time t with the prescribed joints' (q, q̇) imposed at t (partitioned dynamics)."""
        q, qd = self.prescribed.impose(t, position, velocity)
        return partitioned_acceleration(self.rigid_body, self.prescribed, t, q, qd, joint_torque)

    def step(self, position: np.ndarray, velocity: np.ndarray, joint_torque: np.ndarray,
             dt: float, t: float = 0.0, damping: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
        """Advance (q, q̇) from time ``t`` by ``dt`` s with the joint torque held: RK4 in
        n = ⌈dt/max_substep⌉ equal sub-steps.

        ``damping``: the muscles' B = −∂τ/∂q̇ of the step (N m s/rad, joints × joints): the
        free joints' step is then corrected to the torque at the step's end velocity,
        τ − B (q̇_k+1 − q̇_k) (:func:`.integrators.implicit_damper_correction`, M = M(q_k)).
        """
        n, h = substeps(dt, self.max_substep)
        if self.prescribed is None:
            q, qd = rk4_substeps(self.acceleration, position, velocity, joint_torque, dt,
                                 self.max_substep)
            if damping is not None:
                q, qd = implicit_damper_correction(mass_matrix(self.rigid_body, position),
                                                   damping, dt, q, qd, velocity)
            return q, qd
        if not self.prescribed.free.size:
            return self.prescribed.impose(t + dt, position, velocity)
        q, qd = position, velocity
        for i in range(n):
            q, qd = rk4_step_timed(self.prescribed_acceleration, t + i * h, q, qd,
                                   joint_torque, h)
            q, qd = self.prescribed.impose(t + (i + 1) * h, q, qd)
        if damping is not None:
            f = self.prescribed.free
            q0, qd0 = self.prescribed.impose(t, position, velocity)
            ff = np.ix_(f, f)
            q, qd = np.array(q), np.array(qd)
            q[f], qd[f] = implicit_damper_correction(mass_matrix(self.rigid_body, q0)[ff],
                                                     np.asarray(damping)[ff], dt, q[f], qd[f],
                                                     qd0[f])
        return q, qd

    def initial_state(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The given (q, q̇) with the prescribed joints' entries from their functions at t = 0."""
        if self.prescribed is None:
            return super().initial_state(q, qd)
        return self.prescribed.impose(0.0, q, qd)

    def joint_effort(self, t: float, q: np.ndarray, qd: np.ndarray,
                     torque: np.ndarray) -> np.ndarray:
        """Free joints: the torque that acted over the step into (q, q̇). Prescribed joints:
        τ_ID = M q̈ + C + G − τ_passive at (t, q, q̇), with q̈_p the functions' and q̈_f the free
        accelerations under that same torque (OpenSim ID semantics: muscles excluded, the
        ligaments and dampers counted; :func:`.prescribed.required_torque`)."""
        if self.prescribed is None:
            return torque
        qdd = partitioned_acceleration(self.rigid_body, self.prescribed, t, q, qd, torque)
        effort = np.array(torque, dtype=np.float64)
        idx = self.prescribed.indices
        effort[idx] = required_torque(self.rigid_body, q, qd, qdd)[idx]
        return effort

    def check_run(self, duration: float) -> None:
        """A sigmoid starting at or after the run's end is an error (ParameterError)."""
        if self.prescribed is not None:
            self.prescribed.check_run(duration)


def skeleton_plant(model: OsimModel, ligament_stiffness: float, damping: float,
                   ligaments: bool = True, dampers: bool = True,
                   prescribed: PrescribedMotion | None = None,
                   max_substep: float = 0.001) -> SkeletonPlant:
    """The plant of ``model``: ligaments beyond the .osim coordinate ranges, dampers on every
    coordinate (P ch. 2), the joints of ``prescribed`` following their functions."""
    limits = joint_limits(model)
    n = len(limits)
    lower = np.array([limits[c][0] for c in model.coordinate_names])
    upper = np.array([limits[c][1] for c in model.coordinate_names])
    passive = PassiveJoints(lower, upper, np.full(n, float(ligament_stiffness)),
                            np.full(n, float(damping)), ligaments, dampers)
    return SkeletonPlant(from_osim(model, passive), prescribed, max_substep)
