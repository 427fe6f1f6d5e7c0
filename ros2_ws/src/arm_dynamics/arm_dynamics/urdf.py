"""The skeleton of an :class:`~arm_dynamics.osim.OsimModel` as a URDF (the ROS convention).

Mapping (ARCHITECTURE "Musculoskeletal models from OpenSim"; the OpenSim kinematics are those
of :mod:`arm_dynamics.osim`, X_GB = X_GP · X_PF · X_FM(q) · X_BM⁻¹):

* every OpenSim body is a link named like the body; its ``<inertial>`` has the CoM as origin
  (rpy 0) and the inertia about the CoM in body axes; massless bodies get no ``<inertial>``;
* a WeldJoint is a fixed joint (name = the joint's) with origin X_PF · X_BM⁻¹ (Pinocchio
  merges fixed links into their parent body, keeping a frame for each);
* a CustomJoint / PinJoint with k rotational coordinates becomes a chain of k revolute joints,
  named like the coordinates, in SpatialTransform order (rotation1, 2, 3; the rotations are
  body-fixed, so each axis is in the frame the previous rotations left, which is what a URDF
  chain does), through zero-mass links ``<joint>__<coordinate>``. The constant parts (X_PF, the
  constant translation p in F, constant rotations, a LinearFunction offset, X_BM⁻¹) become the
  joint origins; a trailing constant transform is a fixed joint ``<joint>__child``. A slope of −1
  flips the axis. The revolute angle equals the OpenSim coordinate (offset 0), so generalized
  forces are the same numbers;
* limits: lower/upper = the coordinate's range (rad); ``effort`` / ``velocity`` are required by
  URDF but not in an .osim: the arguments below (not used by the dynamics here).

A model read with ``urdf_skeleton=False`` whose axes hold other functions (splines,
coordinate-driven translations, …) is refused here with the reader's default messages.

Floats are written with ``repr`` (17 significant digits), so the URDF is exact to round-off.
"""
from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

import numpy as np

from .osim import (OsimJoint, OsimModel, homogeneous, joint_frame_transforms, require_urdf_skeleton,
                   rotation_about)


def rpy_from_matrix(r: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation matrix."""
    sp = -float(r[2, 0])
    pitch = math.asin(max(-1.0, min(1.0, sp)))
    if abs(sp) < 1.0 - 1e-12:
        roll = math.atan2(r[2, 1], r[2, 2])
        yaw = math.atan2(r[1, 0], r[0, 0])
    else:                                   # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = math.atan2(-r[0, 1], r[1, 1])
    return np.array([roll, pitch, yaw])


def _f(x: float) -> str:
    return repr(float(x))


def _v(x) -> str:
    return " ".join(_f(e) for e in x)


def _origin(t: np.ndarray) -> str:
    return f'<origin xyz="{_v(t[:3, 3])}" rpy="{_v(rpy_from_matrix(t[:3, :3]))}"/>'


def _joint_ops(joint: OsimJoint) -> list[tuple]:
    """The joint's X_FM as a chain: ("fixed", T) and ("revolute", axis, coordinate) in order."""
    p = np.zeros(3)
    for ax in joint.transform:
        if ax.kind == "translation":
            p = p + ax.offset * ax.axis / np.linalg.norm(ax.axis)
    ops: list[tuple] = [("fixed", homogeneous(np.eye(3), p))]
    for ax in joint.transform:
        if ax.kind != "rotation":
            continue
        unit = ax.axis / np.linalg.norm(ax.axis)
        if ax.offset != 0.0:
            ops.append(("fixed", homogeneous(rotation_about(unit, ax.offset), np.zeros(3))))
        if ax.coordinate is not None:
            ops.append(("revolute", unit * math.copysign(1.0, ax.slope), ax.coordinate))
    return ops


def osim_to_urdf(model: OsimModel, robot_name: str | None = None, effort_limit: float = 1000.0,
                 velocity_limit: float = 1000.0) -> str:
    """The URDF text of ``model``'s skeleton (mapping in the module docstring).

    Raises :class:`~arm_dynamics.osim.OsimError` for a joint the mapping cannot hold (a
    model read with ``urdf_skeleton=False``: :func:`~arm_dynamics.osim.require_urdf_skeleton`).
    """
    require_urdf_skeleton(model)
    coords = {c.name: c for c in model.coordinates}
    links: list[str] = []
    joints: list[str] = []
    for b in model.bodies:
        if b.mass == 0.0 and not np.any(b.inertia):
            links.append(f"  <link name={quoteattr(b.name)}/>")
            continue
        i = b.inertia
        links.append(
            f"  <link name={quoteattr(b.name)}>\n    <inertial>\n"
            f'      <origin xyz="{_v(b.mass_center)}" rpy="0.0 0.0 0.0"/>\n'
            f'      <mass value="{_f(b.mass)}"/>\n'
            f'      <inertia ixx="{_f(i[0, 0])}" ixy="{_f(i[0, 1])}" ixz="{_f(i[0, 2])}" '
            f'iyy="{_f(i[1, 1])}" iyz="{_f(i[1, 2])}" izz="{_f(i[2, 2])}"/>\n'
            f"    </inertial>\n  </link>")
    for j in model.joints:
        x_pf, x_bm = joint_frame_transforms(j)
        x_mb = np.linalg.inv(x_bm)
        x_mb[3] = (0.0, 0.0, 0.0, 1.0)
        pending = x_pf
        parent = j.parent_body
        ops = _joint_ops(j)
        revolutes = [o for o in ops if o[0] == "revolute"]
        for k, op in enumerate(ops):
            if op[0] == "fixed":
                pending = pending @ op[1]
                continue
            _, axis, cname = op
            last = op is revolutes[-1]
            tail = x_mb.copy()
            for o in reversed([o for o in ops[k + 1:] if o[0] == "fixed"]):
                tail = o[1] @ tail
            child = j.child_body if (last and np.array_equal(tail, np.eye(4))) else f"{j.name}__{cname}"
            if child != j.child_body:
                links.append(f"  <link name={quoteattr(child)}/>")
            lo, hi = coords[cname].range
            joints.append(
                f"  <joint name={quoteattr(cname)} type=\"revolute\">\n"
                f"    <parent link={quoteattr(parent)}/>\n    <child link={quoteattr(child)}/>\n"
                f"    {_origin(pending)}\n    <axis xyz=\"{_v(axis)}\"/>\n"
                f"    <limit lower=\"{_f(lo)}\" upper=\"{_f(hi)}\" effort=\"{_f(effort_limit)}\" "
                f"velocity=\"{_f(velocity_limit)}\"/>\n  </joint>")
            parent = child
            pending = np.eye(4)
        if parent != j.child_body:
            name = j.name if not revolutes else f"{j.name}__child"
            joints.append(
                f"  <joint name={quoteattr(name)} type=\"fixed\">\n"
                f"    <parent link={quoteattr(parent)}/>\n    <child link={quoteattr(j.child_body)}/>\n"
                f"    {_origin(pending @ x_mb)}\n  </joint>")
    name = robot_name or model.name.replace(" ", "_") or "osim_model"
    return (f'<?xml version="1.0"?>\n<!-- generated by arm_dynamics.urdf from {model.source} -->\n'
            f"<robot name={quoteattr(name)}>\n" + "\n".join(links + joints) + "\n</robot>\n")
