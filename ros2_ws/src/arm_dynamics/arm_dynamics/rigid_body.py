"""Rigid-body dynamics of a URDF skeleton with Pinocchio (PyPI ``pin``), ROS-free.

P ch. 2 (P 2.15, 2.19): M(q) q̈ + C(q, q̇) + G(q) = τ + τ_passive(q, q̇), with
τ_passive = τ_ligament(q) + τ_damper(q̇):

* ligaments: a linear spring active only beyond a joint limit (P ch. 2 "a spring active only
  beyond a limit"), τ_lig,i = −k_i (q_i − upper_i) above, −k_i (q_i − lower_i) below, 0 inside;
* dampers on every joint, always active (P ch. 2): τ_damp,i = −c_i q̇_i,
  c = 1.745e−4 N·m·s/deg = 0.0099982 N·m·s/rad.

Every array is in *coordinate order* (``RigidBody.coordinate_names``, the OpenSim order when
built by :func:`from_osim`); Pinocchio's own joint order is hidden behind a permutation.
Generalized forces are per coordinate (N·m for the revolute joints here). G(q) is the torque
that holds the pose static (Pinocchio's ``computeGeneralizedGravity``; OpenSim's inverse
dynamics at zero speed and acceleration). Markers are Pinocchio OP_FRAMEs on their bodies.

A model the URDF skeleton cannot hold (read with ``urdf_skeleton=False``: coordinate-driven
translations, spline axes, mobilizer joints, couplers, point constraints) is built by
:func:`arm_dynamics.osim_multibody.general_rigid_body`: its RigidBody has ``general`` set (an
:class:`~arm_dynamics.osim_multibody.OsimMultibody`) and every function here hands over to it,
with the same arguments and array orders (its module docstring: the joints, the coordinate
maps, the constrained forward dynamics). With ``general`` None (every URDF body) nothing
changes.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .osim import OsimModel
from .passive_joints import (DEFAULT_LIGAMENT_STIFFNESS, SEED_DAMPING, PassiveJoints,
                             passive_torques)
from .urdf import osim_to_urdf

@dataclass
class RigidBody:
    """A Pinocchio model and data with the coordinate order and the marker frames.

    ``perm[i]`` is Pinocchio's q index of coordinate i (revolute joints only: nq = nv).
    ``general``: None for a URDF body; for a general OpenSim model its
    :class:`~arm_dynamics.osim_multibody.OsimMultibody` (then ``perm`` is the identity over the
    joints and Pinocchio's variables are not the coordinates: use the functions of this module,
    not ``to_pin``).
    """

    model: pin.Model
    data: pin.Data
    coordinate_names: tuple[str, ...]
    perm: np.ndarray
    markers: tuple[str, ...]
    marker_frames: np.ndarray
    passive: PassiveJoints
    general: Any = None

    @property
    def in_pin_order(self) -> bool:
        """A URDF body whose coordinate order is Pinocchio's (no permutation to apply)."""
        if self.general is not None:
            return False
        ordered = self.__dict__.get("_in_pin_order")
        if ordered is None:
            ordered = self.__dict__["_in_pin_order"] = bool(
                np.array_equal(self.perm, np.arange(len(self.perm))))
        return ordered

    def to_pin(self, x: np.ndarray) -> np.ndarray:
        """Coordinate order → Pinocchio order. A general body (``general`` set): the Pinocchio
        configuration Φ(q) of the joint positions ``x`` (positions only, not velocities), so
        code that places frames with ``framesForwardKinematics(model, data, to_pin(q))`` works."""
        if self.general is not None:
            return self.general.pin_configuration(x)
        out = np.empty(self.model.nv)
        out[self.perm] = x
        return out

    def from_pin(self, x: np.ndarray) -> np.ndarray:
        """Pinocchio order → coordinate order (a URDF body only: a general body's Pinocchio
        variables are not its coordinates, TypeError)."""
        if self.general is not None:
            raise TypeError("a general OpenSim body's Pinocchio variables are functions of its coordinates: "
                            "use the functions of arm_dynamics.rigid_body")
        return np.asarray(x)[self.perm]


def build_rigid_body(urdf: str, coordinate_names: list[str] | tuple[str, ...],
                     gravity: np.ndarray = (0.0, 0.0, -9.81),
                     markers: list[tuple[str, str, np.ndarray]] | tuple = (),
                     passive: PassiveJoints | None = None) -> RigidBody:
    """Load ``urdf`` (text) into Pinocchio; ``coordinate_names`` = the revolute joints in the
    order every array uses; ``markers`` = (name, link, location in the link frame)."""
    model = pin.buildModelFromXML(urdf)
    model.gravity = pin.Motion(np.concatenate([np.asarray(gravity, dtype=float), np.zeros(3)]))
    if model.nq != model.nv:
        raise ValueError("only joints with nq = nv (revolute) are supported")
    perm = []
    for name in coordinate_names:
        if not model.existJointName(name):
            raise KeyError(f"URDF has no joint {name!r}")
        perm.append(model.joints[model.getJointId(name)].idx_q)
    if sorted(perm) != list(range(model.nq)):
        raise ValueError(f"coordinates {list(coordinate_names)} do not cover the URDF's {model.nq} joints")
    frames = []
    for name, link, loc in markers:
        if not model.existBodyName(link):
            raise KeyError(f"marker {name!r}: URDF has no link {link!r}")
        body = model.frames[model.getBodyId(link)]
        placement = body.placement * pin.SE3(np.eye(3), np.asarray(loc, dtype=float))
        frames.append(model.addFrame(pin.Frame(name, body.parentJoint, model.getBodyId(link), placement,
                                               pin.FrameType.OP_FRAME)))
    lower = model.lowerPositionLimit[perm].copy()
    upper = model.upperPositionLimit[perm].copy()
    n = len(perm)
    if passive is None:
        passive = PassiveJoints(lower, upper, np.full(n, DEFAULT_LIGAMENT_STIFFNESS), np.full(n, SEED_DAMPING))
    return RigidBody(model, model.createData(), tuple(coordinate_names), np.array(perm, dtype=int),
                     tuple(m[0] for m in markers), np.array(frames, dtype=int), passive)


