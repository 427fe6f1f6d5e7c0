"""Rigid-body dynamics of any OpenSim model the general reader holds, with Pinocchio built
directly (no URDF), ROS-free.

For a model read with ``urdf_skeleton=False`` (:func:`arm_dynamics.osim.load_osim`) whose
kinematics the URDF skeleton cannot hold — coordinate-driven translations, any OpenSim
function on an axis, the mobilizer joints (Slider … Ellipsoid, ScapulothoracicJoint),
CoordinateCouplerConstraints, PointConstraints, WeldConstraints — the same public functions as
:mod:`arm_dynamics.rigid_body` (``mass_matrix``, ``gravity_torques``, ``inverse_dynamics``,
``forward_dynamics``, ``frame_placement``, ``frame_jacobian``, ``marker_positions``,
``energies``) work on the :class:`~arm_dynamics.rigid_body.RigidBody` that
:func:`general_rigid_body` builds (its ``general`` field holds the :class:`OsimMultibody`
here, and each of those functions hands over to it).

The Pinocchio model
-------------------
Every OpenSim joint is a chain of 1-DoF Pinocchio joints through massless frames, the body's
inertia on the last (:func:`joint_chain`), so that the chain's X_FM is OpenSim's
(:func:`arm_dynamics.osim.mobilizer_transform`; Simbody ``MobilizedBody::FunctionBased`` for a
CustomJoint: X_FM = [R1(f1) R2(f2) R3(f3), Σ f_k a_k], hence the three translations first,
prismatic along their axes, then the three rotations, revolute, body-fixed). A Pinocchio
variable is p = φ(q), the axis's function of its coordinate; an axis without a coordinate is
a constant part of a joint placement. Ellipsoid (Simbody ``MobilizedBody::Ellipsoid``):
three prismatic joints along F's x, y, z with p = r ⊙ R(q)ẑ = r ⊙ (sin q1, −sin q0 cos q1,
cos q0 cos q1), then revolutes about x, y, z (p = q). ScapulothoracicJoint (OpenSim 4.6
``ScapulothoracicJoint::extendAddToSystem``, X_FM = Z·E(q0..q2; r_y, r_x, r_z)·Z⁻¹·W(q3), Z
= Rz(π/2)): prismatic x, y, z with p = (r_x sin q0 cos q1, r_y sin q1, r_z cos q0 cos q1),
revolutes about y, −x, z (p = q0, q1, q2), then the winging revolute about
(−sin δ, cos δ, 0) through (o_x, o_y, 0) (p = q3).

So p = Φ(q), ṗ = G(q) q̇ (G = ∂Φ/∂q) and p̈ = G q̈ + Ġq̇, the last from the functions'
second derivatives (``OsimFunction.derivative(x, 2)``; the ellipsoid's analytically).

Coordinates
-----------
Three sets, all in the model's coordinate order (:attr:`OsimModel.coordinate_names`):

* every coordinate (``all_names``): what Φ takes;
* the **joints** (``joint_names`` = the RigidBody's ``coordinate_names``): the coordinates
  minus the locked ones — the .osim ``locked`` ones plus those the caller lists (e.g. the TSM's
  six ``ground_thorax_*``); a locked coordinate is a constant at its ``default_value`` (an
  OpenSim locked coordinate stays at its value) and is in no array;
* the **independent** coordinates (``independent_names``, the integrated state): the joints
  minus the dependent coordinates of the enforced CoordinateCouplerConstraints. The
  dependent ones follow the couplers (q_d = scale·f(q_i), :func:`arm_dynamics.osim.coupled_values`
  semantics, chains in dependency order), their velocities through the coupling Jacobian C =
  ∂q/∂q_independent (:func:`arm_dynamics.osim.coupling_jacobian`), their accelerations
  C q̈_i + Ċq̇_i.

Velocities are q̇ (the time derivative of the coordinates, the natural JointState velocity),
**not** Simbody's generalized speeds u: for a Ball / Ellipsoid / Free mobilizer (and so the
ScapulothoracicJoint) Simbody's u are angular-velocity components with q̇ = N(q) u; here
every generalized force τ is conjugate to q̇ (power τ·q̇), i.e. τ_q = N⁻ᵀ τ_u of OpenSim's
(``tools/opensim/multibody_reference.py`` converts OpenSim's numbers with Simbody's N).

Arrays of the RigidBody functions are in joint order. ``mass_matrix``, ``gravity_torques``
and ``inverse_dynamics`` are the open-chain (unconstrained) ones, the joints taken as they are
given (a dependent coordinate as if free: M_joints = Gᵀ M_pin G); ``forward_dynamics`` is the
constrained one: a generalized force on every joint acts through Cᵀ on the independent
coordinates, M_s = Jᵀ M_pin J (J = G C), and the enforced loop constraints hold through their
Lagrange multipliers (KKT, the constraint Jacobian from Pinocchio's frame Jacobians), with the
dependent joints' accelerations filled from the couplers. The loop constraints' rows, points
first (:meth:`OsimMultibody.constraint_gap`):

* a PointConstraint (OpenSim 4.6 ``PointConstraint``; Simbody ``Constraint::Ball``): 3 rows,
  p₂ − p₁ = 0 in ground, the Jacobian the points' linear frame Jacobians;
* a WeldConstraint (OpenSim 4.6 ``WeldConstraint``; Simbody ``Constraint::Weld``: frame F2
  coincides with F1): 6 rows, the frames' origins p₂ − p₁ = 0 (as a point) and their
  orientations θ = log(R₂R₁ᵀ) = 0 (the rotation vector in ground), the Jacobian's angular rows
  ω₂ − ω₁ (the angular frame Jacobians, LOCAL_WORLD_ALIGNED), their bias α₂ − α₁ (the frames'
  angular accelerations at s̈ = 0). The exact rows are ∂θ/∂s = J_log(θ)(J_ω₂ − R J_ω₁) with
  R = R₂R₁ᵀ (both factors I at θ = 0), so on the constraint the rows and the accelerations
  are the exact constrained ones; off it (Baumgarte, projection, assembly) the rows differ
  by O(‖θ‖): Gauss-Newton keeps its quadratic rate, the projection's fixed point is exact
  closure, and the assembly's (gap = 0, s − s₀ in the rows' span, taken at θ = 0) is the
  exact least-change pose.

Loop constraints in the plant (:class:`ConstrainedSkeletonPlant` in :mod:`.skeleton`):
Baumgarte stabilisation in the accelerations (c̈ + 2/τ_b ċ + 1/τ_b² c = 0) and at every
sub-step's end a projection of the positions (Gauss-Newton, least change of the independent
coordinates) and of the velocities (mass-weighted: the constraint impulse). :meth:`OsimMultibody.assemble`
projects a pose onto the constraints with the least change of the free coordinates (unit
weights, as OpenSim 4.6's ``Model::assemble`` with its default coordinate goals).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
import pinocchio as pin

from .osim import (OsimError, OsimJoint, OsimModel, coupler_order, homogeneous, joint_frame_transforms,
                   rotation_about)
from .osim_functions import LinearFunction, MultivariatePolynomialFunction
from .passive_joints import PassiveJoints, passive_torques

#: Loop-constraint projection: ‖gap‖ at which the position projection stops, m (and rad: a
#: weld's orientation rows)
PROJECTION_TOLERANCE = 1e-12
#: Baumgarte time constant of the loop-constraint stabilisation in the plant, s
BAUMGARTE_TIME = 0.01

# Each Pinocchio DoF: its kind, axis (unit, in the joint frame before it) and its map
# φ(x) → (value, gradient (k,), Hessian (k, k)) of the joint's coordinates x it depends on.
DofMap = Callable[[np.ndarray], tuple[float, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Dof:
    """One 1-DoF Pinocchio joint of an OpenSim joint's chain.

    ``kind`` "revolute" / "prismatic"; ``axis`` (3,) unit in the joint's own frame;
    ``coordinates``: indices (model coordinate order) of the coordinates φ depends on;
    ``phi``: x → (φ, ∂φ/∂x (k,), ∂²φ/∂x² (k, k)); ``linear`` (slope, intercept) when φ is a
    LinearFunction of one coordinate (a fast path), else None.
    """

    name: str
    kind: str
    axis: np.ndarray
    coordinates: tuple[int, ...]
    phi: DofMap
    linear: tuple[float, float] | None = None


def _function_map(fn) -> DofMap:
    def phi(x):
        v = float(x[0])
        return (float(fn.value(v)), np.array([float(fn.derivative(v, 1))]),
                np.array([[float(fn.derivative(v, 2))]]))
    return phi


def _ellipsoid_map(component: int, scales: np.ndarray) -> DofMap:
    """The ``component`` of s ⊙ (sin b, −sin a cos b, cos a cos b) (a, b = x[0], x[1]) and its
    derivatives; s = the signed radii of the component (x[2] unused: Rz keeps ẑ)."""
    s = float(scales[component])

    def phi(x):
        a, b = float(x[0]), float(x[1])
        sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
        g, h = np.zeros(3), np.zeros((3, 3))
        if component == 0:            # s sin b
            v = s * sb
            g[1] = s * cb
            h[1, 1] = -s * sb
        elif component == 1:          # −s sin a cos b
            v = -s * sa * cb
            g[0], g[1] = -s * ca * cb, s * sa * sb
            h[0, 0], h[0, 1], h[1, 1] = s * sa * cb, s * ca * sb, s * sa * cb
            h[1, 0] = h[0, 1]
        else:                         # s cos a cos b
            v = s * ca * cb
            g[0], g[1] = -s * sa * cb, -s * ca * sb
            h[0, 0], h[0, 1], h[1, 1] = -s * ca * cb, s * sa * sb, -s * ca * cb
            h[1, 0] = h[0, 1]
        return v, g, h
    return phi


def _unit(x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """φ(x) = x of one coordinate."""
    return float(x[0]), np.ones(1), np.zeros((1, 1))


def joint_chain(joint: OsimJoint, index: dict[str, int]) -> list[tuple[str, object]]:
    """X_FM of ``joint`` as a chain: ("fixed", 4×4) and ("dof", :class:`Dof`) in order (module
    docstring); ``index`` maps coordinate names to model order."""
    ops: list[tuple[str, object]] = []
    cidx = tuple(index[c.name] for c in joint.coordinates)
    e = np.eye(3)
    if joint.type in ("EllipsoidJoint", "ScapulothoracicJoint"):
        r = np.asarray(joint.parameters["radii"], dtype=float)
        three = cidx[:3]
        if joint.type == "EllipsoidJoint":
            # t = r ⊙ (sin b, −sin a cos b, cos a cos b)
            maps = [_ellipsoid_map(k, r) for k in range(3)]
            rot_axes = [e[0], e[1], e[2]]
        else:
            # Z t' with t' = r' ⊙ (…), r' = (r_y, r_x, r_z): (r_x sa cb, r_y sb, r_z ca cb)
            maps = [_ellipsoid_map(1, np.array([0.0, -r[0], 0.0])), _ellipsoid_map(0, np.array([r[1], 0.0, 0.0])),
                    _ellipsoid_map(2, np.array([0.0, 0.0, r[2]]))]
            rot_axes = [e[1], -e[0], e[2]]
        for k, (ax, ph) in enumerate(zip(e, maps)):
            ops.append(("dof", Dof(f"{joint.name}/translation{k + 1}", "prismatic", ax, three, ph)))
        for k, ax in enumerate(rot_axes):
            ops.append(("dof", Dof(f"{joint.name}/rotation{k + 1}", "revolute", ax, (cidx[k],), _unit, (1.0, 0.0))))
        if joint.type == "ScapulothoracicJoint":
            delta = float(joint.parameters["winging_direction"][0])
            o = np.array([joint.parameters["winging_origin"][0], joint.parameters["winging_origin"][1], 0.0])
            d = np.array([-math.sin(delta), math.cos(delta), 0.0])
            ops.append(("fixed", homogeneous(np.eye(3), o)))
            ops.append(("dof", Dof(f"{joint.name}/winging", "revolute", d, (cidx[3],), _unit, (1.0, 0.0))))
            ops.append(("fixed", homogeneous(np.eye(3), -o)))
        return ops
    for kind in ("translation", "rotation"):
        for ax in joint.transform:
            if ax.kind != kind:
                continue
            unit = ax.axis / np.linalg.norm(ax.axis)
            if ax.coordinate is None:
                if kind == "translation":
                    ops.append(("fixed", homogeneous(np.eye(3), ax.offset * unit)))
                elif ax.offset != 0.0:
                    ops.append(("fixed", homogeneous(rotation_about(unit, ax.offset), np.zeros(3))))
                continue
            fn = ax.function if ax.function is not None else LinearFunction(ax.slope, ax.offset)
            lin = (fn.slope, fn.intercept) if isinstance(fn, LinearFunction) else None
            ops.append(("dof", Dof(f"{joint.name}/{ax.name}", "prismatic" if kind == "translation" else "revolute",
                                   unit, (index[ax.coordinate],), _function_map(fn), lin)))
    return ops


def _symmetric(m: np.ndarray) -> np.ndarray:
    """The full matrix from CRBA's upper triangle."""
    return np.triu(m) + np.triu(m, 1).T


