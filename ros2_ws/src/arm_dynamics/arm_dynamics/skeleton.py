"""An OpenSim model's skeleton as a plant: Pinocchio dynamics with the seed's passive joints
(and the model's own CoordinateLimitForces and passive forces, :mod:`.model_forces`).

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

A model the URDF skeleton cannot hold (:func:`.osim.require_urdf_skeleton` refuses it read
with ``urdf_skeleton=False``), one with an enforced PointConstraint or WeldConstraint or a
locked coordinate (in
the .osim or in the plant parameter ``locked_coordinates``), or one with a Ligament, PathSpring,
BushingForce or PointToPointSpring (the general reader's) is built directly in Pinocchio
(:mod:`.osim_multibody`): the joints are then the model's coordinates minus the locked ones
(model order, the dependent coordinates of couplers included and computed from the others);
with couplers, point or weld constraints the plant (:class:`ConstrainedSkeletonPlant`) integrates
the independent coordinates only. The shipped URDF-able bodies keep the URDF path unchanged.

Model files: a relative ``model_file`` is looked up in the directories of
``$NMLOOP_MODEL_PATH`` and then in the repository's ``models/`` folder (the third-party models
with their licences); an absolute path is used as is.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from neuromuscular_common import search_path

from .integrators import implicit_damper_correction, rk4_step, rk4_substeps, rk4_step_timed, substeps
from .joint_plant import JointPlant
from .osim import OsimError, OsimModel, UnsupportedForce, load_osim, require_urdf_skeleton
from .passive_joints import passive_torques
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


class ConstrainedSkeletonPlant(SkeletonPlant):
    """The skeleton of a general OpenSim model with enforced couplers, point or weld
    constraints (:mod:`.osim_multibody`): RK4 with the torque held on the independent
    coordinates s (M_s s̈ = Cᵀ(τ + τ_passive) − h_s, the point and weld constraints through
    their multipliers with Baumgarte stabilisation, time constant
    :data:`.osim_multibody.BAUMGARTE_TIME`), and at every sub-step's end the (s, ṡ) projected
    onto the point and weld constraints
    (:meth:`.osim_multibody.OsimMultibody.project_independent`); the dependent joints follow
    the couplers. Joint vectors are over all the joints (dependent ones included; their
    torques act through the coupling, Cᵀτ). No prescribed joints."""

    def __init__(self, rigid_body: RigidBody, max_substep: float = 0.001) -> None:
        super().__init__(rigid_body, None, max_substep)
        self.multibody = rigid_body.general

    def _independent_acceleration(self, s: np.ndarray, sd: np.ndarray, joint_torque: np.ndarray) -> np.ndarray:
        from .osim_multibody import BAUMGARTE_TIME
        mb = self.multibody
        q, qd = mb.joints_from_independent(s, sd)
        tau_all = np.zeros(len(mb.all_names))
        tau_all[mb.joint_index] = joint_torque + passive_torques(q, qd, self.rigid_body.passive)
        return mb.independent_acceleration(s, sd, tau_all, BAUMGARTE_TIME)

    def acceleration(self, position: np.ndarray, velocity: np.ndarray,
                     joint_torque: np.ndarray) -> np.ndarray:
        """q̈ over the joints (rad/s² or m/s²) with the passive torques, constrained (c̈ = 0)."""
        return forward_dynamics(self.rigid_body, position, velocity, joint_torque, True)

    def step(self, position: np.ndarray, velocity: np.ndarray, joint_torque: np.ndarray,
             dt: float, t: float = 0.0, damping: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
        """Advance the joints' (q, q̇) by ``dt`` s, torque held (class docstring); ``damping``
        (joints × joints) corrects the independent step implicitly with M_s = Jᵀ M J and
        Cᵀ B C, then the state is projected again."""
        mb = self.multibody
        n, h = substeps(dt, self.max_substep)
        torque = np.asarray(joint_torque, dtype=np.float64)
        s0, sd0 = mb.independent(position), mb.independent(velocity)
        s, sd = s0, sd0                 # projected already: by initial_state and every step's end
        for _ in range(n):
            s, sd = rk4_step(self._independent_acceleration, s, sd, torque, h)
            s, sd = mb.project_independent(s, sd)
        if damping is not None:
            _, _, _, c = mb.coupled(s0, sd0)
            cj = c[mb.joint_index]
            ms = cj.T @ mass_matrix(self.rigid_body, mb.joints_from_independent(s0, sd0)[0]) @ cj
            s, sd = implicit_damper_correction(ms, cj.T @ np.asarray(damping) @ cj, dt, s, sd, sd0)
            s, sd = mb.project_independent(s, sd)
        return mb.joints_from_independent(s, sd)

    def initial_state(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The given pose assembled as OpenSim's ``initSystem`` does before a simulation
        (:meth:`.osim_multibody.OsimMultibody.assemble`: the point and weld constraints closed with the
        least change of the independent coordinates, the dependent joints from the couplers),
        and q̇ projected onto the constraints (:meth:`.osim_multibody.OsimMultibody.project`)."""
        q = self.multibody.assemble(np.asarray(q, float))
        q, qd = self.multibody.project(q, np.asarray(qd, float))
        return q, qd


def _urdf_able(model: OsimModel) -> bool:
    """``model`` (read with ``urdf_skeleton=False``) fits the URDF path: the URDF skeleton holds
    it, no enforced PointConstraint or WeldConstraint, no locked coordinate, no Ligament,
    PathSpring, BushingForce or PointToPointSpring (read by the general reader only)."""
    try:
        require_urdf_skeleton(model)
    except OsimError:
        return False
    return (not any(p.enforced for p in model.point_constraints + model.weld_constraints)
            and not any(c.locked for c in model.coordinates) and not model.has_body_forces)