def from_osim(osim: OsimModel, passive: PassiveJoints | None = None) -> RigidBody:
    """The rigid body of an OpenSim model: its URDF, gravity, coordinates and markers."""
    return build_rigid_body(osim_to_urdf(osim), osim.coordinate_names, osim.gravity,
                            [(m.name, m.body, m.location) for m in osim.markers], passive)


def mass_matrix(rb: RigidBody, q: np.ndarray) -> np.ndarray:
    """M(q) by CRBA (symmetrized), coordinate order."""
    if rb.general is not None:
        return rb.general.mass_matrix(q)
    m = pin.crba(rb.model, rb.data, rb.to_pin(q))
    m = np.triu(m) + np.triu(m, 1).T
    return m[np.ix_(rb.perm, rb.perm)]


def gravity_torques(rb: RigidBody, q: np.ndarray) -> np.ndarray:
    """G(q): the generalized forces that hold pose q static (RNEA at q̇ = q̈ = 0)."""
    if rb.general is not None:
        return rb.general.gravity_torques(q)
    return rb.from_pin(pin.computeGeneralizedGravity(rb.model, rb.data, rb.to_pin(q)))


def inverse_dynamics(rb: RigidBody, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """τ = M(q) q̈ + C(q, q̇) + G(q) by RNEA (no passive torques)."""
    if rb.general is not None:
        return rb.general.inverse_dynamics(q, v, a)
    return rb.from_pin(pin.rnea(rb.model, rb.data, rb.to_pin(q), rb.to_pin(v), rb.to_pin(a)))


def forward_dynamics(rb: RigidBody, q: np.ndarray, v: np.ndarray, tau: np.ndarray,
                     passive: bool = False) -> np.ndarray:
    """q̈ by ABA for applied τ (plus τ_passive(q, q̇) of ``rb.passive`` when ``passive``)."""
    if rb.general is not None:
        return rb.general.forward_dynamics(q, v, tau, passive)
    t = np.asarray(tau, dtype=float) + (passive_torques(q, v, rb.passive) if passive else 0.0)
    if rb.in_pin_order:      # Pinocchio's order is the coordinates' (aba returns its data.ddq)
        return pin.aba(rb.model, rb.data, np.asarray(q, dtype=float),
                       np.asarray(v, dtype=float), t).copy()
    return rb.from_pin(pin.aba(rb.model, rb.data, rb.to_pin(q), rb.to_pin(v), rb.to_pin(t)))


def energies(rb: RigidBody, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """(kinetic, potential) energy, J; potential = −Σ m g·c (zero at the ground origin)."""
    if rb.general is not None:
        return rb.general.energies(q, v)
    qp, vp = rb.to_pin(q), rb.to_pin(v)
    return (float(pin.computeKineticEnergy(rb.model, rb.data, qp, vp)),
            float(pin.computePotentialEnergy(rb.model, rb.data, qp)))


def _frame_id(rb: RigidBody, frame: str | int) -> int:
    if isinstance(frame, (int, np.integer)):
        return int(frame)
    if not rb.model.existFrame(frame):
        raise KeyError(f"no frame {frame!r}")
    return rb.model.getFrameId(frame)


def frame_placement(rb: RigidBody, q: np.ndarray, frame: str | int) -> np.ndarray:
    """X_G,frame (4×4) of a link, joint or marker frame at q."""
    if rb.general is not None:
        return rb.general.frame_placement(q, frame)
    fid = _frame_id(rb, frame)
    pin.framesForwardKinematics(rb.model, rb.data, rb.to_pin(q))
    return rb.data.oMf[fid].homogeneous.copy()


def frame_jacobian(rb: RigidBody, q: np.ndarray, frame: str | int,
                   reference: str = "local_world_aligned") -> np.ndarray:
    """6×n Jacobian [linear; angular] of a frame (columns in coordinate order).

    ``reference``: "local_world_aligned" (frame origin, world axes), "world" or "local".
    """
    if rb.general is not None:
        return rb.general.frame_jacobian(q, frame, reference)
    ref = {"local_world_aligned": pin.LOCAL_WORLD_ALIGNED, "world": pin.WORLD, "local": pin.LOCAL}[reference]
    fid = _frame_id(rb, frame)
    j = pin.computeFrameJacobian(rb.model, rb.data, rb.to_pin(q), fid, ref)
    return j[:, rb.perm]


def marker_positions(rb: RigidBody, q: np.ndarray) -> np.ndarray:
    """Marker positions in ground, (n_markers, 3), m, in ``rb.markers`` order."""
    if rb.general is not None:
        return rb.general.marker_positions(q)
    pin.framesForwardKinematics(rb.model, rb.data, rb.to_pin(q))
    return np.array([rb.data.oMf[int(f)].translation for f in rb.marker_frames])


def state_derivative(rb: RigidBody, x: np.ndarray, tau: np.ndarray, passive: bool = True) -> np.ndarray:
    """ẋ of x = [q, q̇] under τ held (for an integrator, e.g. ``integrators.rk4_step``)."""
    n = len(rb.coordinate_names)
    q, v = x[:n], x[n:]
    return np.concatenate([v, forward_dynamics(rb, q, v, tau, passive)])
