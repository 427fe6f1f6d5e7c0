"""An OpenSim model's passive forces as generalized forces on a plant's joints (ROS-free).

:class:`ModelForces` holds the SpringGeneralizedForces, Ligaments, PathSprings,
BushingForces and PointToPointSprings an :class:`~arm_dynamics.osim.OsimModel` has (and its
CoordinateLimitForces on Ball-type Euler angles, below) (:func:`arm_dynamics.osim.read_passive_forces`)
and gives τ(q, q̇) (joint order) for :attr:`.passive_joints.PassiveJoints.model_forces`; the
force laws are :mod:`arm_dynamics.osim_forces`' (checked against OpenSim 4.6 in
``test_osim_passive_forces.py``). All generalized forces are conjugate to q̇.

* The joints are the plant's coordinates (all of the model's on the URDF path; the general
  path's minus the locked ones, which stay at their ``default_value`` and take no force).
* Path forces (Ligament, PathSpring): the paths are the project's muscle-path geometry,
  ``muscle_model.osim_paths.ModelPaths`` over the model with the forces' paths as its
  "muscles" (:meth:`~arm_dynamics.osim.Ligament.as_path`); l from ``lengths``, the moment arms
  per coordinate rate from ``force_moment_arms`` (OpenSim's ``addInEquivalentForces``), l̇ =
  −r·q̇. ``muscle_model`` depends on this package, so it is imported only when a model has a
  path force or a SpringGeneralizedForce (it is installed with it in the workspace).
* SpringGeneralizedForce or CoordinateLimitForce on one of the three Euler angles of a Ball,
  Ellipsoid, Free or Scapulothoracic joint (:func:`speed_coordinates`): OpenSim applies it to
  the generalized speed u_i of that coordinate (``applyGeneralizedForce``) and damps with u_i
  (``getSpeedValue``), u = W(q) q̇ the angular velocity
  (``muscle_model.osim_paths.speed_matrix``, q̇ = W⁻¹ u): f = f(q_i, u_i) (e.g.
  −k (q_i − q₀) − c u_i), τ = Wᵀ e_i f in the q̇ basis. The CoordinateLimitForces on the other
  coordinates are the plant's :attr:`.passive_joints.PassiveJoints.limit_forces` (on q̇ = u).
* Bushings and PointToPointSprings: the bodies' placements and Jacobians of the plant's own
  :class:`~arm_dynamics.rigid_body.RigidBody` (Pinocchio; ``frame_placement``,
  ``frame_jacobian`` in ground axes), ground fixed.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .osim import OsimError, OsimModel
from .osim_forces import (bushing_generalized_force, coordinate_limit_force, ligament_tension,
                          path_generalized_forces,
                          path_spring_tension, point_to_point_spring_generalized_force,
                          spring_generalized_force)


def speed_coordinates(model: OsimModel) -> set[str]:
    """The coordinates whose generalized speed in OpenSim is an angular velocity component, not
    q̇: the three Euler angles of the joints of ``muscle_model.osim_paths.ANGULAR_VELOCITY_JOINTS``
    (imported only for a model with such a joint: muscle_model depends on this package)."""
    types = ("EllipsoidJoint", "ScapulothoracicJoint", "BallJoint", "FreeJoint")
    if not any(j.type in types for j in model.joints):
        return set()
    from muscle_model.osim_paths import ANGULAR_VELOCITY_JOINTS

    return {c.name for j in model.joints if j.type in ANGULAR_VELOCITY_JOINTS for c in j.coordinates[:3]}


class ModelForces:
    """τ(q, q̇) of ``model``'s passive forces on ``joints`` (module docstring).

    ``rigid_body``: the plant's RigidBody over ``joints`` (needed for BushingForces only).
    Raises OsimError for two path forces of one name or a force on a body the plant lacks.
    """

    def __init__(self, model: OsimModel, joints: tuple[str, ...], rigid_body=None) -> None:
        self.model = model
        self.joints = tuple(joints)
        names = model.coordinate_names
        self._index = np.array([names.index(j) for j in self.joints], dtype=int)
        self._q_default = np.array([c.default_value for c in model.coordinates], dtype=float)
        self._springs = tuple((self.joints.index(f.coordinate), f) for f in model.spring_generalized_forces
                              if f.coordinate in self.joints)
        # springs and limit forces on an Euler angle of a Ball-type mobilizer act on OpenSim's
        # speed u there
        angular = speed_coordinates(model) if (self._springs or model.coordinate_limit_forces) else set()
        self._speed_springs = tuple((names.index(f.coordinate), f) for _, f in self._springs
                                    if f.coordinate in angular)
        self._springs = tuple((i, f) for i, f in self._springs if f.coordinate not in angular)
        self._speed_limits = tuple((names.index(f.coordinate), f) for f in model.coordinate_limit_forces
                                   if f.coordinate in angular and f.coordinate in self.joints)
        self._path_forces = model.ligaments + model.path_springs
        self._paths = None
        if self._path_forces:
            from muscle_model.osim_paths import ModelPaths      # muscle_model depends on arm_dynamics

            seen: set[str] = set()
            for f in self._path_forces:
                if f.name in seen:
                    raise OsimError(f"{model.source}: ForceSet/{type(f).__name__} {f.name!r}: a second path "
                                    "force of this name; unique names are supported")
                seen.add(f.name)
            self._paths = ModelPaths(replace(model, muscles=tuple(f.as_path() for f in self._path_forces)))
        self._bushings = model.bushing_forces
        self._point_springs = model.point_to_point_springs
        if (self._bushings or self._point_springs) and rigid_body is None:
            raise ValueError(f"{model.source}: BushingForces and PointToPointSprings need the plant's rigid body")
        self.rigid_body = rigid_body

    def __bool__(self) -> bool:
        return bool(self._springs or self._speed_springs or self._speed_limits or self._path_forces
                    or self._bushings or self._point_springs)

    def full_state(self, q: np.ndarray, qdot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) over every coordinate of the model: the joints', the others (locked) at
        their default values and at rest."""
        q_all = self._q_default.copy()
        v_all = np.zeros_like(q_all)
        q_all[self._index] = q
        v_all[self._index] = qdot
        return q_all, v_all

    def __call__(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """τ (joint order, N m or N) at joints q (rad or m) and q̇; batched over leading axes."""
        q = np.asarray(q, dtype=float)
        qdot = np.asarray(qdot, dtype=float)
        if q.ndim > 1:
            return np.stack([self(a, b) for a, b in zip(q.reshape(-1, q.shape[-1]),
                                                         qdot.reshape(-1, q.shape[-1]))]).reshape(q.shape)
        tau = np.zeros(len(self.joints))
        for i, f in self._springs:
            tau[i] += spring_generalized_force(f, q[i], qdot[i])
        if self._speed_springs or self._speed_limits:
            from muscle_model.osim_paths import speed_matrix

            q_all, v_all = self.full_state(q, qdot)
            w = np.linalg.inv(speed_matrix(self.model, q_all[None])[0])     # u = W q̇
            u = w @ v_all
            for i, f in self._speed_springs:
                tau += (w[i] * spring_generalized_force(f, q_all[i], u[i]))[self._index]
            for i, f in self._speed_limits:             # Euler angles: rotational
                tau += (w[i] * coordinate_limit_force(f, q_all[i], u[i], rotational=True))[self._index]
        if self._paths is not None:
            q_all, v_all = self.full_state(q, qdot)
            lengths = self._paths.lengths(q_all[None])[0]
            arms = self._paths.force_moment_arms(q_all[None])[0]          # (n_forces, n_coords)
            speeds = -arms @ v_all
            for k, f in enumerate(self._path_forces):
                t = (ligament_tension(f, lengths[k]) if k < len(self.model.ligaments)
                     else path_spring_tension(f, lengths[k], speeds[k]))
                tau += path_generalized_forces(t, arms[k])[self._index]
        if self._bushings or self._point_springs:
            frames: dict = {}
            for f in self._bushings:
                (x1, j1), (x2, j2) = self._frame(frames, q, f.body_1), self._frame(frames, q, f.body_2)
                tau += bushing_generalized_force(f, x1, x2, j1, j2, qdot)[0]
            for f in self._point_springs:
                (x1, j1), (x2, j2) = self._frame(frames, q, f.body1), self._frame(frames, q, f.body2)
                tau += point_to_point_spring_generalized_force(f, x1, x2, j1, j2)[0]
        return tau

    def _frame(self, cache: dict, q: np.ndarray, body: str) -> tuple[np.ndarray, np.ndarray]:
        """(X_G,body, its 6×n Jacobian [linear; angular] in ground axes) at joints q (ground:
        identity and zeros), cached in ``cache``."""
        if body not in cache:
            from .rigid_body import frame_jacobian, frame_placement

            cache[body] = ((np.eye(4), np.zeros((6, len(q)))) if body == self.model.ground else
                           (frame_placement(self.rigid_body, q, body),
                            frame_jacobian(self.rigid_body, q, body, "local_world_aligned")))
        return cache[body]