def plant_model(path: Path | str, locked: tuple[str, ...] | list[str] = (),
                markers: tuple = ()) -> tuple[OsimModel, bool]:
    """(model, general) of an .osim file for the plant: read with the default (URDF) reader and
    ``general`` False when it fits the URDF path (:func:`_urdf_able`, no ``locked`` list),
    else read with ``urdf_skeleton=False`` and ``general`` True; with ``markers`` (a body's
    :class:`~neuromuscular_common.body.BodyMarker` list) added to its MarkerSet
    (:func:`.osim_markers.add_markers`). Raises OsimError; a force neither reader models
    (:class:`.osim.UnsupportedForce`) is one, not read past by the URDF reader: the plant would
    silently lack it."""
    if markers:
        from .osim import parse_osim
        from .osim_markers import osim_text_with_markers

        text = osim_text_with_markers(path, markers)

        def read(urdf_skeleton: bool = True) -> OsimModel:
            return parse_osim(text, str(path), urdf_skeleton)
    else:
        def read(urdf_skeleton: bool = True) -> OsimModel:
            return load_osim(path, urdf_skeleton)
    try:
        general = read(urdf_skeleton=False)
    except UnsupportedForce:
        raise
    except OsimError:
        return read(), False          # what the URDF reader holds (and always did)
    if not locked and _urdf_able(general):
        return read(), False
    return general, True


def joint_names_of(model: OsimModel, general: bool, locked: tuple[str, ...] | list[str] = ()) -> tuple[str, ...]:
    """The plant's joints: the model's coordinates (URDF path), or those minus the locked ones
    (the .osim's and ``locked``; model order)."""
    if not general:
        return model.coordinate_names
    lock = set(locked) | {c.name for c in model.coordinates if c.locked}
    return tuple(n for n in model.coordinate_names if n not in lock)


def skeleton_plant(model: OsimModel, ligament_stiffness: float, damping: float,
                   ligaments: bool = True, dampers: bool = True,
                   prescribed: PrescribedMotion | None = None,
                   max_substep: float = 0.001, general: bool = False,
                   locked: tuple[str, ...] | list[str] = ()) -> SkeletonPlant:
    """The plant of ``model``: ligaments beyond the .osim coordinate ranges, dampers on every
    coordinate (P ch. 2), the joints of ``prescribed`` following their functions.

    ``general`` (``model`` read with ``urdf_skeleton=False``): built by
    :func:`.osim_multibody.general_rigid_body` with ``locked`` held, over its joints; a
    :class:`ConstrainedSkeletonPlant` when it has couplers, point or weld constraints (then
    ``prescribed`` must be None: ValueError)."""
    if general:
        from .osim_multibody import general_rigid_body
        rb = general_rigid_body(model, None, locked)
        limits = joint_limits(model)
        lower = np.array([limits[c][0] for c in rb.coordinate_names])
        upper = np.array([limits[c][1] for c in rb.coordinate_names])
        n = len(lower)
        passive = PassiveJoints(lower, upper, np.full(n, float(ligament_stiffness)),
                                np.full(n, float(damping)), ligaments, dampers,
                                limit_forces(model, rb.coordinate_names),
                                model_forces(model, rb.coordinate_names, rb))
        rb.passive = passive
        rb.general.passive = passive
        if rb.general.constrained:
            if prescribed is not None:
                raise ValueError(f"{model.source}: prescribed joints are not supported on a model with couplers "
                                 "or point constraints")
            return ConstrainedSkeletonPlant(rb, max_substep)
        return SkeletonPlant(rb, prescribed, max_substep)
    limits = joint_limits(model)
    n = len(limits)
    lower = np.array([limits[c][0] for c in model.coordinate_names])
    upper = np.array([limits[c][1] for c in model.coordinate_names])
    passive = PassiveJoints(lower, upper, np.full(n, float(ligament_stiffness)),
                            np.full(n, float(damping)), ligaments, dampers,
                            limit_forces(model, model.coordinate_names),
                            model_forces(model, model.coordinate_names))
    return SkeletonPlant(from_osim(model, passive), prescribed, max_substep)


def limit_forces(model: OsimModel, joints: tuple[str, ...]) -> tuple:
    """The model's CoordinateLimitForces on the plant's joints, as
    :attr:`.passive_joints.PassiveJoints.limit_forces` (one on a locked coordinate acts on
    nothing that moves and is left out; one on a Ball-type joint's Euler angle acts on
    OpenSim's speed there and is :func:`model_forces`')."""
    if not model.coordinate_limit_forces:
        return ()
    from .model_forces import speed_coordinates

    motion = {c.name: c.motion_type for c in model.coordinates}
    angular = speed_coordinates(model)
    return tuple((joints.index(f.coordinate), f, motion[f.coordinate] != "translational")
                 for f in model.coordinate_limit_forces if f.coordinate in joints and f.coordinate not in angular)


def model_forces(model: OsimModel, joints: tuple[str, ...], rigid_body: RigidBody | None = None):
    """The model's SpringGeneralizedForces, Ligaments, PathSprings, BushingForces and
    PointToPointSprings (and CoordinateLimitForces on a Ball-type joint's Euler angle) on the
    plant's joints, as :attr:`.passive_joints.PassiveJoints.model_forces`
    (:class:`.model_forces.ModelForces`), or None when it has none (the plant's arithmetic is
    then what it was without them)."""
    if not (model.spring_generalized_forces or model.has_body_forces or model.coordinate_limit_forces):
        return None
    from .model_forces import ModelForces

    forces = ModelForces(model, joints, rigid_body)
    return forces if forces else None