def _se3(t: np.ndarray) -> pin.SE3:
    return pin.SE3(np.array(t[:3, :3]), np.array(t[:3, 3]))


class OsimMultibody:
    """A general OpenSim model's Pinocchio model and its coordinate maps (module docstring).

    ``locked``: coordinate names held at their ``default_value`` besides the .osim's locked
    ones. Raises :class:`OsimError` for an unknown locked name or a locked coupler coordinate.
    """

    def __init__(self, osim: OsimModel, locked: Sequence[str] = (),
                 passive: PassiveJoints | None = None) -> None:
        self.osim = osim
        names = osim.coordinate_names
        self.all_names = names
        unknown = [n for n in locked if n not in names]
        if unknown:
            raise OsimError(f"{osim.source}: locked coordinates {unknown} are not coordinates of the model "
                            f"(coordinates: {list(names)})")
        lock = {c.name for c in osim.coordinates if c.locked} | set(locked)
        self.order = coupler_order(osim)
        dependent = {c.dependent for c in self.order}
        for c in self.order:
            bad = [n for n in (c.dependent,) + c.independent if n in lock]
            if bad:
                raise OsimError(f"{osim.source}: ConstraintSet/CoordinateCouplerConstraint {c.name!r}: coordinates "
                                f"{bad} are locked: a coupled coordinate cannot be locked")
        self.joint_names = tuple(n for n in names if n not in lock)
        self.independent_names = tuple(n for n in self.joint_names if n not in dependent)
        index = {n: k for k, n in enumerate(names)}
        self.joint_index = np.array([index[n] for n in self.joint_names], dtype=int)
        self.independent_index = np.array([index[n] for n in self.independent_names], dtype=int)
        self.independent_in_joints = np.array([self.joint_names.index(n) for n in self.independent_names], dtype=int)
        self.q_default = np.array([c.default_value for c in osim.coordinates], dtype=float)
        self._couplers = [(c, tuple(index[n] for n in c.independent), index[c.dependent]) for c in self.order]
        self._build(index)
        self.point_constraints = tuple(pc for pc in osim.point_constraints if pc.enforced)
        self.weld_constraints = tuple(w for w in osim.weld_constraints if w.enforced)
        # the loop constraints' rows: (weld?, frame a, frame b) — a point: 3 rows p_b − p_a; a
        # weld: 6 rows, p_b − p_a then the orientation (module docstring); points first
        self._loops: list[tuple[bool, int, int]] = []
        for pc in self.point_constraints:
            ids = []
            for body, loc in ((pc.body_1, pc.location_1), (pc.body_2, pc.location_2)):
                ids.append(self._offset_frame(f"{pc.name}/{body}", body, pin.SE3(np.eye(3), np.asarray(loc, float))))
            self._loops.append((False, ids[0], ids[1]))
        for w in self.weld_constraints:
            ids = [self._offset_frame(f"{w.name}/frame{k}", body, _se3(x))
                   for k, (body, x) in enumerate(((w.body_1, w.offset_1), (w.body_2, w.offset_2)), start=1)]
            self._loops.append((True, ids[0], ids[1]))
        self.loop_names = tuple(c.name for c in self.point_constraints + self.weld_constraints)
        self.marker_names = tuple(m.name for m in osim.markers)
        self.marker_frames = []
        for mk in osim.markers:
            bf = self.model.frames[self.body_frame[mk.body]]
            self.marker_frames.append(self.model.addFrame(pin.Frame(mk.name, bf.parentJoint, self.body_frame[mk.body],
                                                                    bf.placement * pin.SE3(np.eye(3), mk.location),
                                                                    pin.FrameType.OP_FRAME)))
        self.data = self.model.createData()
        coords = {c.name: c for c in osim.coordinates}
        self.lower = np.array([coords[n].range[0] for n in self.joint_names])
        self.upper = np.array([coords[n].range[1] for n in self.joint_names])
        self.passive = passive

    def _offset_frame(self, name: str, body: str, x_body_frame: pin.SE3) -> int:
        """A Pinocchio OP_FRAME fixed in ``body`` at X_body,frame; its id."""
        bf = self.model.frames[self.body_frame[body]]
        return self.model.addFrame(pin.Frame(name, bf.parentJoint, self.body_frame[body], bf.placement * x_body_frame,
                                             pin.FrameType.OP_FRAME))

    @property
    def constrained(self) -> bool:
        """The model has enforced couplers, point or weld constraints (the plant integrates the
        independent coordinates and projects)."""
        return bool(self._couplers or self._loops)

    @property
    def closes_loops(self) -> bool:
        """The model has enforced PointConstraints or WeldConstraints (rows of :meth:`constraint_gap`)."""
        return bool(self._loops)

    # ------------------------------------------------------------ construction
    def _build(self, index: dict[str, int]) -> None:
        osim = self.osim
        model = pin.Model()
        model.gravity = pin.Motion(np.concatenate([np.asarray(osim.gravity, dtype=float), np.zeros(3)]))
        # body → (pin joint id, X_joint,body)
        where: dict[str, tuple[int, np.ndarray]] = {osim.ground: (0, np.eye(4))}
        self.body_frame = {osim.ground: 0}
        self.dofs: list[Dof] = []
        bodies = {b.name: b for b in osim.bodies}
        pending = list(osim.joints)
        while pending:
            progressed = False
            for j in list(pending):
                if j.parent_body not in where:
                    continue
                parent, x_jp = where[j.parent_body]
                x_pf, x_bm = joint_frame_transforms(j)
                acc = x_jp @ x_pf
                last_frame = self.body_frame[j.parent_body]
                for kind, op in joint_chain(j, index):
                    if kind == "fixed":
                        acc = acc @ op
                        continue
                    jm = (pin.JointModelRevoluteUnaligned(*op.axis) if op.kind == "revolute"
                          else pin.JointModelPrismaticUnaligned(*op.axis))
                    parent = model.addJoint(parent, jm, _se3(acc), op.name)
                    last_frame = model.addJointFrame(parent, last_frame)
                    self.dofs.append(op)
                    acc = np.eye(4)
                x_jb = acc @ np.linalg.inv(x_bm)
                b = bodies[j.child_body]
                placement = _se3(x_jb)
                if b.mass > 0.0 or np.any(b.inertia):
                    inertia = pin.Inertia(b.mass, np.asarray(b.mass_center, float), np.asarray(b.inertia, float))
                    model.appendBodyToJoint(parent, placement.act(inertia), pin.SE3.Identity())
                self.body_frame[j.child_body] = model.addBodyFrame(j.child_body, parent, placement, last_frame)
                where[j.child_body] = (parent, x_jb)
                pending.remove(j)
                progressed = True
            if not progressed:
                raise OsimError(f"{osim.source}: joints {[j.name for j in pending]} are not connected to ground")
        self.model = model
        self.n_pin = model.nv
        lin = [k for k, d in enumerate(self.dofs) if d.linear is not None and len(d.coordinates) == 1]
        self._lin_rows = np.array(lin, dtype=int)
        self._lin_cols = np.array([self.dofs[k].coordinates[0] for k in lin], dtype=int)
        self._lin_slope = np.array([self.dofs[k].linear[0] for k in lin])
        self._lin_icpt = np.array([self.dofs[k].linear[1] for k in lin])
        self._nonlin = [(k, list(d.coordinates), d.phi) for k, d in enumerate(self.dofs) if k not in set(lin)]

    # ------------------------------------------------------------ coordinate maps
    def full(self, q_joints: np.ndarray) -> np.ndarray:
        """Every coordinate (model order) from the joints' values (locked ones at their defaults)."""
        q = self.q_default.copy()
        q[self.joint_index] = q_joints
        return q

    def coupled(self, s: np.ndarray, sd: np.ndarray | None = None, sdd: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """From the independent (s, ṡ, s̈): every coordinate's (q, q̇, q̈) (model order) and
        C = ∂q/∂s (n_all, n_s); q̈ includes Ċṡ (ṡ, s̈ default 0)."""
        ns = len(self.independent_index)
        sd = np.zeros(ns) if sd is None else np.asarray(sd, float)
        sdd = np.zeros(ns) if sdd is None else np.asarray(sdd, float)
        q = self.q_default.copy()
        qd = np.zeros(len(q))
        qdd = np.zeros(len(q))
        c = np.zeros((len(q), ns))
        q[self.independent_index], qd[self.independent_index], qdd[self.independent_index] = s, sd, sdd
        c[self.independent_index, np.arange(ns)] = 1.0
        for cp, ind, dep in self._couplers:
            x = q[list(ind)]
            xd = qd[list(ind)]
            value, grad, hess = _coupler_derivatives(cp, x)
            q[dep] = value
            qd[dep] = grad @ xd
            qdd[dep] = grad @ qdd[list(ind)] + xd @ hess @ xd
            c[dep] = grad @ c[list(ind)]
        return q, qd, qdd, c

    def pin_map(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p = Φ(q), G = ∂Φ/∂q (n_pin, n_all), Ġq̇ (n_pin,)) at every coordinate's (q, q̇)."""
        p = np.empty(self.n_pin)
        g = np.zeros((self.n_pin, len(q)))
        bias = np.zeros(self.n_pin)
        p[self._lin_rows] = self._lin_slope * q[self._lin_cols] + self._lin_icpt
        g[self._lin_rows, self._lin_cols] = self._lin_slope
        for k, cols, phi in self._nonlin:
            v, grad, hess = phi(q[cols])
            p[k] = v
            g[k, cols] = grad
            x = qd[cols]
            bias[k] = x @ hess @ x
        return p, g, bias

    def pin_configuration(self, q_joints: np.ndarray) -> np.ndarray:
        """Pinocchio's configuration p = Φ(q) (n_pin,) of the joints' positions (locked
        coordinates at their defaults, the joints as given)."""
        q = self.full(q_joints)
        return self.pin_map(q, np.zeros(len(q)))[0]

    def _joint_state(self, q_joints, v_joints=None):
        """(p, v_p, G restricted to the joints (n_pin, n_joints), Ġq̇) with the joints as given."""
        q = self.full(q_joints)
        qd = np.zeros(len(q))
        if v_joints is not None:
            qd[self.joint_index] = v_joints
        p, g, bias = self.pin_map(q, qd)
        gj = g[:, self.joint_index]
        return p, gj @ qd[self.joint_index], gj, bias

    # ------------------------------------------------------------ open-chain dynamics (joint order)
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q) = Gᵀ M_pin G over the joints (kg m², kg m, kg), symmetrized CRBA."""
        p, _, g, _ = self._joint_state(q)
        m = _symmetric(pin.crba(self.model, self.data, p))
        return g.T @ m @ g

    def gravity_torques(self, q: np.ndarray) -> np.ndarray:
        """G(q) over the joints: the generalized forces (conjugate to q̇) holding pose q static."""
        p, _, g, _ = self._joint_state(q)
        return g.T @ pin.computeGeneralizedGravity(self.model, self.data, p)

    def inverse_dynamics(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """τ = M q̈ + C + G over the joints, open chain (RNEA at p̈ = G q̈ + Ġq̇)."""
        p, vp, g, bias = self._joint_state(q, v)
        return g.T @ pin.rnea(self.model, self.data, p, vp, g @ np.asarray(a, float) + bias)

    def energies(self, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
        """(kinetic, potential) energy, J; potential = −Σ m g·c (zero at the ground origin)."""
        p, vp, _, _ = self._joint_state(q, v)
        return (float(pin.computeKineticEnergy(self.model, self.data, p, vp)),
                float(pin.computePotentialEnergy(self.model, self.data, p)))

    # ------------------------------------------------------------ frames
    def frame_id(self, frame: str | int) -> int:
        if isinstance(frame, (int, np.integer)):
            return int(frame)
        if not self.model.existFrame(frame):
            raise KeyError(f"no frame {frame!r}")
        return self.model.getFrameId(frame)

    def frame_placement(self, q: np.ndarray, frame: str | int) -> np.ndarray:
        """X_G,frame (4×4) of a body, joint or marker frame at the joints' q."""
        fid = self.frame_id(frame)
        p, _, _, _ = self._joint_state(q)
        pin.framesForwardKinematics(self.model, self.data, p)
        return self.data.oMf[fid].homogeneous.copy()

    def frame_jacobian(self, q: np.ndarray, frame: str | int, reference: str = "local_world_aligned") -> np.ndarray:
        """6×n_joints Jacobian [linear; angular] of a frame with respect to the joints' q̇."""
        ref = {"local_world_aligned": pin.LOCAL_WORLD_ALIGNED, "world": pin.WORLD, "local": pin.LOCAL}[reference]
        fid = self.frame_id(frame)
        p, _, g, _ = self._joint_state(q)
        return pin.computeFrameJacobian(self.model, self.data, p, fid, ref) @ g

    def marker_positions(self, q: np.ndarray) -> np.ndarray:
        """Marker positions in ground, (n_markers, 3), m."""
        p, _, _, _ = self._joint_state(q)
        pin.framesForwardKinematics(self.model, self.data, p)
        return np.array([self.data.oMf[f].translation for f in self.marker_frames]).reshape(-1, 3)

    def marker_positions_and_jacobians(self, q: np.ndarray, frames: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
        """x(q) (n, 3) and ∂x/∂q (n, 3, n_joints) of the marker frames ``frames`` (frame ids)."""
        p, _, g, _ = self._joint_state(q)
        pin.computeJointJacobians(self.model, self.data, p)
        pin.updateFramePlacements(self.model, self.data)
        x = np.array([self.data.oMf[f].translation for f in frames])
        jac = np.array([pin.getFrameJacobian(self.model, self.data, f, pin.LOCAL_WORLD_ALIGNED)[:3] @ g
                        for f in frames])
        return x, jac

    def body_transforms(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """X_GB (4×4) of every body at the joints' q (to compare with :func:`arm_dynamics.osim.body_transforms`)."""
        p, _, _, _ = self._joint_state(q)
        pin.framesForwardKinematics(self.model, self.data, p)
        return {b: self.data.oMf[f].homogeneous.copy() for b, f in self.body_frame.items()}

    # ------------------------------------------------------------ constrained dynamics
    def independent(self, q_joints: np.ndarray) -> np.ndarray:
        """The independent coordinates' entries of a joint vector."""
        return np.asarray(q_joints, float)[self.independent_in_joints]

    def joints_from_independent(self, s: np.ndarray, sd: np.ndarray, sdd: np.ndarray | None = None):
        """(q, q̇[, q̈]) over the joints with the dependent ones from the couplers."""
        q, qd, qdd, _ = self.coupled(s, sd, sdd)
        out = (q[self.joint_index], qd[self.joint_index])
        return out + (qdd[self.joint_index],) if sdd is not None else out

    def _state_terms(self, s, sd):
        """(p, v_p, J = G C (n_pin, n_s), κ = G Ċṡ + Ġq̇, C (n_all, n_s), q, q̇)."""
        q, qd, qdd0, c = self.coupled(s, sd)
        p, g, bias = self.pin_map(q, qd)
        j = g @ c
        return p, j @ sd, j, g @ qdd0 + bias, c, q, qd

    def constraint_gap(self, q_joints: np.ndarray) -> np.ndarray:
        """The loop constraints' gaps at the joints' q with the dependent coordinates from the
        couplers, (3 n_point + 6 n_weld,): p₂ − p₁ (m, ground) of every enforced
        PointConstraint, then of every enforced WeldConstraint p₂ − p₁ (m, ground, the frames'
        origins) and θ = log(R₂R₁ᵀ) (rad, ground: the rotation vector taking frame 1's
        orientation to frame 2's)."""
        s = self.independent(q_joints)
        q, _, _, _ = self.coupled(s)
        p, _, _ = self.pin_map(q, np.zeros(len(q)))
        return self._gap(p)

    def loop_gaps(self, q_joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(‖p₂ − p₁‖ (m) of every enforced PointConstraint then WeldConstraint, (n_point +
        n_weld,); ‖θ‖ (rad, the angle between the weld frames) of every enforced WeldConstraint,
        (n_weld,)) at the joints' q (:meth:`constraint_gap`)."""
        gap = self.constraint_gap(q_joints)
        pos, ang, k = [], [], 0
        for weld, _, _ in self._loops:
            pos.append(float(np.linalg.norm(gap[k:k + 3])))
            if weld:
                ang.append(float(np.linalg.norm(gap[k + 3:k + 6])))
            k += 6 if weld else 3
        return np.array(pos), np.array(ang)

    def constraint_velocity(self, q_joints: np.ndarray, v_joints: np.ndarray) -> np.ndarray:
        """J_c ṡ at the joints' (q, q̇) with the dependent coordinates from the couplers, rows as
        :meth:`constraint_gap`: ṗ₂ − ṗ₁ (m/s, ground) of every point and weld, and a weld's
        ω₂ − ω₁ (rad/s, ground)."""
        s, sd = self.independent(q_joints), self.independent(v_joints)
        if not self._loops:
            return np.zeros(0)
        p, _, j, _, _, _, _ = self._state_terms(s, sd)
        return self._constraint_jacobian(p, j)[1] @ sd

    def _frame_gap(self, weld: bool, a: int, b: int) -> np.ndarray:
        """One loop constraint's gap rows from ``self.data.oMf`` (placements computed)."""
        xa, xb = self.data.oMf[a], self.data.oMf[b]
        d = xb.translation - xa.translation
        return np.concatenate([d, pin.log3(xb.rotation @ xa.rotation.T)]) if weld else d

    def _gap(self, p):
        pin.framesForwardKinematics(self.model, self.data, p)
        return np.concatenate([self._frame_gap(*c) for c in self._loops]) if self._loops else np.zeros(0)

    def loop_velocity_basis(self, q_joints: np.ndarray) -> np.ndarray | None:
        """An orthonormal basis N (n_joints, k) of the joint velocities that keep the point and
        weld constraints closed at the joints' q (J_c ṡ = 0, the dependent joints from the
        couplers): k = n_s − rank J_c. Nᵀτ is the part of a joint torque τ that moves the
        model; the rest, J_cᵀλ, the constraints hold. None without loops."""
        if not self._loops:
            return None
        s = self.independent(q_joints)
        p, _, j, _, c, _, _ = self._state_terms(s, np.zeros(len(s)))
        _, jc = self._constraint_jacobian(p, j)
        _, sv, vt = np.linalg.svd(jc)
        rank = int(np.sum(sv > sv[0] * 1e-10)) if sv.size else 0
        basis, _ = np.linalg.qr(c[self.joint_index] @ vt[rank:].T)
        return basis

    def _constraint_jacobian(self, p, j):
        """(gap (n_rows,), J_c (n_rows, n_s)) at Pinocchio p (kinematics computed here): the
        rows of the frames' LOCAL_WORLD_ALIGNED Jacobians, linear (a point; a weld's position)
        and angular (a weld's orientation: ∂θ/∂t = ω₂ − ω₁ on the constraint, where θ = 0;
        off it, the rows' span is ∂θ/∂s's, so the projection and assembly converge to the
        same exact closure)."""
        pin.computeJointJacobians(self.model, self.data, p)
        pin.updateFramePlacements(self.model, self.data)
        rows, gaps = [], []
        for weld, a, b in self._loops:
            n = 6 if weld else 3
            ja = pin.getFrameJacobian(self.model, self.data, a, pin.LOCAL_WORLD_ALIGNED)[:n]
            jb = pin.getFrameJacobian(self.model, self.data, b, pin.LOCAL_WORLD_ALIGNED)[:n]
            rows.append((jb - ja) @ j)
            gaps.append(self._frame_gap(weld, a, b))
        return np.concatenate(gaps), np.vstack(rows)

    def _constraint_bias(self) -> np.ndarray:
        """J̇_c ṡ + J_c κ of the loop rows (the rows' acceleration at s̈ = 0) from the frames'
        LOCAL_WORLD_ALIGNED classical accelerations (forwardKinematics at (p, v_p, κ) done):
        linear for a point and a weld's position, a weld's α₂ − α₁."""
        out = []
        for weld, a, b in self._loops:
            acc_a = pin.getFrameClassicalAcceleration(self.model, self.data, a, pin.LOCAL_WORLD_ALIGNED)
            acc_b = pin.getFrameClassicalAcceleration(self.model, self.data, b, pin.LOCAL_WORLD_ALIGNED)
            out.append(acc_b.linear - acc_a.linear)
            if weld:
                out.append(acc_b.angular - acc_a.angular)
        return np.concatenate(out)

    def independent_acceleration(self, s: np.ndarray, sd: np.ndarray, tau_all: np.ndarray,
                                 baumgarte: float | None = None) -> np.ndarray:
        """s̈ under generalized forces ``tau_all`` on every coordinate (model order, conjugate
        to q̇; locked entries ignored): M_s s̈ = Cᵀτ − Jᵀ rnea(p, v_p, κ) (+ the point and weld
        constraints' forces, KKT, c̈ = −2ċ/τ_b − c/τ_b² with τ_b = ``baumgarte`` s, None: c̈ = 0)."""
        p, vp, j, kappa, c, _, _ = self._state_terms(s, sd)
        m = _symmetric(pin.crba(self.model, self.data, p))
        ms = j.T @ m @ j
        rhs = c.T @ tau_all - j.T @ pin.rnea(self.model, self.data, p, vp, kappa)
        if not self._loops:
            return np.linalg.solve(ms, rhs)
        gap, jc = self._constraint_jacobian(p, j)
        pin.forwardKinematics(self.model, self.data, p, vp, kappa)
        target = -self._constraint_bias()
        if baumgarte is not None:
            target = target - 2.0 / baumgarte * (jc @ sd) - gap / baumgarte ** 2
        n, k = ms.shape[0], jc.shape[0]
        kkt = np.zeros((n + k, n + k))
        kkt[:n, :n], kkt[:n, n:], kkt[n:, :n] = ms, jc.T, jc
        b = np.concatenate([rhs, target])
        try:
            sol = np.linalg.solve(kkt, b)
        except np.linalg.LinAlgError:            # redundant constraints: the least-squares multipliers
            sol = np.linalg.lstsq(kkt, b, rcond=None)[0]
        return sol[:n]

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, passive: bool = False,
                         baumgarte: float | None = None) -> np.ndarray:
        """q̈ over the joints under τ (joint order; + τ_passive(q, q̇) of ``self.passive`` when
        ``passive``): the constrained dynamics of the module docstring, dependent joints filled."""
        t = np.asarray(tau, dtype=float) + (passive_torques(q, v, self.passive) if passive else 0.0)
        tau_all = np.zeros(len(self.all_names))
        tau_all[self.joint_index] = t
        s, sd = self.independent(q), self.independent(v)
        sdd = self.independent_acceleration(s, sd, tau_all, baumgarte)
        if not self._couplers:
            out = np.zeros(len(self.joint_names))
            out[self.independent_in_joints] = sdd
            return out
        return self.joints_from_independent(s, sd, sdd)[2]

    def project_independent(self, s: np.ndarray, sd: np.ndarray | None = None,
                            tolerance: float = PROJECTION_TOLERANCE, max_iterations: int = 50
                            ) -> tuple[np.ndarray, np.ndarray | None]:
        """The independent (s, ṡ) projected onto the loop constraints: positions by
        Gauss-Newton (least change of s, unit weights) to ‖gap‖ ≤ ``tolerance`` m, then
        velocities mass-weighted, ṡ − M_s⁻¹J_cᵀ(J_c M_s⁻¹ J_cᵀ)⁻¹J_c ṡ (the constraint
        impulse: the least kinetic energy removed). Raises :class:`OsimError` if the positions
        do not converge. Without point or weld constraints: (s, ṡ) unchanged."""
        if not self._loops:
            return s, sd
        s = np.array(s, dtype=float)
        for _ in range(max_iterations):
            p, _, j, _, _, _, _ = self._state_terms(s, np.zeros(len(s)))
            gap, jc = self._constraint_jacobian(p, j)
            if np.linalg.norm(gap) <= tolerance:
                break
            s = s - np.linalg.lstsq(jc, gap, rcond=None)[0]
        else:
            raise OsimError(f"{self.osim.source}: the loop constraints {list(self.loop_names)} cannot be closed: "
                            f"gap {np.linalg.norm(gap):.3g} (m, rad) after {max_iterations} iterations")
        if sd is None:
            return s, None
        m = _symmetric(pin.crba(self.model, self.data, p))
        ms = j.T @ m @ j
        mij = np.linalg.solve(ms, jc.T)
        sd = np.asarray(sd, float) - mij @ np.linalg.lstsq(jc @ mij, jc @ np.asarray(sd, float), rcond=None)[0]
        return s, sd

    def project(self, q_joints: np.ndarray, v_joints: np.ndarray | None = None,
                tolerance: float = PROJECTION_TOLERANCE) -> tuple[np.ndarray, np.ndarray | None]:
        """The joints' (q, q̇) projected onto the loop constraints (:meth:`project_independent`),
        the dependent joints from the couplers."""
        s, sd = self.project_independent(self.independent(q_joints),
                                         None if v_joints is None else self.independent(v_joints), tolerance)
        q, qd = self.joints_from_independent(s, np.zeros(len(s)) if sd is None else sd)
        return q, (qd if sd is not None else None)

    def assemble(self, q_joints: np.ndarray | None = None, tolerance: float = PROJECTION_TOLERANCE) -> np.ndarray:
        """A pose (joint order) that closes the point and weld constraints with the least change
        Σ (s − s₀)² of the independent coordinates from ``q_joints`` (default: the model's
        default pose), as OpenSim 4.6's ``Model::assemble`` (unit coordinate weights):
        Gauss-Newton on the KKT conditions of min ½‖s − s₀‖² s.t. gap(s) = 0."""
        q0 = self.q_default[self.joint_index] if q_joints is None else np.asarray(q_joints, float)
        s0 = self.independent(q0)
        if not self._loops:
            return self.joints_from_independent(s0, np.zeros(len(s0)))[0]
        s = s0.copy()
        for _ in range(100):
            p, _, j, _, _, _, _ = self._state_terms(s, np.zeros(len(s)))
            gap, jc = self._constraint_jacobian(p, j)
            # least-norm step to s0's projection on the linearized constraint
            r = s - s0
            lam = np.linalg.lstsq(jc @ jc.T, jc @ r - gap, rcond=None)[0]
            step = -r + jc.T @ lam
            s = s + step
            if np.linalg.norm(step) < 1e-14 and np.linalg.norm(gap) <= tolerance:
                break
        else:
            if np.linalg.norm(gap) > tolerance:
                raise OsimError(f"{self.osim.source}: assembly of {list(self.loop_names)} "
                                f"failed: gap {np.linalg.norm(gap):.3g} (m, rad)")
        return self.joints_from_independent(s, np.zeros(len(s)))[0]


def _coupler_derivatives(cp, x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """(q_d, ∂q_d/∂x, ∂²q_d/∂x²) of a coupler at its independent values x (scale · f)."""
    sc = cp.scale_factor
    f = cp.function
    if isinstance(f, MultivariatePolynomialFunction):
        xs = [float(v) for v in x]
        n = len(xs)
        value = sc * float(f.value(*xs))
        grad = sc * np.array([float(f.derivative(k, *xs)) for k in range(n)])
        hess = np.zeros((n, n))
        for c, ex in zip(f.coefficients, f.exponents):     # exact second derivatives of the terms
            for a in range(n):
                for b in range(n):
                    e = list(ex)
                    coef = float(c)
                    coef *= e[a]
                    e[a] -= 1
                    if coef == 0.0:
                        continue
                    coef *= e[b]
                    e[b] -= 1
                    if coef == 0.0:
                        continue
                    hess[a, b] += coef * math.prod(xv ** ev for xv, ev in zip(xs, e))
        return value, grad, sc * hess
    v = float(x[0])
    return (sc * float(f.value(v)), np.array([sc * float(f.derivative(v, 1))]),
            np.array([[sc * float(f.derivative(v, 2))]]))


def general_rigid_body(osim: OsimModel, passive: PassiveJoints | None = None,
                       locked: Sequence[str] = ()) -> "RigidBody":
    """The :class:`~arm_dynamics.rigid_body.RigidBody` of a general OpenSim model (module
    docstring): ``coordinate_names`` = the joints (the coordinates minus the .osim's locked
    ones and ``locked``, model order), ``general`` = its :class:`OsimMultibody`; ``passive``
    over the joints (default: the seed's ligaments beyond the .osim ranges, its dampers)."""
    from .passive_joints import DEFAULT_LIGAMENT_STIFFNESS, SEED_DAMPING
    from .rigid_body import RigidBody

    mb = OsimMultibody(osim, locked)
    n = len(mb.joint_names)
    if passive is None:
        passive = PassiveJoints(mb.lower.copy(), mb.upper.copy(), np.full(n, DEFAULT_LIGAMENT_STIFFNESS),
                                np.full(n, SEED_DAMPING))
    mb.passive = passive
    return RigidBody(mb.model, mb.data, mb.joint_names, np.arange(n), mb.marker_names,
                     np.array(mb.marker_frames, dtype=int), passive, mb)
