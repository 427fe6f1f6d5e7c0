"""The two-link closed forms of the horizontal elbow flexion (P 2.3.1, eqs 2.20–2.21), ROS-free.

P 2.20–2.21 give the shoulder and elbow flexion torques of a planar two-link arm moving in the
horizontal plane (no gravity term), upper arm U (shoulder to elbow) and lower arm L (forearm
and hand), with each segment's centre of mass at mid-length and I_yy its inertia about the
centre of mass. Written with the centre-of-mass distances c_U (shoulder axis to U's CoM) and
c_L (elbow axis to L's CoM) — P's form is c = l/2 — they are the exact rigid-body equations
of two links on parallel axes:

  τ_S = θ̈_S (I_U + m_U c_U² + I_L + m_L (l_U² + c_L²) + 2 m_L l_U c_L cos φ)
        + θ̈_E (I_L + m_L c_L² + m_L l_U c_L cos φ) − m_L l_U c_L (θ̇_E² + 2 θ̇_S θ̇_E) sin φ   (P 2.20)
  τ_E = θ̈_S (I_L + m_L c_L² + m_L l_U c_L cos φ) + θ̈_E (I_L + m_L c_L²)
        + m_L l_U c_L θ̇_S² sin φ                                                         (P 2.21)

with φ = θ_E + φ0 the angle from the shoulder→elbow line to the elbow→L-CoM line. With
c = l/2 these are P's printed equations term by term, except that the seed prints the last
term of 2.20 as θ_S θ_E (read θ̇_S θ̇_E: a torque has no angle·angle term) and omits 2.21's
centripetal term m_L l_U c_L θ̇_S² sin φ (zero in its experiment, the shoulder at rest).

:func:`two_link_from_rigid_body` derives the parameters of a 3-D skeleton at a pose from its
Pinocchio model (``rigid_body.RigidBody``): the lower arm L is everything distal to the elbow
joint (forearm, hand and the bodies between, held rigid: the other joints do not move), the
upper arm U everything distal to the shoulder joint but not to the elbow; masses, CoMs and
inertias are the sums of Pinocchio's body inertias placed in ground. Lengths are measured
perpendicular to the elbow axis ê: l_U = |(E − S)⊥| between the two joint axes (through the
joint origins S, E), c_L = |(C_L − E)⊥|, c_U = |(C_U − S)⊥|; I_L = êᵀ I_CL ê and
I_U = êᵀ I_CU ê about the CoMs; φ0 = angle((E − S)⊥, (C_L − E)⊥) about ê, minus q_E. The
closed forms are exact for the skeleton when the two axes are parallel and the plane of motion
horizontal (the axes along gravity); the function checks both.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .rigid_body import RigidBody

AXIS_TOLERANCE = 1e-9
"""rad: the shoulder and elbow axes must be parallel, and along gravity, to this angle."""


@dataclass(frozen=True)
class TwoLinkArm:
    """The planar two-link parameters of P 2.20–2.21 (SI: kg, m, kg m², rad)."""

    upper_mass: float
    upper_com: float
    upper_inertia: float
    upper_length: float
    lower_mass: float
    lower_com: float
    lower_inertia: float
    elbow_offset: float = 0.0


def seed_two_link(upper_mass: float, upper_length: float, upper_inertia: float,
                  lower_mass: float, lower_length: float, lower_inertia: float) -> TwoLinkArm:
    """P's two links: each CoM at mid-length (c = l/2), I_yy about the CoM, φ0 = 0."""
    return TwoLinkArm(upper_mass, upper_length / 2.0, upper_inertia, upper_length,
                      lower_mass, lower_length / 2.0, lower_inertia, 0.0)


def shoulder_elbow_torques(arm: TwoLinkArm, shoulder: tuple, elbow: tuple
                           ) -> tuple[np.ndarray, np.ndarray]:
    """(τ_S, τ_E), N m, of P 2.20–2.21 (module docstring) for shoulder = (θ_S, θ̇_S, θ̈_S) and
    elbow = (θ_E, θ̇_E, θ̈_E) (rad, rad/s, rad/s²; scalars or arrays of one length)."""
    _, vs, acs = (np.asarray(x, dtype=np.float64) for x in shoulder)
    qe, ve, ace = (np.asarray(x, dtype=np.float64) for x in elbow)
    phi = qe + arm.elbow_offset
    ml, mu = arm.lower_mass, arm.upper_mass
    coupling = ml * arm.upper_length * arm.lower_com
    lower = arm.lower_inertia + ml * arm.lower_com ** 2
    upper = arm.upper_inertia + mu * arm.upper_com ** 2 + ml * arm.upper_length ** 2
    cos, sin = np.cos(phi), np.sin(phi)
    tau_s = (acs * (upper + lower + 2.0 * coupling * cos) + ace * (lower + coupling * cos)
             - coupling * (ve ** 2 + 2.0 * vs * ve) * sin)
    tau_e = acs * (lower + coupling * cos) + ace * lower + coupling * vs ** 2 * sin
    return tau_s, tau_e


def _subtree_inertia(rb: RigidBody, joints: list[int]) -> pin.Inertia:
    """Sum of the bodies of ``joints`` (Pinocchio joint ids) in ground, after forwardKinematics."""
    total = pin.Inertia.Zero()
    for j in joints:
        total += rb.data.oMi[j].act(rb.model.inertias[j])
    return total


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.atan2(float(np.linalg.norm(np.cross(a, b))), float(np.dot(a, b)))


def two_link_from_rigid_body(rb: RigidBody, q: np.ndarray, shoulder: str = "shoulder_flexion",
                             elbow: str = "elbow_flexion") -> TwoLinkArm:
    """The :class:`TwoLinkArm` of a skeleton at pose ``q`` (coordinate order) for its
    ``shoulder`` and ``elbow`` joints (module docstring). Raises ValueError naming the joints
    when the axes are not parallel or the motion would not be horizontal."""
    for name in (shoulder, elbow):
        if name not in rb.coordinate_names:
            raise ValueError(f"no joint {name!r}; the skeleton's joints are "
                             f"{list(rb.coordinate_names)}")
    model, data = rb.model, rb.data
    pin.forwardKinematics(model, data, rb.to_pin(q))
    js, je = model.getJointId(shoulder), model.getJointId(elbow)
    pin.computeJointJacobians(model, data, rb.to_pin(q))
    s_axis, e_axis = _joint_axis(rb, js), _joint_axis(rb, je)
    tilt = _angle(s_axis, e_axis)
    if tilt > AXIS_TOLERANCE:
        raise ValueError(f"joints {shoulder!r} and {elbow!r}: axes {math.degrees(tilt):.3g}° "
                         "apart at this pose; the two-link closed forms need parallel axes")
    g = np.asarray(model.gravity.linear, dtype=np.float64)
    if np.linalg.norm(g) > 0.0:
        off = min(_angle(e_axis, g), _angle(e_axis, -g))
        if off > AXIS_TOLERANCE:
            raise ValueError(f"joint {elbow!r}: axis {math.degrees(off):.3g}° off gravity at "
                             "this pose; the closed forms are for a horizontal flexion")
    lower_ids = list(model.subtrees[je])
    upper_ids = [j for j in model.subtrees[js] if j not in set(lower_ids)]
    lower, upper = _subtree_inertia(rb, lower_ids), _subtree_inertia(rb, upper_ids)
    s_pos, e_pos = data.oMi[js].translation, data.oMi[je].translation

    def perp(v):
        v = np.asarray(v, dtype=np.float64)
        return v - np.dot(v, e_axis) * e_axis

    u, w = perp(e_pos - s_pos), perp(lower.lever - e_pos)
    phi = math.atan2(float(np.dot(e_axis, np.cross(u, w))), float(np.dot(u, w)))
    qe = float(np.asarray(q, dtype=np.float64)[rb.coordinate_names.index(elbow)])
    return TwoLinkArm(upper_mass=float(upper.mass),
                      upper_com=float(np.linalg.norm(perp(upper.lever - s_pos))),
                      upper_inertia=float(e_axis @ upper.inertia @ e_axis),
                      upper_length=float(np.linalg.norm(u)),
                      lower_mass=float(lower.mass), lower_com=float(np.linalg.norm(w)),
                      lower_inertia=float(e_axis @ lower.inertia @ e_axis),
                      elbow_offset=phi - qe)


def _joint_axis(rb: RigidBody, joint_id: int) -> np.ndarray:
    """A revolute joint's unit axis in ground: the angular part of its column of the world
    Jacobian (after ``computeJointJacobians``)."""
    column = rb.model.joints[joint_id].idx_v
    jac = pin.getJointJacobian(rb.model, rb.data, joint_id, pin.WORLD)
    axis = np.asarray(jac[3:, column], dtype=np.float64)
    return axis / np.linalg.norm(axis)
