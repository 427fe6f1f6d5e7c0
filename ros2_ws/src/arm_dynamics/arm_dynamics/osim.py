"""Read an OpenSim ``.osim`` model (XML only) into a plain model description.

The subset read is what the two shipped models use (``models/limblab-monkey-arm``, OpenSim
3.0 format, Version 30000; ``models/opensim-arm26``, OpenSim 4 format, Version 40000), see
P ch. 2 and ARCHITECTURE "Musculoskeletal models from OpenSim":

* bodies: mass, centre of mass and inertia about the centre of mass in the body frame
  (OpenSim 3: ``inertia_xx`` … ``inertia_yz``; OpenSim 4: ``<inertia>`` = Ixx Iyy Izz Ixy Ixz Iyz);
* joints ``WeldJoint``, ``PinJoint`` (rotation about the joint frame's z) and ``CustomJoint``
  whose ``SpatialTransform`` rotations are each a ``Constant`` or a ``LinearFunction`` of one
  coordinate with slope ±1 and translations are ``Constant`` (what the URDF skeleton holds; with
  ``urdf_skeleton=False`` any function of :mod:`arm_dynamics.osim_functions` of one coordinate,
  on rotations and translations, see below);
* joint frames: OpenSim 3 ``location_in_parent`` / ``orientation_in_parent`` (joint frame F in
  the parent body) and ``location`` / ``orientation`` (joint frame M in the child body);
  OpenSim 4 ``socket_parent_frame`` / ``socket_child_frame`` naming a ``PhysicalOffsetFrame``
  of the joint's ``frames`` (translation, orientation, on a body or ground) or a body itself.
  Orientations are OpenSim's body-fixed X-Y-Z Euler angles, R = Rx(a) Ry(b) Rz(c);
* coordinates (range, default value, clamped, locked), markers, muscles (class name,
  max_isometric_force, optimal_fiber_length, tendon_slack_length, pennation_angle_at_optimal,
  path points incl. ``ConditionalPathPoint`` with its coordinate and range, and the names of
  the wrap objects on the path; their geometry and the PathWrapSet only with
  ``urdf_skeleton=False``, below), and per muscle its own
  dynamics and curve properties (:class:`MuscleProperties`: v_max, activation constants,
  minimum activation, tendon compliance, damping, the Millard curve objects' / Thelen's /
  De Groote–Fregly's curve properties; OpenSim 4.6's class defaults where absent);
* the ForceSet's ``CoordinateActuator`` (CMC's reserves) and ``CoordinateLimitForce``
  (:func:`read_forces`; :mod:`arm_dynamics.osim_forces` evaluates the limit force);
* its passive forces (:func:`read_passive_forces`, OpenSim 4.6's properties and defaults,
  documented per class): ``SpringGeneralizedForce`` (:class:`SpringGeneralizedForce`) and, with
  ``urdf_skeleton=False`` only and from OpenSim 4 files, ``Ligament``, ``PathSpring`` (their
  GeometryPath read as a muscle's), ``BushingForce`` and ``ExpressionBasedBushingForce`` (its
  two frames as a joint's, a PhysicalOffsetFrame of its ``frames`` or a body; the latter's
  expressions by :mod:`arm_dynamics.lepton`, into ``bushing_forces``) and ``PointToPointSpring``; :mod:`arm_dynamics.osim_forces` evaluates
  them, :mod:`arm_dynamics.model_forces` applies them in the plant.

Anything else on a joint's kinematics (another joint type — see the end of this docstring for
those read with ``urdf_skeleton=False`` —, a spline or a coupled coordinate in
a SpatialTransform, a coordinate-driven translation, ``reverse = true``) raises
:class:`OsimError` naming the file and the element. XML parsing only (``xml.etree``); nothing
is executed or unpickled.

Functions on the axes: every :class:`TransformAxis` holds its function (``function``, an
:class:`~arm_dynamics.osim_functions.OsimFunction` of its coordinate, a ``Constant`` if it has
none). By default (``urdf_skeleton=True``) the reader refuses, as it always has and with the
same messages, what the URDF skeleton (:mod:`arm_dynamics.urdf`, Pinocchio) cannot hold: a
function other than a LinearFunction of slope ±1, a coordinate-driven translation, a
coordinate driving more or less than one axis, a coordinate that is not rotational. With
``urdf_skeleton=False`` those are read (a coordinate may drive several axes, through any
supported function, and be translational or coupled: ``Coordinate.motion_type`` is then
OpenSim 4.6's, derived from the axes); :func:`body_transforms` evaluates them, and
:func:`require_urdf_skeleton` — which :func:`arm_dynamics.urdf.osim_to_urdf` calls — refuses
them where the skeleton is built. Still refused in both modes: an axis of several coordinates,
an unsupported function class; and a non-Constant function on an axis without a coordinate,
except that ``urdf_skeleton=False`` reads a MultiplierFunction of a Constant there (nested
ones too; OpenSim's scaling writes them): Simbody's FunctionBased mobilizer evaluates a
coordinate-free axis's function with no argument, so only such argument-free functions have
a value; it is the axis's ``offset`` (``slope`` 0) and ``function`` keeps what was read.

Constraints (``<ConstraintSet>``): by default none is read (as before; each is listed as
(class, name) in ``OsimModel.unread_constraints``). With ``urdf_skeleton=False`` every
``CoordinateCouplerConstraint`` is read into ``OsimModel.couplers`` (OpenSim 4.6's
CoordinateCouplerConstraint: ``independent_coordinate_names``, ``dependent_coordinate_name``,
``coupled_coordinates_function`` — any function of :mod:`arm_dynamics.osim_functions`, in
either XML form —, ``scale_factor`` (1 if absent, OpenSim's default) and ``isEnforced`` (true if
absent; OpenSim 3's ``isDisabled`` read as its negation)); the constraint is
scale·f(q_independent) − q_dependent = 0. :func:`coupled_values` sets the dependent
coordinates from the free ones (chains in dependency order), :func:`coupling_jacobian` gives
∂q/∂q_free and :func:`moment_arm_coupling` the speeds OpenSim's ``computeMomentArm`` weighs
moment arms with (its column of the Jacobian unless a coupler has several independent
coordinates). A coupler of several independent coordinates takes, as OpenSim 4.6 does,
scale·f(q_1, …, q_N) − q_dependent with f a MultivariatePolynomialFunction of N arguments (the
only function of several arguments read). Refused, naming the element: another function
of several coordinates, a dimension other than the number of independent coordinates, an
unknown coordinate, a coordinate both dependent and independent, a missing function, two
enforced couplers of one dependent coordinate, a cycle of couplers, and an enforced
constraint of another class (a disabled one is listed in ``unread_constraints``). Booleans of
the constraints are "true" / "false" (any case) or "1" / "0", as OpenSim reads them, anything
else is refused (OpenSim warns and takes the default); with
``urdf_skeleton=False`` so are a coordinate's (``clamped``, ``locked``,
``is_free_to_satisfy_constraints``, ``prescribed``), a missing ``range`` is OpenSim's
(−10, 10), a range with lower > upper or a non-finite default is refused, and so is a
coordinate prescribed by a function of time.

``PointConstraint`` (OpenSim 4.6: ``socket_body_1/2`` — a body or ground, not an offset frame —
and ``location_body_1/2``, the point in each that must coincide in ground; ``isEnforced``) is
read with ``urdf_skeleton=False`` into ``OsimModel.point_constraints``, enforced or not, but
**not enforced**: :func:`body_transforms` is open-chain (OpenSim's kinematics without
``assemble``) and :func:`point_constraint_gap` gives p₂ − p₁ in ground at a pose (the TSM's
AC joint). By default it is unread, as before. ``WeldConstraint`` (OpenSim 4.6, a
``TwoFrameLinker``: ``socket_frame1/2`` — a body, ground or a PhysicalOffsetFrame, resolved by
its component path to its base body and X_body,frame — that must coincide in position and
orientation; OpenSim 3: ``body_1/2``, ``location_body_1/2``, ``orientation_body_1/2``) is read
the same way into ``OsimModel.weld_constraints`` (:class:`WeldConstraint`). Both are enforced
by :mod:`arm_dynamics.osim_multibody`; any other enforced constraint class is an error naming
its element.

Kinematics of a CustomJoint (Simbody ``MobilizedBody::FunctionBased``, as OpenSim builds it):
X_FM = [R1(f1) R2(f2) R3(f3), p], the rotations body-fixed in the order rotation1..3 about
their axes, the translation p = Σ f_k a_k (k = translation1..3) in the parent joint frame F.
The child body B is placed by X_GB = X_GP · X_PF · X_FM(q) · X_BM⁻¹.

Other joint types, read only with ``urdf_skeleton=False`` (:data:`GENERAL_JOINTS`; with the
default ``urdf_skeleton=True``, and in :func:`require_urdf_skeleton`, they are refused as
unsupported joint types, as before). OpenSim 4.6 builds each on a Simbody mobilizer and sets
Simbody to Euler angles, so the coordinates, in ``<coordinates>`` order, are (Rx, Ry, Rz are
rotations about F's axes, body-fixed, i.e. R = Rx(q0) Ry(q1) Rz(q2)):

* ``SliderJoint`` (``MobilizedBody::Slider``): q0 translational, p = (q0, 0, 0), R = I;
* ``UniversalJoint`` (``Universal``): R = Rx(q0) Ry(q1), p = 0;
* ``BallJoint`` (``Ball``): R = Rx(q0) Ry(q1) Rz(q2), p = 0;
* ``GimbalJoint`` (``Gimbal``): R = Rx(q0) Ry(q1) Rz(q2), p = 0;
* ``FreeJoint`` (``Free``): R = Rx(q0) Ry(q1) Rz(q2), p = (q3, q4, q5) in F (q3..q5
  translational);
* ``PlanarJoint`` (``Planar``): R = Rz(q0), p = (q1, q2, 0) in F (q1, q2 translational) —
  these six are held as the equal CustomJoint axes in ``transform``;
* ``EllipsoidJoint`` (``Ellipsoid``, property ``radii_x_y_z`` = r): R = Rx Ry Rz of q0..q2,
  p = r ⊙ R·ẑ (Simbody's point on the ellipsoid, :func:`ellipsoid_transform`);
* ``ScapulothoracicJoint`` (``ScapulothoracicJoint::extendAddToSystem``: an Ellipsoid, a Pin
  and a Weld mobilizer through two massless bodies): coordinates abduction, elevation, upward
  rotation, winging (all rotational); with r = ``thoracic_ellipsoid_radii_x_y_z``, (o_x, o_y)
  = ``scapula_winging_axis_origin``, δ = ``scapula_winging_axis_direction`` and Z = Rz(π/2):
  X_FM = Z · E(q0, q1, q2; radii (r_y, r_x, r_z)) · Z⁻¹ · W(q3), E the Ellipsoid's transform
  above and W the rotation by q3 about the axis (−sin δ, cos δ, 0) through (o_x, o_y, 0)
  (:func:`scapulothoracic_transform`).

Their radii must be given, positive and finite (OpenSim's default is NaN); the winging axis
origin and direction default to 0 as in OpenSim. A wrong number of coordinates is an error.

Muscle path points with ``urdf_skeleton=False`` also include ``MovingPathPoint`` (OpenSim 4.6
``MovingPathPoint::getLocation``): the point in its body is (f_x(q), f_y(q), f_z(q)), the
``x/y/z_location`` functions (default Constant 0) of the one coordinate q its
``socket_x/y/z_coordinate`` name (OpenSim requires the same one for all three; none: each
function at 0), q clamped to the coordinate's range; ``PathPoint.functions`` holds them,
``location`` is NaN as in OpenSim, and :func:`path_point_location` evaluates any point. By
default a MovingPathPoint is refused as before (unsupported path point type).

Wrap objects, read only with ``urdf_skeleton=False`` (by default they are listed in
``skipped`` as before and a path keeps only their names): the ``WrapObjectSet`` of ground and
of every body, into ``OsimModel.wrap_objects`` (:class:`WrapObject`, OpenSim 4.6's
WrapSphere, WrapCylinder, WrapEllipsoid, WrapTorus with their ``translation``,
``xyz_body_rotation``, ``active``, ``quadrant`` and dimensions, OpenSim's defaults where a
property is absent), and every path's ``PathWrapSet`` into ``Muscle.path_wraps``
(:class:`PathWrap`: ``wrap_object``, ``method`` hybrid / midpoint / axial, ``range``). Refused,
naming the element: another wrap class (e.g. WrapDoubleCylinderObst), a quadrant OpenSim
refuses, a non-positive or non-finite dimension, two wrap objects of one name, a PathWrap
naming no wrap object of the model or with another method. The geometry is evaluated in
``muscle_model.osim_paths``, over many poses at once with :func:`body_transforms_many` and
:func:`path_point_locations` (the kinematics of :func:`body_transforms` and
:func:`path_point_location`, vectorised; equal to them, ``test_osim_paths.py``).

Read past, in both modes, and listed in ``OsimModel.skipped`` as (element path, why) (the
constraints have ``couplers`` and ``unread_constraints``, above): a force with ``appliesForce``
false and the actuators no controller of the project drives (:data:`CONTROLLED_ACTUATORS`, a
CoordinateActuator on no coordinate: OpenSim applies none of their force without a control);
with the default reader also every other force but the muscles, CoordinateActuators,
CoordinateLimitForces and SpringGeneralizedForces (a Ligament, PathSpring, BushingForce,
PointToPointSpring, contact forces, …). The general reader refuses any other force that applies
force (:class:`UnsupportedForce`, naming it: the body would silently differ from OpenSim's);
the wrap objects of
ground and the bodies by default (their geometry; a path keeps their names), the display geometry
(``attached_geometry``) and ``components`` of ground and the bodies, and the objects of the
ContactGeometrySet, ProbeSet, ControllerSet and ComponentSet. Frame axes display
(``FrameGeometry``) and appearance are ignored without a listing.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from neuromuscular_common.errors import BadInput

from .osim_functions import (Constant, LinearFunction, MultiplierFunction, MultivariatePolynomialFunction,
                             OsimFunction, OsimFunctionError, SimmSpline, function_element, parse_function,
                             parse_multivariate_function)

SUPPORTED_JOINTS = ("WeldJoint", "PinJoint", "CustomJoint")     #: what the URDF skeleton holds
#: joint type → the motion types of its coordinates, in the order of its ``<coordinates>``
#: (OpenSim 4.6's ``Coord`` enums), for the joints read only with ``urdf_skeleton=False``
MOBILIZER_COORDINATES = {
    "SliderJoint": ("translational",),
    "UniversalJoint": ("rotational",) * 2,
    "BallJoint": ("rotational",) * 3,
    "FreeJoint": ("rotational",) * 3 + ("translational",) * 3,
    "EllipsoidJoint": ("rotational",) * 3,
    "ScapulothoracicJoint": ("rotational",) * 4,
    "GimbalJoint": ("rotational",) * 3,
    "PlanarJoint": ("rotational", "translational", "translational"),
}
GENERAL_JOINTS = SUPPORTED_JOINTS + tuple(MOBILIZER_COORDINATES)   #: what ``urdf_skeleton=False`` reads
MUSCLE_CLASSES = ("Thelen2003Muscle", "Schutte1993Muscle_Deprecated", "Millard2012EquilibriumMuscle",
                  "Millard2012AccelerationMuscle", "DeGrooteFregly2016Muscle", "RigidTendonMuscle")


class OsimError(BadInput):
    """An .osim file that is missing, malformed or uses an element this reader does not support."""


class UnsupportedForce(OsimError):
    """A force of the ForceSet the general reader (``urdf_skeleton=False``) does not model and
    that applies force: ``element`` its path (``ForceSet/Class 'name'``), ``name`` its name
    (what ``nmloop model import --drop force:NAME`` takes)."""

    def __init__(self, message: str, element: str, name: str) -> None:
        super().__init__(message)
        self.element = element
        self.name = name


@dataclass(frozen=True)
class OsimBody:
    """A rigid body: mass (kg), centre of mass (m, body frame), inertia (kg m², about the CoM, body axes)."""

    name: str
    mass: float
    mass_center: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Coordinate:
    """A generalized coordinate: ``range`` (lower, upper) in rad (m if translational).

    As the file states them (OpenSim 4.6's defaults where a property is absent, which is how
    OpenSim writes a default value: ``default_value`` 0, ``clamped`` / ``locked`` false; a
    missing ``range`` is an error by default and OpenSim's (−10, 10) with
    ``urdf_skeleton=False``). ``locked``: OpenSim holds the coordinate at its value (its
    ``setValue`` refuses another); ``clamped``: OpenSim's ``setValue`` with constraints enforced
    and its assembly hold the value in ``range`` (:func:`coupled_values` does so too). ``free_to_satisfy_constraints``
    is ``is_free_to_satisfy_constraints`` (read with ``urdf_skeleton=False``): it only changes
    which coordinates OpenSim's assembly holds to their values (none of it is modelled here).
    """

    name: str
    default_value: float
    range: tuple[float, float]
    clamped: bool
    locked: bool
    motion_type: str = "rotational"
    free_to_satisfy_constraints: bool = False


@dataclass(frozen=True)
class TransformAxis:
    """One of the six axes of a SpatialTransform (or the single axis of a PinJoint).

    ``kind`` is "rotation" or "translation"; ``function`` is the axis's function of
    q[``coordinate``] (rad or m; ``coordinate`` None: a Constant). For a LinearFunction (and a
    Constant) the value is ``slope * q[coordinate] + offset`` (``coordinate`` None: the constant
    ``offset``); for any other function ``slope`` and ``offset`` are NaN: use
    :meth:`displacement`.
    """

    name: str
    kind: str
    axis: np.ndarray
    coordinate: str | None
    slope: float
    offset: float
    function: OsimFunction | None = None

    @property
    def is_linear(self) -> bool:
        """The function is a Constant or a LinearFunction (``slope``, ``offset`` hold it)."""
        return self.function is None or self.function.is_linear

    def displacement(self, values: dict[str, float]) -> float:
        """The axis's rotation angle (rad) or translation (m) at coordinate ``values``."""
        if self.coordinate is None:         # a function of no argument: its value is ``offset``
            return self.offset
        if self.is_linear:
            return self.offset + (self.slope * values[self.coordinate] if self.coordinate else 0.0)
        return float(self.function.value(values[self.coordinate]))


@dataclass(frozen=True)
class OsimJoint:
    """A joint: the parent joint frame F in the parent body, the child joint frame M in the child body.

    ``parent_location`` / ``parent_orientation`` give X_PF, ``child_location`` /
    ``child_orientation`` X_BM (m; body-fixed XYZ Euler angles, rad). ``transform`` holds the
    axes in SpatialTransform order (rotation1..3, translation1..3); empty for a WeldJoint.
    ``type`` is the joint's OpenSim class; a SliderJoint, UniversalJoint, BallJoint,
    GimbalJoint, FreeJoint or PlanarJoint holds the CustomJoint axes its mobilizer is equal to
    (module docstring), an
    EllipsoidJoint and a ScapulothoracicJoint no axes but ``parameters``:

    * EllipsoidJoint: ``"radii"`` (3,) m, the ellipsoid's semi-axes along F's x, y, z;
    * ScapulothoracicJoint: ``"radii"`` (3,) m (``thoracic_ellipsoid_radii_x_y_z``, along the
      parent frame's x, y, z), ``"winging_origin"`` (2,) m (``scapula_winging_axis_origin``)
      and ``"winging_direction"`` (1,) rad (``scapula_winging_axis_direction``).
    """

    name: str
    type: str
    parent_body: str
    child_body: str
    parent_location: np.ndarray
    parent_orientation: np.ndarray
    child_location: np.ndarray
    child_orientation: np.ndarray
    coordinates: tuple[Coordinate, ...]
    transform: tuple[TransformAxis, ...]
    parameters: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass(frozen=True)
class Marker:
    """A marker fixed on ``body`` at ``location`` (m, body frame); ``fixed``: OpenSim's flag,
    kept in place by the Scale tool's marker placement."""

    name: str
    body: str
    location: np.ndarray
    fixed: bool = False


@dataclass(frozen=True)
class PathPoint:
    """A muscle path point on ``body`` (m, body frame); a ConditionalPathPoint is active while
    ``coordinate`` lies in ``range``.

    A ``MovingPathPoint`` (read only with ``urdf_skeleton=False``) has ``functions`` = the
    ``x_location``, ``y_location``, ``z_location`` functions of its ``coordinate`` (None: of
    no coordinate, each evaluated at 0) and ``location`` NaN, as OpenSim sets it: use
    :func:`path_point_location`.
    """

    name: str
    body: str
    location: np.ndarray
    kind: str = "PathPoint"
    coordinate: str | None = None
    range: tuple[float, float] | None = None
    functions: tuple[OsimFunction, OsimFunction, OsimFunction] | None = None

    def location_at(self, value: float = 0.0) -> np.ndarray:
        """The point in its body (m) with its coordinate at ``value`` (already clamped to the
        coordinate's range; ignored unless a MovingPathPoint)."""
        if self.functions is None:
            return np.asarray(self.location, dtype=float)
        x = value if self.coordinate is not None else 0.0
        return np.array([float(f.value(x)) for f in self.functions])


@dataclass(frozen=True)
class Muscle:
    """A muscle's MTU parameters (N, m, rad), its path points and the wrap objects on its path."""

    name: str
    class_name: str
    max_isometric_force: float
    optimal_fiber_length: float
    tendon_slack_length: float
    pennation_angle_at_optimal: float
    path_points: tuple[PathPoint, ...]
    wrap_objects: tuple[str, ...]
    #: the muscle's own dynamics and curve properties (:class:`MuscleProperties`, OpenSim 4.6
    #: defaults where the file has none); None for a class without a table
    #: (:data:`MUSCLE_PROPERTY_DEFAULTS`)
    properties: "MuscleProperties | None" = None
    #: the PathWrapSet (``urdf_skeleton=False`` only; empty by default), in file order
    path_wraps: tuple[PathWrap, ...] = ()


#: OpenSim 4.6's wrap classes read with ``urdf_skeleton=False`` → their dimension properties
WRAP_CLASSES = {"WrapSphere": ("radius",), "WrapCylinder": ("radius", "length"),
                "WrapEllipsoid": ("dimensions",), "WrapTorus": ("inner_radius", "outer_radius")}
#: OpenSim 4.6's defaults of those properties (``constructProperties`` of each class), m
WRAP_DEFAULTS = {"radius": {"WrapSphere": 0.05, "WrapCylinder": 1.0}, "length": {"WrapCylinder": 1.0},
                 "dimensions": {"WrapEllipsoid": (0.05, 0.05, 0.05)},
                 "inner_radius": {"WrapTorus": 0.01}, "outer_radius": {"WrapTorus": 0.05}}
#: WrapObject::extendFinalizeFromProperties: the quadrant names OpenSim accepts → canonical
WRAP_QUADRANTS = {**{n: "all" for n in ("all", "ALL", "All", "Unassigned")},
                  **{f"{s}{a}": f"{'-' if s == '-' else '+'}{a.lower()}"
                     for a in "xyzXYZ" for s in ("", "+", "-")}}
PATH_WRAP_METHODS = ("hybrid", "midpoint", "axial")     #: PathWrap's methods


@dataclass(frozen=True)
class WrapObject:
    """A wrap object of ``body`` (or ground), OpenSim 4.6's WrapObject.

    ``kind``: its class (:data:`WRAP_CLASSES`); the object frame W in the body is
    X_BW = [R(``rotation``), ``translation``] (m; ``xyz_body_rotation``, body-fixed X-Y-Z
    Euler angles, rad, as :func:`rotation_xyz_body_fixed`). ``quadrant``: "all", "+x", "-x",
    "+y", "-y", "+z" or "-z" (OpenSim's accepted spellings made canonical; absent: "all").
    ``active`` False: OpenSim's GeometryPath skips it. ``dimensions`` (m): WrapSphere
    {"radius"}, WrapCylinder {"radius", "length"}, WrapEllipsoid {"radii": (3,)} (its
    ``dimensions``), WrapTorus {"inner_radius", "outer_radius"}.
    """

    name: str
    kind: str
    body: str
    translation: np.ndarray
    rotation: np.ndarray
    quadrant: str
    active: bool
    dimensions: dict[str, float | np.ndarray]

    def transform(self) -> np.ndarray:
        """X_BW (4×4): the object's frame in its body."""
        return homogeneous(rotation_xyz_body_fixed(self.rotation), self.translation)


@dataclass(frozen=True)
class PathWrap:
    """One entry of a path's PathWrapSet (OpenSim 4.6's PathWrap).

    ``wrap_object`` names a :class:`WrapObject` of the model; ``method`` "hybrid", "midpoint"
    or "axial" (used by a WrapEllipsoid only); ``range`` (start, end): 1-based indices of the
    path points whose segments the object may wrap, a value < 1 meaning the first (start) or
    last (end) point (``GeometryPath::applyWrapObjects``; −1 −1: the whole path).
    """

    name: str
    wrap_object: str
    method: str = "hybrid"
    range: tuple[int, int] = (-1, -1)


@dataclass(frozen=True)
class CoordinateCoupler:
    """An enforced or disabled CoordinateCouplerConstraint (OpenSim 4.6 semantics).

    q[``dependent``] = ``scale_factor`` · ``function``(q[``independent[0]``], …) (rad or m, as
    the coordinates are), the relation OpenSim's constraint C(q) = scale·f(q_i…) − q_d = 0
    imposes: an :class:`OsimFunction` of one independent coordinate, or a
    :class:`MultivariatePolynomialFunction` of all of them, in ``independent`` order;
    ``enforced`` False (``isEnforced`` false, OpenSim 3's ``isDisabled`` true): the constraint
    is off and the dependent coordinate is free.
    """

    name: str
    independent: tuple[str, ...]
    dependent: str
    function: OsimFunction | MultivariatePolynomialFunction
    scale_factor: float = 1.0
    enforced: bool = True

    def value(self, values: dict[str, float]) -> float:
        """The dependent coordinate's value (rad or m) at coordinate ``values``."""
        x = [values[n] for n in self.independent]
        if isinstance(self.function, MultivariatePolynomialFunction):
            return self.scale_factor * float(self.function.value(*x))
        return self.scale_factor * float(self.function.value(x[0]))

    def gradient(self, values: dict[str, float]) -> np.ndarray:
        """∂q_dependent/∂q_k for k in ``independent`` at coordinate ``values`` (scale · ∇f), (N,)."""
        x = [values[n] for n in self.independent]
        if isinstance(self.function, MultivariatePolynomialFunction):
            return self.scale_factor * np.array([float(self.function.derivative(k, *x)) for k in range(len(x))])
        return self.scale_factor * np.array([float(self.function.derivative(x[0], 1))])


@dataclass(frozen=True)
class PointConstraint:
    """A PointConstraint (OpenSim 4.6 semantics): the point ``location_1`` (m) in ``body_1`` and
    the point ``location_2`` in ``body_2`` coincide in ground (e.g. the TSM's acromioclavicular
    joint ``AC``). Read, not enforced: :func:`body_transforms` is open-chain and nothing here
    assembles; :func:`point_constraint_gap` measures how far a pose is from closing it.
    ``enforced`` False: ``isEnforced`` false (OpenSim 3: ``isDisabled`` true)."""

    name: str
    body_1: str
    body_2: str
    location_1: np.ndarray
    location_2: np.ndarray
    enforced: bool = True


@dataclass(frozen=True)
class WeldConstraint:
    """A WeldConstraint (OpenSim 4.6 ``WeldConstraint``, a ``TwoFrameLinker``; Simbody
    ``Constraint::Weld``): the frames F1 and F2 coincide — their origins in ground are equal and
    their orientations too (6 conditions). F1 is the frame ``offset_1`` (4×4 X_body1,F1, m) of
    ``body_1``, F2 is ``offset_2`` of ``body_2``: the frames the sockets ``socket_frame1`` /
    ``socket_frame2`` name (a body, ground, or a PhysicalOffsetFrame — of the constraint's own
    ``<frames>``, of a joint's ``<frames>``, or of a body's ``<components>`` — resolved to its
    base body: ``PhysicalFrame::findTransformInBaseFrame``). Read with ``urdf_skeleton=False``;
    enforced by :mod:`arm_dynamics.osim_multibody`. ``enforced`` False: ``isEnforced`` false
    (OpenSim 3: ``isDisabled`` true)."""

    name: str
    body_1: str
    body_2: str
    offset_1: np.ndarray
    offset_2: np.ndarray
    enforced: bool = True


@dataclass(frozen=True)
class OsimModel:
    """The model description read from one .osim file (bodies include ground, mass 0).

    ``couplers``: the CoordinateCouplerConstraints, in file order (read with
    ``urdf_skeleton=False`` only); ``unread_constraints``: (class, name) of every constraint of
    the ConstraintSet not read — all of them by default, the disabled ones of other classes
    with ``urdf_skeleton=False`` — for an import report.
    """

    name: str
    source: str
    version: int
    gravity: np.ndarray
    ground: str
    bodies: tuple[OsimBody, ...]
    joints: tuple[OsimJoint, ...]
    markers: tuple[Marker, ...]
    muscles: tuple[Muscle, ...]
    couplers: tuple[CoordinateCoupler, ...] = ()
    unread_constraints: tuple[tuple[str, str], ...] = ()
    #: (element path, why) of what was read past: parts that do not move the bodies (module docstring)
    skipped: tuple[tuple[str, str], ...] = ()
    #: the PointConstraints (``urdf_skeleton=False`` only), in file order; not enforced here
    point_constraints: tuple[PointConstraint, ...] = ()
    #: the WeldConstraints (``urdf_skeleton=False`` only), in file order; not enforced here
    weld_constraints: tuple[WeldConstraint, ...] = ()
    #: the wrap objects of ground and the bodies (``urdf_skeleton=False`` only), in file order
    wrap_objects: tuple[WrapObject, ...] = ()
    #: the ForceSet's CoordinateActuators (CMC's reserves) and CoordinateLimitForces, file order
    coordinate_actuators: tuple[CoordinateActuator, ...] = ()
    coordinate_limit_forces: tuple[CoordinateLimitForce, ...] = ()
    #: the ForceSet's passive forces (:func:`read_passive_forces`), file order; all but the
    #: SpringGeneralizedForces read with ``urdf_skeleton=False`` only
    ligaments: tuple["Ligament", ...] = ()
    path_springs: tuple["PathSpring", ...] = ()
    spring_generalized_forces: tuple["SpringGeneralizedForce", ...] = ()
    bushing_forces: tuple["BushingForce", ...] = ()
    point_to_point_springs: tuple["PointToPointSpring", ...] = ()

    @property
    def has_body_forces(self) -> bool:
        """True when the model has a force the URDF plant cannot apply (a Ligament, a
        PathSpring, a BushingForce or a PointToPointSpring: they need the general reader's paths
        and frames)."""
        return bool(self.ligaments or self.path_springs or self.bushing_forces or self.point_to_point_springs)

    def body(self, name: str) -> OsimBody:
        """The body called ``name`` (KeyError naming the file otherwise)."""
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(f"{self.source}: no body {name!r}")

    @property
    def coordinates(self) -> tuple[Coordinate, ...]:
        """Every coordinate, in joint order then each joint's CoordinateSet order."""
        return tuple(c for j in self.joints for c in j.coordinates)

    @property
    def coordinate_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.coordinates)

    def wrap_object(self, name: str) -> WrapObject:
        """The wrap object called ``name`` (KeyError naming the file otherwise)."""
        for w in self.wrap_objects:
            if w.name == name:
                return w
        raise KeyError(f"{self.source}: no wrap object {name!r}")


# ---------------------------------------------------------------- small geometry helpers

def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix of ``angle`` (rad) about the unit vector ``axis`` (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def rotation_xyz_body_fixed(angles: np.ndarray) -> np.ndarray:
    """OpenSim's orientation convention: R = Rx(a) Ry(b) Rz(c), body-fixed X-Y-Z."""
    e = np.eye(3)
    return rotation_about(e[0], angles[0]) @ rotation_about(e[1], angles[1]) @ rotation_about(e[2], angles[2])


def homogeneous(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """4×4 homogeneous transform [R p; 0 1]."""
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def joint_frame_transforms(joint: OsimJoint) -> tuple[np.ndarray, np.ndarray]:
    """(X_PF, X_BM): the joint frames in the parent and the child body, 4×4."""
    return (homogeneous(rotation_xyz_body_fixed(joint.parent_orientation), joint.parent_location),
            homogeneous(rotation_xyz_body_fixed(joint.child_orientation), joint.child_location))


_RZ90 = homogeneous(np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), np.zeros(3))


def ellipsoid_transform(radii: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """X_FM (4×4) of Simbody's ``MobilizedBody::Ellipsoid`` with Euler-angle coordinates.

    ``angles`` (3,) rad: R_FM = Rx(a) Ry(b) Rz(c), body-fixed; the M origin is
    ``radii`` (3,) m times M's z axis in F, element by element: a point on the ellipsoid
    (Simbody's choice, not the point where the surface normal is Mz).
    """
    rot = rotation_xyz_body_fixed(angles)
    return homogeneous(rot, np.asarray(radii, dtype=float) * rot[:, 2])


def scapulothoracic_transform(radii: np.ndarray, winging_origin: np.ndarray, winging_direction: float,
                              q: np.ndarray) -> np.ndarray:
    """X_FM (4×4) of OpenSim 4.6's ScapulothoracicJoint at ``q`` (4,) rad = abduction,
    elevation, upward rotation, winging (module docstring)."""
    r = np.asarray(radii, dtype=float)
    ell = _RZ90 @ ellipsoid_transform(np.array([r[1], r[0], r[2]]), q[:3]) @ _RZ90.T
    d = np.array([-math.sin(winging_direction), math.cos(winging_direction), 0.0])
    o = np.array([winging_origin[0], winging_origin[1], 0.0])
    wing = rotation_about(d, q[3])
    return ell @ homogeneous(wing, o - wing @ o)


def mobilizer_transform(joint: OsimJoint, values: dict[str, float]) -> np.ndarray:
    """X_FM(q) of the joint for coordinate values ``values`` (module docstring), 4×4."""
    if joint.type in ("EllipsoidJoint", "ScapulothoracicJoint"):
        q = np.array([values[c.name] for c in joint.coordinates], dtype=float)
        pm = joint.parameters
        if joint.type == "EllipsoidJoint":
            return ellipsoid_transform(pm["radii"], q)
        return scapulothoracic_transform(pm["radii"], pm["winging_origin"], float(pm["winging_direction"][0]), q)
    rot = np.eye(3)
    p = np.zeros(3)
    for ax in joint.transform:
        f = ax.displacement(values)
        if ax.kind == "rotation":
            rot = rot @ rotation_about(ax.axis, f)
        else:
            p = p + f * ax.axis / np.linalg.norm(ax.axis)
    return homogeneous(rot, p)


def body_transforms(model: OsimModel, values: dict[str, float] | None = None) -> dict[str, np.ndarray]:
    """X_GB (4×4) of every body at coordinate ``values`` (defaults where missing), by the
    OpenSim kinematics of the module docstring; numpy only, an independent check of the URDF."""
    q = {c.name: c.default_value for c in model.coordinates}
    q.update(values or {})
    out = {model.ground: np.eye(4)}
    pending = list(model.joints)
    while pending:
        progressed = False
        for j in list(pending):
            if j.parent_body in out:
                x_pf, x_bm = joint_frame_transforms(j)
                out[j.child_body] = out[j.parent_body] @ x_pf @ mobilizer_transform(j, q) @ np.linalg.inv(x_bm)
                pending.remove(j)
                progressed = True
        if not progressed:
            raise OsimError(f"{model.source}: joints {[j.name for j in pending]} are not connected to ground")
    return out


def _rotations_about(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """:func:`rotation_about` for many angles (n,) rad: (n, 3, 3)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    t = np.asarray(angles, dtype=float)[:, None, None]
    return np.eye(3) + np.sin(t) * k + (1.0 - np.cos(t)) * (k @ k)


def _homogeneous_many(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    t = np.zeros(rotation.shape[:-2] + (4, 4))
    t[..., :3, :3], t[..., :3, 3], t[..., 3, 3] = rotation, translation, 1.0
    return t


def _ellipsoid_transforms(radii: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """:func:`ellipsoid_transform` at angles (n, 3): (n, 4, 4)."""
    e = np.eye(3)
    rot = _rotations_about(e[0], angles[:, 0]) @ _rotations_about(e[1], angles[:, 1]) @ _rotations_about(e[2], angles[:, 2])
    return _homogeneous_many(rot, np.asarray(radii, dtype=float) * rot[:, :, 2])


def mobilizer_transforms(joint: OsimJoint, values: dict[str, np.ndarray], n: int) -> np.ndarray:
    """:func:`mobilizer_transform` at ``n`` poses at once: ``values`` maps each coordinate of
    the joint to (n,) values; (n, 4, 4). The same kinematics (module docstring), vectorised
    over poses; ``test_osim_paths.py`` checks it against :func:`body_transforms`."""
    if joint.type in ("EllipsoidJoint", "ScapulothoracicJoint"):
        q = np.stack([np.broadcast_to(values[c.name], (n,)) for c in joint.coordinates], axis=1).astype(float)
        pm = joint.parameters
        if joint.type == "EllipsoidJoint":
            return _ellipsoid_transforms(pm["radii"], q)
        r = np.asarray(pm["radii"], dtype=float)
        ell = _RZ90 @ _ellipsoid_transforms(np.array([r[1], r[0], r[2]]), q[:, :3]) @ _RZ90.T
        wd = float(pm["winging_direction"][0])
        d = np.array([-math.sin(wd), math.cos(wd), 0.0])
        o = np.array([pm["winging_origin"][0], pm["winging_origin"][1], 0.0])
        wing = _rotations_about(d, q[:, 3])
        return ell @ _homogeneous_many(wing, o - wing @ o)
    rot = np.broadcast_to(np.eye(3), (n, 3, 3))
    p = np.zeros((n, 3))
    for ax in joint.transform:
        if ax.coordinate is None:
            f = np.full(n, ax.offset)
        elif ax.is_linear:
            f = ax.offset + ax.slope * np.broadcast_to(values[ax.coordinate], (n,))
        else:
            f = np.asarray(ax.function.value(np.broadcast_to(values[ax.coordinate], (n,)).astype(float)), dtype=float)
        if ax.kind == "rotation":
            rot = rot @ _rotations_about(ax.axis, f)
        else:
            p = p + f[:, None] * (ax.axis / np.linalg.norm(ax.axis))
    return _homogeneous_many(rot, p)


def body_transforms_many(model: OsimModel, q: np.ndarray) -> dict[str, np.ndarray]:
    """:func:`body_transforms` at many poses: ``q`` (n, n_coords), every coordinate in
    ``model.coordinate_names`` order (rad or m); X_GB (n, 4, 4) of every body. Vectorised over
    poses (``body_transforms`` takes ~2 ms a pose on the TSM); the same kinematics."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n = q.shape[0]
    names = model.coordinate_names
    if q.shape[1] != len(names):
        raise OsimError(f"{model.source}: q has {q.shape[1]} columns, the model {len(names)} coordinates")
    values = {c: q[:, i] for i, c in enumerate(names)}
    out = {model.ground: np.broadcast_to(np.eye(4), (n, 4, 4))}
    pending = list(model.joints)
    while pending:
        progressed = False
        for j in list(pending):
            if j.parent_body in out:
                x_pf, x_bm = joint_frame_transforms(j)
                out[j.child_body] = out[j.parent_body] @ x_pf @ mobilizer_transforms(j, values, n) @ np.linalg.inv(x_bm)
                pending.remove(j)
                progressed = True
        if not progressed:
            raise OsimError(f"{model.source}: joints {[j.name for j in pending]} are not connected to ground")
    return out


def path_point_location(model: OsimModel, point: PathPoint, values: dict[str, float] | None = None) -> np.ndarray:
    """The path point's location in its body (m) at coordinate ``values`` (defaults where
    missing). A MovingPathPoint's coordinate is clamped to its range first, as OpenSim 4.6's
    ``MovingPathPoint::getLocation`` does; any other point: its ``location``."""
    if point.functions is None or point.coordinate is None:
        return point.location_at(0.0)
    coord = next((c for c in model.coordinates if c.name == point.coordinate), None)
    if coord is None:
        raise OsimError(f"{model.source}: path point {point.name!r}: no coordinate {point.coordinate!r}")
    q = (values or {}).get(coord.name, coord.default_value)
    return point.location_at(min(max(q, coord.range[0]), coord.range[1]))


def path_point_locations(model: OsimModel, point: PathPoint, q: np.ndarray) -> np.ndarray:
    """:func:`path_point_location` at many poses: ``q`` (n, n_coords) every coordinate in
    model order; (n, 3) m in the point's body (a MovingPathPoint's coordinate clamped to its
    range, its functions evaluated on the column at once)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if point.functions is None or point.coordinate is None:
        return np.broadcast_to(point.location_at(0.0), (q.shape[0], 3))
    names = model.coordinate_names
    if point.coordinate not in names:
        raise OsimError(f"{model.source}: path point {point.name!r}: no coordinate {point.coordinate!r}")
    coord = model.coordinates[names.index(point.coordinate)]
    x = np.clip(q[:, names.index(point.coordinate)], coord.range[0], coord.range[1])
    return np.stack([np.asarray(f.value(x), dtype=float) for f in point.functions], axis=1)


def point_constraint_gap(model: OsimModel, constraint: PointConstraint,
                         values: dict[str, float] | None = None) -> np.ndarray:
    """p₂ − p₁ (m, in ground) of a PointConstraint at coordinate ``values`` (defaults where
    missing): zero where the pose closes it (open-chain kinematics, :func:`body_transforms`)."""
    x = body_transforms(model, values)
    p1 = x[constraint.body_1][:3, :3] @ constraint.location_1 + x[constraint.body_1][:3, 3]
    p2 = x[constraint.body_2][:3, :3] @ constraint.location_2 + x[constraint.body_2][:3, 3]
    return p2 - p1


# ---------------------------------------------------------------- coupled coordinates

class CouplingJacobian(NamedTuple):
    """∂q/∂q_free of a model's coordinates: ``matrix`` (len(rows), len(columns)), ``rows`` every
    coordinate (model order), ``columns`` the free ones (not the dependent coordinate of an
    enforced coupler; model order). A free coordinate's row is its unit vector."""

    rows: tuple[str, ...]
    columns: tuple[str, ...]
    matrix: np.ndarray


def _coupler_where(c: CoordinateCoupler) -> str:
    return f"ConstraintSet/CoordinateCouplerConstraint {c.name!r}"


def coupler_order(model: OsimModel) -> tuple[CoordinateCoupler, ...]:
    """The enforced couplers of ``model`` in dependency order (a coupler after those that set
    its independent coordinate).

    Raises
    ------
    OsimError
        Two enforced couplers set the same dependent coordinate, or couplers form a cycle (the
        message names the constraints of the cycle, in order).
    """
    enforced = [c for c in model.couplers if c.enforced]
    by_dependent: dict[str, CoordinateCoupler] = {}
    for c in enforced:
        if c.dependent in by_dependent:
            raise _err(model.source, _coupler_where(c),
                       f"coordinate {c.dependent!r} is already the dependent coordinate of "
                       f"CoordinateCouplerConstraint {by_dependent[c.dependent].name!r}: one coupler per "
                       "dependent coordinate")
        by_dependent[c.dependent] = c
    done: set[str] = set()            # dependents already set
    order: list[CoordinateCoupler] = []
    pending = list(enforced)
    while pending:
        ready = [c for c in pending if all(i not in by_dependent or i in done for i in c.independent)][:1]
        if not ready:
            start, seen = pending[0], []
            c = start
            while c not in seen:                     # walk back through the producers to the loop
                seen.append(c)
                c = by_dependent[next(i for i in c.independent if i in by_dependent and i not in done)]
            cycle = seen[seen.index(c):][::-1]
            first = min(range(len(cycle)), key=lambda k: enforced.index(cycle[k]))     # from the first in the file
            cycle = cycle[first:] + cycle[:first]
            raise OsimError(f"{model.source}: ConstraintSet: CoordinateCouplerConstraints "
                            f"{[k.name for k in cycle]} form a cycle ("
                            + " -> ".join([k.independent[0] for k in cycle] + [cycle[-1].dependent])
                            + "): no coordinate of it is independent")
        for c in ready:
            order.append(c)
            done.add(c.dependent)
            pending.remove(c)
    return tuple(order)


def free_coordinates(model: OsimModel) -> tuple[str, ...]:
    """The coordinates not set by an enforced coupler (model order): those a plant integrates."""
    dependent = {c.dependent for c in model.couplers if c.enforced}
    return tuple(n for n in model.coordinate_names if n not in dependent)


def _coupled_start(model: OsimModel, values: dict[str, float] | None) -> tuple[dict[str, float], tuple]:
    order = coupler_order(model)
    by_dependent = {c.dependent: c for c in order}
    names = set(model.coordinate_names)
    q = {c.name: c.default_value for c in model.coordinates}
    for k, v in (values or {}).items():
        if k not in names:
            raise OsimError(f"{model.source}: no coordinate {k!r} (coordinates: {list(model.coordinate_names)})")
        if k in by_dependent:
            raise _err(model.source, _coupler_where(by_dependent[k]),
                       f"coordinate {k!r} is dependent: its value comes from the coupling, do not give it")
        q[k] = float(v)
    for c in model.coordinates:
        if c.locked and c.name in (values or {}) and q[c.name] != c.default_value:
            raise OsimError(f"{model.source}: coordinate {c.name!r} is locked at its default_value "
                            f"{c.default_value!r}: it cannot take {q[c.name]!r}")
        if c.clamped and c.name not in by_dependent:      # OpenSim's assembly holds it in its range
            q[c.name] = min(max(q[c.name], c.range[0]), c.range[1])
    locked = {c.name for c in model.coordinates if c.locked}
    for c in order:
        if c.dependent in locked:
            raise _err(model.source, _coupler_where(c),
                       f"dependent coordinate {c.dependent!r} is locked: the coupling and the lock both set it")
    return q, order


def _check_clamped(model: OsimModel, q: dict[str, float], order: tuple[CoordinateCoupler, ...]) -> None:
    """Refuse a clamped dependent coordinate the coupling puts outside its range."""
    coords = {c.name: c for c in model.coordinates}
    for c in order:
        k = coords[c.dependent]
        if k.clamped and not k.range[0] <= q[k.name] <= k.range[1]:
            raise _err(model.source, _coupler_where(c),
                       f"the coupling gives {q[k.name]!r} to coordinate {k.name!r}, clamped to {list(k.range)}: "
                       "OpenSim cannot assemble that pose (it moves the free coordinates instead)")


def coupled_values(model: OsimModel, values: dict[str, float] | None = None) -> dict[str, float]:
    """Every coordinate's value (rad or m) with each enforced coupler's dependent coordinate
    set from its independent one, chains in dependency order (what OpenSim's ``assemble``
    converges to when the free coordinates hold their values).

    ``values``: free coordinates (missing ones take their ``default_value``); a clamped free
    coordinate outside its range is held at the range's end, as OpenSim's assembly holds it.
    Raises :class:`OsimError` for a name that is no coordinate, a dependent coordinate given, a
    locked coordinate given another value than its ``default_value`` (OpenSim keeps a locked
    coordinate's value), a locked dependent coordinate, a clamped dependent coordinate the
    coupling puts outside its range (OpenSim's assembly fails, relaxes the constraints and
    returns moved free coordinates and a pose that violates the coupler), and for what :func:`coupler_order` refuses.
    """
    q, order = _coupled_start(model, values)
    for c in order:
        q[c.dependent] = c.value(q)
    _check_clamped(model, q, order)
    return q


def coupling_jacobian(model: OsimModel, values: dict[str, float] | None = None) -> CouplingJacobian:
    """∂q/∂q_free at the free coordinate ``values`` (as :func:`coupled_values`), by the chain
    rule through each coupler's derivative (scale · f').

    Jᵀ r (r the moment arms about every coordinate taken as if it were free, −∂L/∂q_k) is
    −∂L/∂q_free along the coupling; it is what OpenSim's ``computeMomentArm`` gives when every
    coupler has one independent coordinate (in general see :func:`moment_arm_coupling`).
    """
    q, order = _coupled_start(model, values)       # (clamped free coordinates held in range)
    rows, cols = model.coordinate_names, free_coordinates(model)
    grad = {n: np.eye(len(cols))[cols.index(n)] for n in cols}
    for c in order:
        q[c.dependent] = c.value(q)
        grad[c.dependent] = sum(g * grad[n] for g, n in zip(c.gradient(q), c.independent))
    _check_clamped(model, q, order)
    return CouplingJacobian(rows, cols, np.array([grad[n] for n in rows]).reshape(len(rows), len(cols)))


def moment_arm_coupling(model: OsimModel, coordinate: str, values: dict[str, float] | None = None) -> np.ndarray:
    """The speeds (n,), model coordinate order, with which OpenSim's ``computeMomentArm`` about
    ``coordinate`` weighs the moment arms about every coordinate (``MomentArmSolver::
    computeCouplingVector``; ``coordinate`` free or dependent): the unit speed of ``coordinate`` projected (least squares, unit
    weights: Simbody's ``projectU``) onto the speeds the enforced couplers allow, divided by the
    speed of ``coordinate`` that remains. OpenSim's moment arm is then u·r, r the moment arms
    about every coordinate taken as if it were free (−∂L/∂q_k).

    With couplers of one independent coordinate, u of a free coordinate is its column of
    :func:`coupling_jacobian` (the others stay still). A coupler of several independent
    coordinates moves the other independent ones too: OpenSim's moment arm about one of them
    includes the others' motion. (Locked coordinates other than ``coordinate``, whose speed
    OpenSim holds at zero, are not modelled here.)
    """
    jac = coupling_jacobian(model, values)
    if coordinate not in jac.rows:
        raise OsimError(f"{model.source}: no coordinate {coordinate!r} (coordinates: {list(jac.rows)})")
    k = jac.rows.index(coordinate)
    j = jac.matrix
    u = j @ np.linalg.solve(j.T @ j, j[k])
    if not abs(u[k]) > 1e-12:
        raise OsimError(f"{model.source}: coordinate {coordinate!r} cannot move under the couplers at this pose "
                        f"(its projected speed is {u[k]:.3g})")
    return u / u[k]


# ---------------------------------------------------------------- XML reading

def _err(source: str, element: str, message: str) -> OsimError:
    return OsimError(f"{source}: {element}: {message}")


def _floats(text: str | None, n: int, source: str, where: str) -> np.ndarray:
    try:
        v = np.array([float(s) for s in (text or "").split()], dtype=float)
    except ValueError:
        raise _err(source, where, f"not numbers: {text!r}") from None
    if v.size != n:
        raise _err(source, where, f"expected {n} numbers, got {text!r}")
    return v


def _float(elem: ET.Element, tag: str, source: str, where: str, default: float | None = None) -> float:
    t = elem.findtext(tag)
    if t is None or not t.strip():
        if default is not None:
            return default
        raise _err(source, where, f"missing <{tag}>")
    return float(_floats(t, 1, source, f"{where}/{tag}")[0])


def _bool(elem: ET.Element, tag: str) -> bool:
    return (elem.findtext(tag) or "false").strip().lower() == "true"


def _objects(parent: ET.Element | None) -> list[ET.Element]:
    if parent is None:
        return []
    objs = parent.find("objects")
    return list(objs) if objs is not None else []


def _socket_body(path: str) -> str:
    """'/bodyset/r_humerus' → 'r_humerus'; '/ground' → 'ground'; 'base' → 'base'."""
    return path.strip().rstrip("/").split("/")[-1]


def _inertia_matrix(ixx: float, iyy: float, izz: float, ixy: float, ixz: float, iyz: float) -> np.ndarray:
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def _read_body(b: ET.Element, version: int, source: str) -> OsimBody:
    name = b.get("name", "")
    where = f"Body {name!r}"
    mass = _float(b, "mass", source, where)
    com = _floats(b.findtext("mass_center"), 3, source, f"{where}/mass_center")
    if b.find("inertia") is not None:
        i6 = _floats(b.findtext("inertia"), 6, source, f"{where}/inertia")
    else:
        i6 = np.array([_float(b, f"inertia_{k}", source, where, 0.0)
                       for k in ("xx", "yy", "zz", "xy", "xz", "yz")])
    return OsimBody(name, mass, com, _inertia_matrix(*i6))


OPENSIM_DEFAULT_RANGE = (-10.0, 10.0)    #: OpenSim 4.6's Coordinate range when the file states none


def _read_coordinate(c: ET.Element, source: str, where: str, urdf_skeleton: bool = True) -> Coordinate:
    name = c.get("name", "")
    w = f"{where}/Coordinate {name!r}"
    motion = (c.findtext("motion_type") or "rotational").strip()
    if urdf_skeleton:                     # as the URDF reader always has
        rng = _floats(c.findtext("range"), 2, source, f"{w}/range")
        return Coordinate(name, _float(c, "default_value", source, where, 0.0), (float(rng[0]), float(rng[1])),
                          _bool(c, "clamped"), _bool(c, "locked"), motion)
    rng = OPENSIM_DEFAULT_RANGE if c.find("range") is None else _floats(c.findtext("range"), 2, source, f"{w}/range")
    if not np.all(np.isfinite(rng)) or rng[0] > rng[1]:
        raise _err(source, f"{w}/range", f"expected finite lower <= upper, got {c.findtext('range')!r}")
    default = _float(c, "default_value", source, w, 0.0)
    if not math.isfinite(default):
        raise _err(source, f"{w}/default_value", f"not finite: {default}")
    if _strict_bool(c, "prescribed", source, w, False) and function_element(c, "prescribed_function") is not None:
        # (OpenSim ignores prescribed = true without a prescribed_function)
        raise _err(source, f"{w}/prescribed", "a coordinate prescribed by a function of time is not supported")
    return Coordinate(name, default, (float(rng[0]), float(rng[1])), _strict_bool(c, "clamped", source, w, False),
                      _strict_bool(c, "locked", source, w, False), motion,
                      _strict_bool(c, "is_free_to_satisfy_constraints", source, w, False))


def _function_of(axis_elem: ET.Element) -> ET.Element | None:
    """OpenSim 3: <function><LinearFunction>…; OpenSim 4: <LinearFunction name="function">."""
    return function_element(axis_elem, "function")


_UNSUPPORTED_FUNCTION = "unsupported function: only a LinearFunction of one coordinate (slope ±1) is supported"


def _motion_type(coordinate: str, transform: tuple[TransformAxis, ...]) -> str:
    """OpenSim 4.6's motion type of a CustomJoint coordinate (``CustomJoint::constructCoordinates``):
    the last axis it drives through a LinearFunction of slope ±1 decides ("rotational" for
    rotation1..3, "translational" for translation1..3); driving only other functions, "coupled"."""
    mt = None
    for ax in transform:
        if ax.coordinate != coordinate:
            continue
        if isinstance(ax.function, LinearFunction) and ax.function.slope in (1.0, -1.0):
            mt = "rotational" if ax.kind == "rotation" else "translational"
        elif mt is None:
            mt = "coupled"
    return mt or "undefined"


def _axis_function(fn: ET.Element, source: str, where: str) -> OsimFunction:
    """The function element ``fn`` of a TransformAxis (errors as :class:`OsimError`)."""
    try:
        return parse_function(fn, source, where)
    except OsimFunctionError as exc:
        raise OsimError(str(exc)) from None


def _argument_free(f: OsimFunction) -> bool:
    """A Constant, or a MultiplierFunction of one (nested): OpenSim's ``calcValue`` of such a
    function reads no argument, so a coordinate-free axis may hold it (Simbody's FunctionBased
    mobilizer calls it with an empty argument vector)."""
    if isinstance(f, MultiplierFunction):
        return _argument_free(f.function)
    return isinstance(f, Constant)


def _urdf_axis_check(source: str, w: str, ax: TransformAxis) -> None:
    """Refuse an axis the URDF skeleton cannot hold (``w`` = the axis's path in the file)."""
    if ax.coordinate is None:
        return
    if ax.function is not None and not isinstance(ax.function, LinearFunction):   # None: built by hand
        raise _err(source, f"{w}/{ax.function.tag}", _UNSUPPORTED_FUNCTION)
    if abs(abs(ax.slope) - 1.0) > 1e-12:
        raise _err(source, f"{w}/LinearFunction", f"slope {ax.slope}: only ±1 maps onto a URDF revolute joint")
    if ax.kind == "translation":
        raise _err(source, w, f"translation driven by coordinate {ax.coordinate!r}: only rotations may be "
                              "coordinate-driven")


def _urdf_joint_check(source: str, where: str, joint: OsimJoint) -> None:
    """Refuse a joint's coordinates the URDF skeleton cannot hold (after its axes' checks)."""
    if joint.type == "CustomJoint":
        used = [a.coordinate for a in joint.transform if a.coordinate]
        for c in joint.coordinates:
            if used.count(c.name) != 1:
                raise _err(source, f"{where}/Coordinate {c.name!r}",
                           f"drives {used.count(c.name)} transform axes: exactly one is supported")
    for c in joint.coordinates:
        if c.motion_type != "rotational":
            raise _err(source, f"{where}/Coordinate {c.name!r}", f"motion_type {c.motion_type}: only rotational")


def require_urdf_skeleton(model: OsimModel) -> None:
    """Raise :class:`OsimError` (the messages ``parse_osim`` gives by default) if a joint of
    ``model`` has an axis or coordinate the URDF skeleton cannot hold, or an enforced coupler
    sets a coordinate (module docstring)."""
    for j in model.joints:
        where = f"{j.type} {j.name!r}"
        if j.type not in SUPPORTED_JOINTS:
            raise _err(model.source, where, _unsupported_joint(j.type, SUPPORTED_JOINTS))
        if j.type == "CustomJoint":
            for ax in j.transform:
                _urdf_axis_check(model.source, f"{where}/SpatialTransform/TransformAxis {ax.name!r}", ax)
        _urdf_joint_check(model.source, where, j)
    for c in model.couplers:
        if c.enforced:
            raise _err(model.source, _coupler_where(c), f"coordinate {c.dependent!r} is coupled to "
                                                        f"{list(c.independent)}: the URDF skeleton has no coupled "
                                                        "coordinates")


def _read_transform_axis(ta: ET.Element, source: str, where: str, coord_names: set[str],
                         urdf_skeleton: bool = True) -> TransformAxis:
    name = ta.get("name", "")
    w = f"{where}/TransformAxis {name!r}"
    kind = "rotation" if name.startswith("rotation") else "translation" if name.startswith("translation") else None
    if kind is None:
        raise _err(source, w, "name must be rotation1..3 or translation1..3")
    axis = _floats(ta.findtext("axis"), 3, source, f"{w}/axis")
    coords = (ta.findtext("coordinates") or "").split()
    fn = _function_of(ta)
    if len(coords) > 1:
        raise _err(source, w, f"driven by {len(coords)} coordinates {coords}: only one is supported")
    if not coords:
        if fn is None:
            return TransformAxis(name, kind, axis, None, 0.0, 0.0, Constant(0.0))
        if fn.tag != "Constant":
            if urdf_skeleton:
                raise _err(source, f"{w}/{fn.tag}", "an axis without a coordinate must be a Constant")
            f = _axis_function(fn, source, w)
            if not _argument_free(f):
                raise _err(source, f"{w}/{fn.tag}", "an axis without a coordinate must be a Constant, or a "
                                                    "MultiplierFunction of one (OpenSim evaluates it with no "
                                                    "argument)")
            return TransformAxis(name, kind, axis, None, 0.0, float(f.value(0.0)), f)
        value = _float(fn, "value", source, f"{w}/Constant")
        return TransformAxis(name, kind, axis, None, 0.0, value, Constant(value))
    if coords[0] not in coord_names:
        raise _err(source, w, f"coordinate {coords[0]!r} is not one of the joint's {sorted(coord_names)}")
    if fn is None or fn.tag != "LinearFunction":
        if urdf_skeleton:
            raise _err(source, f"{w}/{'no function' if fn is None else fn.tag}", _UNSUPPORTED_FUNCTION)
        if fn is None:
            raise _err(source, w, f"coordinate {coords[0]!r} drives no function (missing <function>)")
        return TransformAxis(name, kind, axis, coords[0], math.nan, math.nan, _axis_function(fn, source, w))
    slope, offset = _floats(fn.findtext("coefficients"), 2, source, f"{w}/LinearFunction/coefficients")
    ax = TransformAxis(name, kind, axis, coords[0], float(slope), float(offset),
                       LinearFunction(float(slope), float(offset)))
    if urdf_skeleton:
        _urdf_axis_check(source, w, ax)
    return ax


def _offset_frames(j: ET.Element) -> dict[str, tuple[str, ET.Element]]:
    out = {}
    frames = j.find("frames")
    for f in list(frames) if frames is not None else []:
        out[f.get("name", "")] = (f.tag, f)
    return out


def _resolve_frame_v4(j: ET.Element, socket: str, source: str, where: str, bodies: set[str]):
    """(body, location, orientation) of the frame a joint socket names (OpenSim 4)."""
    ref = (j.findtext(socket) or "").strip()
    if not ref:
        raise _err(source, where, f"missing <{socket}>")
    frames = _offset_frames(j)
    key = _socket_body(ref)
    if key in frames and not ref.startswith("/bodyset") and ref not in ("/ground",):
        tag, f = frames[key]
        if tag != "PhysicalOffsetFrame":
            raise _err(source, f"{where}/{tag} {key!r}", "only PhysicalOffsetFrame frames are supported")
        body = _socket_body(f.findtext("socket_parent") or "")
        if body not in bodies:
            raise _err(source, f"{where}/PhysicalOffsetFrame {key!r}",
                       f"socket_parent {f.findtext('socket_parent')!r} is not a body or ground "
                       "(offset frames on offset frames are not supported)")
        return (body, _floats(f.findtext("translation"), 3, source, f"{where}/{key}/translation"),
                _floats(f.findtext("orientation"), 3, source, f"{where}/{key}/orientation"))
    if key in bodies:
        return key, np.zeros(3), np.zeros(3)
    raise _err(source, where, f"{socket} {ref!r} names neither a frame of the joint nor a body")


def _unsupported_joint(tag: str, supported: tuple[str, ...]) -> str:
    return f"unsupported joint type {tag} (supported: {', '.join(supported)})"


def _unit_axis(name: str, kind: str, axis: int, coordinate: str) -> TransformAxis:
    return TransformAxis(name, kind, np.eye(3)[axis], coordinate, 1.0, 0.0, LinearFunction(1.0, 0.0))


def _mobilizer_axes(tag: str, names: list[str]) -> tuple[TransformAxis, ...]:
    """The CustomJoint axes equal to the mobilizer of a SliderJoint (translation along F's x),
    UniversalJoint (Rx Ry), BallJoint and GimbalJoint (Rx Ry Rz), FreeJoint (Rx Ry Rz, then p
    in F) or PlanarJoint (Rz, then p = (x, y, 0) in F); none for
    an EllipsoidJoint or a ScapulothoracicJoint (not axes: :func:`mobilizer_transform`)."""
    if tag in ("EllipsoidJoint", "ScapulothoracicJoint"):
        return ()
    if tag == "SliderJoint":
        return (_unit_axis("translation1", "translation", 0, names[0]),)
    if tag == "PlanarJoint":
        return (_unit_axis("rotation1", "rotation", 2, names[0]), _unit_axis("translation1", "translation", 0, names[1]),
                _unit_axis("translation2", "translation", 1, names[2]))
    rot = tuple(_unit_axis(f"rotation{k + 1}", "rotation", k, names[k]) for k in range(min(3, len(names))))
    if tag == "FreeJoint":
        return rot + tuple(_unit_axis(f"translation{k + 1}", "translation", k, names[3 + k]) for k in range(3))
    return rot


def _positive(elem: ET.Element, tag: str, n: int, source: str, where: str) -> np.ndarray:
    """Property ``tag`` of ``n`` positive finite numbers (radii, m); required."""
    if elem.find(tag) is None:
        raise _err(source, where, f"missing <{tag}>")
    v = _floats(elem.findtext(tag), n, source, f"{where}/{tag}")
    if not np.all(np.isfinite(v)) or np.any(v <= 0.0):
        raise _err(source, f"{where}/{tag}", f"the radii must be positive and finite, got {v.tolist()}")
    return v


def _finite(elem: ET.Element, tag: str, n: int, source: str, where: str) -> np.ndarray:
    """Property ``tag`` of ``n`` numbers; OpenSim's default 0 when the file omits it."""
    if elem.find(tag) is None:
        return np.zeros(n)
    v = _floats(elem.findtext(tag), n, source, f"{where}/{tag}")
    if not np.all(np.isfinite(v)):
        raise _err(source, f"{where}/{tag}", f"not finite: {v.tolist()}")
    return v


def _mobilizer_parameters(j: ET.Element, source: str, where: str) -> dict[str, np.ndarray]:
    """``OsimJoint.parameters`` of joint element ``j`` (``where``: its path in the file)."""
    if j.tag == "EllipsoidJoint":
        return {"radii": _positive(j, "radii_x_y_z", 3, source, where)}
    if j.tag == "ScapulothoracicJoint":
        return {"radii": _positive(j, "thoracic_ellipsoid_radii_x_y_z", 3, source, where),
                "winging_origin": _finite(j, "scapula_winging_axis_origin", 2, source, where),
                "winging_direction": _finite(j, "scapula_winging_axis_direction", 1, source, where)}
    return {}


def _read_joint(j: ET.Element, version: int, source: str, child: str | None, bodies: set[str],
                urdf_skeleton: bool = True) -> OsimJoint:
    name = j.get("name", "")
    where = f"{j.tag} {name!r}"
    supported = SUPPORTED_JOINTS if urdf_skeleton else GENERAL_JOINTS
    if j.tag not in supported:
        raise _err(source, where, _unsupported_joint(j.tag, supported))
    if _bool(j, "reverse"):
        raise _err(source, where, "reverse = true is not supported")
    if version < 40000:
        parent = (j.findtext("parent_body") or "").strip()
        if parent not in bodies:
            raise _err(source, where, f"parent_body {parent!r} is not a body")
        p_loc = _floats(j.findtext("location_in_parent") or "0 0 0", 3, source, f"{where}/location_in_parent")
        p_ori = _floats(j.findtext("orientation_in_parent") or "0 0 0", 3, source, f"{where}/orientation_in_parent")
        c_loc = _floats(j.findtext("location") or "0 0 0", 3, source, f"{where}/location")
        c_ori = _floats(j.findtext("orientation") or "0 0 0", 3, source, f"{where}/orientation")
        coord_elems = _objects(j.find("CoordinateSet"))
    else:
        parent, p_loc, p_ori = _resolve_frame_v4(j, "socket_parent_frame", source, where, bodies)
        child, c_loc, c_ori = _resolve_frame_v4(j, "socket_child_frame", source, where, bodies)
        ce = j.find("coordinates")
        coord_elems = list(ce) if ce is not None else []
    coords = tuple(_read_coordinate(c, source, where, urdf_skeleton) for c in coord_elems)
    names = {c.name for c in coords}
    parameters: dict[str, np.ndarray] = {}
    if j.tag in MOBILIZER_COORDINATES:
        motion = MOBILIZER_COORDINATES[j.tag]
        if len(coords) != len(motion):
            raise _err(source, where, f"a {j.tag} has {len(motion)} coordinates, got {len(coords)}")
        parameters = _mobilizer_parameters(j, source, where)
        transform = _mobilizer_axes(j.tag, [c.name for c in coords])
        coords = tuple(replace(c, motion_type=m) for c, m in zip(coords, motion))
    elif j.tag == "WeldJoint":
        if coords:
            raise _err(source, where, "a WeldJoint has no coordinates")
        transform: tuple[TransformAxis, ...] = ()
    elif j.tag == "PinJoint":
        if len(coords) != 1:
            raise _err(source, where, f"a PinJoint has one coordinate, got {len(coords)}")
        transform = (TransformAxis("rotation1", "rotation", np.array([0.0, 0.0, 1.0]), coords[0].name, 1.0, 0.0,
                                   LinearFunction(1.0, 0.0)),)
    else:
        st = j.find("SpatialTransform")
        if st is None:
            raise _err(source, where, "missing <SpatialTransform>")
        transform = tuple(_read_transform_axis(ta, source, f"{where}/SpatialTransform", names, urdf_skeleton)
                          for ta in st.findall("TransformAxis"))
    if not urdf_skeleton and j.tag not in MOBILIZER_COORDINATES:
        # OpenSim 4 derives the motion types from the axes (an OpenSim 3 <motion_type> is not used)
        used = [a.coordinate for a in transform if a.coordinate]
        for c in coords:
            if c.name not in used:
                raise _err(source, f"{where}/Coordinate {c.name!r}", "drives no transform axis")
        coords = tuple(replace(c, motion_type=_motion_type(c.name, transform)) for c in coords)
    joint = OsimJoint(name, j.tag, parent, child, p_loc, p_ori, c_loc, c_ori, coords, transform, parameters)
    if urdf_skeleton:
        _urdf_joint_check(source, where, joint)
    if child not in bodies:
        raise _err(source, where, f"child body {child!r} is not a body")
    return joint


def _read_moving_point(p: ET.Element, source: str, w: str, body: str) -> PathPoint:
    """A MovingPathPoint (OpenSim 4.6 ``MovingPathPoint``): ``x_location``, ``y_location``,
    ``z_location`` functions (OpenSim's default: Constant 0) of the coordinates its sockets
    ``x/y/z_coordinate`` name (OpenSim 3: ``x_coordinate`` …), which must be the same one or
    all absent, as OpenSim requires."""
    coords = []
    for a in "xyz":
        c = (p.findtext(f"socket_{a}_coordinate") or p.findtext(f"{a}_coordinate") or "").strip()
        coords.append(_socket_body(c) if c else None)
    if len(set(coords)) != 1:
        raise _err(source, w, f"x, y and z location depend on coordinates {coords}: OpenSim requires one "
                              "coordinate for all three")
    functions = []
    for a in "xyz":
        fe = function_element(p, f"{a}_location")
        if fe is None:
            if p.find(f"{a}_location") is not None:
                raise _err(source, f"{w}/{a}_location", "no function in it")
            functions.append(Constant(0.0))
            continue
        try:
            functions.append(parse_function(fe, source, f"{w}/{a}_location"))
        except OsimFunctionError as exc:
            raise OsimError(str(exc)) from None
    return PathPoint(p.get("name", ""), body, np.full(3, np.nan), p.tag, coords[0], None, tuple(functions))


def _read_path_point(p: ET.Element, version: int, source: str, where: str, urdf_skeleton: bool = True) -> PathPoint:
    name = p.get("name", "")
    w = f"{where}/{p.tag} {name!r}"
    body = _socket_body(p.findtext("socket_parent_frame") or p.findtext("body") or "")
    if p.tag == "MovingPathPoint" and not urdf_skeleton:
        return _read_moving_point(p, source, w, body)
    if p.tag not in ("PathPoint", "ConditionalPathPoint"):
        raise _err(source, w, f"unsupported path point type {p.tag}")
    loc = _floats(p.findtext("location"), 3, source, f"{w}/location")
    if p.tag == "PathPoint":
        return PathPoint(name, body, loc)
    coord = (p.findtext("socket_coordinate") or p.findtext("coordinate") or "").strip()
    rng = _floats(p.findtext("range"), 2, source, f"{w}/range")
    return PathPoint(name, _socket_body(body), loc, p.tag, _socket_body(coord), (float(rng[0]), float(rng[1])))


def _read_geometry_path(m: ET.Element, version: int, source: str, where: str, urdf_skeleton: bool = True
                        ) -> tuple[tuple[PathPoint, ...], tuple[str, ...], tuple[PathWrap, ...]]:
    """(path points, wrap object names, PathWraps) of the ``<GeometryPath>`` of ``m`` (a muscle,
    a Ligament, a PathSpring; ``where`` its element path); the PathWraps only with
    ``urdf_skeleton=False``."""
    gp = m.find("GeometryPath")
    if gp is None:
        raise _err(source, where, "missing <GeometryPath>")
    points = tuple(_read_path_point(p, version, source, f"{where}/GeometryPath", urdf_skeleton)
                   for p in _objects(gp.find("PathPointSet")))
    wraps = tuple((w.findtext("wrap_object") or "").strip() for w in _objects(gp.find("PathWrapSet")))
    path_wraps = () if urdf_skeleton else tuple(_read_path_wrap(w, source, f"{where}/GeometryPath/PathWrapSet")
                                                for w in _objects(gp.find("PathWrapSet")))
    return points, wraps, path_wraps


def _read_muscle(m: ET.Element, version: int, source: str, urdf_skeleton: bool = True) -> Muscle:
    name = m.get("name", "")
    where = f"{m.tag} {name!r}"
    points, wraps, path_wraps = _read_geometry_path(m, version, source, where, urdf_skeleton)
    return Muscle(name, m.tag, _float(m, "max_isometric_force", source, where),
                  _float(m, "optimal_fiber_length", source, where),
                  _float(m, "tendon_slack_length", source, where),
                  _float(m, "pennation_angle_at_optimal", source, where, 0.0), points, wraps,
                  read_muscle_properties(m, source, where), path_wraps=path_wraps)


def _read_path_wrap(w: ET.Element, source: str, where: str) -> PathWrap:
    """A PathWrap (OpenSim 4.6: ``wrap_object``, ``method`` default hybrid, ``range`` default
    −1 −1); the wrap object's existence is checked by :func:`parse_osim`."""
    name = w.get("name", "")
    ww = f"{where}/{w.tag} {name!r}"
    if w.tag != "PathWrap":
        raise _err(source, ww, "unsupported PathWrapSet entry (supported: PathWrap)")
    obj = (w.findtext("wrap_object") or "").strip()
    if not obj:
        raise _err(source, f"{ww}/wrap_object", "names no wrap object")
    method = (w.findtext("method") or "hybrid").strip()
    if method.lower() not in PATH_WRAP_METHODS:
        raise _err(source, f"{ww}/method", f"{method!r}: supported {', '.join(PATH_WRAP_METHODS)}")
    rng = (-1.0, -1.0) if w.find("range") is None else _floats(w.findtext("range"), 2, source, f"{ww}/range")
    if not all(float(r).is_integer() for r in rng):
        raise _err(source, f"{ww}/range", f"expected two integers (path point indices), got {w.findtext('range')!r}")
    return PathWrap(name, obj, method.lower(), (int(rng[0]), int(rng[1])))


def _read_wrap_object(w: ET.Element, body: str, source: str, where: str) -> WrapObject:
    """A wrap object of ``body`` (``where``: its element path; :class:`WrapObject`)."""
    name = w.get("name", "")
    ww = f"{where}/{w.tag} {name!r}"
    if w.tag not in WRAP_CLASSES:
        raise _err(source, ww, f"unsupported wrap object class {w.tag} (supported: {', '.join(WRAP_CLASSES)})")
    quadrant = (w.findtext("quadrant") or "Unassigned").strip()
    if quadrant not in WRAP_QUADRANTS:
        raise _err(source, f"{ww}/quadrant", f"{quadrant!r} is not a quadrant OpenSim accepts "
                                             "(all, x, +x, -x, y, +y, -y, z, +z, -z, either case)")
    dims: dict[str, float | np.ndarray] = {}
    for prop in WRAP_CLASSES[w.tag]:
        n = 3 if prop == "dimensions" else 1
        default = WRAP_DEFAULTS[prop][w.tag]
        v = (np.array(default, dtype=float).reshape(n) if w.find(prop) is None
             else _floats(w.findtext(prop), n, source, f"{ww}/{prop}"))
        if not np.all(np.isfinite(v)) or np.any(v <= 0.0):
            raise _err(source, f"{ww}/{prop}", f"must be positive and finite, got {v.tolist()}")
        dims["radii" if prop == "dimensions" else prop] = v if n == 3 else float(v[0])
    if w.tag == "WrapTorus" and not dims["inner_radius"] < dims["outer_radius"]:
        raise _err(source, ww, f"inner_radius {dims['inner_radius']} must be below outer_radius "
                               f"{dims['outer_radius']}")
    return WrapObject(name, w.tag, body, _finite(w, "translation", 3, source, ww),
                      _finite(w, "xyz_body_rotation", 3, source, ww), WRAP_QUADRANTS[quadrant],
                      _strict_bool(w, "active", source, ww, True), dims)


def _read_wrap_objects(frames: list[ET.Element], source: str) -> tuple[WrapObject, ...]:
    """The wrap objects of ``frames`` (ground and the bodies), in file order; names unique."""
    out: list[WrapObject] = []
    for b in frames:
        bw = f"{b.tag} {b.get('name', '')!r}/WrapObjectSet"
        for w in _objects(b.find("WrapObjectSet")):
            obj = _read_wrap_object(w, b.get("name", ""), source, bw)
            if any(o.name == obj.name for o in out):
                raise _err(source, f"{bw}/{w.tag} {obj.name!r}", "a second wrap object of this name")
            out.append(obj)
    return tuple(out)


_DEFAULT_MAX_PENNATION = math.acos(0.1)        # OpenSim's maximum_pennation_angle default, rad

#: OpenSim 4.6's defaults of the dynamics properties of each muscle class read with their own
#: properties (``Thelen2003Muscle.cpp``, ``Millard2012EquilibriumMuscle.cpp``,
#: ``Millard2012AccelerationMuscle.cpp`` — its activation constants on the
#: ``MuscleFirstOrderActivationDynamicModel`` sub-object —, ``DeGrooteFregly2016Muscle.cpp``;
#: read from default-constructed objects in the side venv). ``Schutte1993Muscle_Deprecated``
#: is mapped to a Millard2012EquilibriumMuscle, as it always was: its ``max_contraction_velocity``
#: and ``damping`` (as ``fiber_damping``) are read, its own activation and curve splines are not.
MUSCLE_PROPERTY_DEFAULTS: dict[str, dict[str, float | bool]] = {
    "Thelen2003Muscle": {
        "max_contraction_velocity": 10.0, "activation_time_constant": 0.015,
        "deactivation_time_constant": 0.05, "minimum_activation": 0.01,
        "ignore_tendon_compliance": False, "ignore_activation_dynamics": False,
        "fiber_damping": 0.0, "default_activation": 0.05,
        "maximum_pennation_angle": _DEFAULT_MAX_PENNATION},
    "Millard2012EquilibriumMuscle": {
        "max_contraction_velocity": 10.0, "activation_time_constant": 0.01,
        "deactivation_time_constant": 0.04, "minimum_activation": 0.01,
        "ignore_tendon_compliance": False, "ignore_activation_dynamics": False,
        "fiber_damping": 0.1, "default_activation": 0.05,
        "maximum_pennation_angle": _DEFAULT_MAX_PENNATION},
    "Millard2012AccelerationMuscle": {
        "max_contraction_velocity": 10.0, "activation_time_constant": 0.01,
        "deactivation_time_constant": 0.04, "minimum_activation": 0.01,
        "ignore_tendon_compliance": False, "ignore_activation_dynamics": False,
        "fiber_damping": 0.01, "default_activation": 0.0,
        "maximum_pennation_angle": _DEFAULT_MAX_PENNATION},
    "DeGrooteFregly2016Muscle": {
        "max_contraction_velocity": 10.0, "activation_time_constant": 0.015,
        "deactivation_time_constant": 0.06, "minimum_activation": 0.0,
        "ignore_tendon_compliance": False, "ignore_activation_dynamics": False,
        "fiber_damping": 0.0, "default_activation": 0.5,
        "maximum_pennation_angle": _DEFAULT_MAX_PENNATION},
}
MUSCLE_PROPERTY_DEFAULTS["Schutte1993Muscle_Deprecated"] = dict(
    MUSCLE_PROPERTY_DEFAULTS["Millard2012EquilibriumMuscle"])

_MILLARD_CURVES: dict[str, float | None] = {
    "ActiveForceLengthCurve/min_norm_active_fiber_length": 0.4441,
    "ActiveForceLengthCurve/transition_norm_fiber_length": 0.73,
    "ActiveForceLengthCurve/max_norm_active_fiber_length": 1.8123,
    "ActiveForceLengthCurve/shallow_ascending_slope": 0.8616,
    "ActiveForceLengthCurve/minimum_value": 0.1,
    "ForceVelocityCurve/concentric_slope_at_vmax": 0.0,
    "ForceVelocityCurve/concentric_slope_near_vmax": 0.25,
    "ForceVelocityCurve/isometric_slope": 5.0,
    "ForceVelocityCurve/eccentric_slope_at_vmax": 0.0,
    "ForceVelocityCurve/eccentric_slope_near_vmax": 0.15,
    "ForceVelocityCurve/max_eccentric_velocity_force_multiplier": 1.4,
    "ForceVelocityCurve/concentric_curviness": 0.6,
    "ForceVelocityCurve/eccentric_curviness": 0.9,
    "FiberForceLengthCurve/strain_at_zero_force": 0.0,
    "FiberForceLengthCurve/strain_at_one_norm_force": 0.7,
    "FiberForceLengthCurve/stiffness_at_low_force": None,
    "FiberForceLengthCurve/stiffness_at_one_norm_force": None,
    "FiberForceLengthCurve/curviness": None,
    "TendonForceLengthCurve/strain_at_one_norm_force": 0.049,
    "TendonForceLengthCurve/stiffness_at_one_norm_force": None,
    "TendonForceLengthCurve/norm_force_at_toe_end": None,
    "TendonForceLengthCurve/curviness": None,
}
#: Per class, OpenSim 4.6's defaults of the curve properties read (``Curve/property`` for the
#: Millard curve objects, the muscle's own property name otherwise); None: an optional
#: property that is empty by default (OpenSim then fits it, see
#: :mod:`muscle_model.millard2012_curves`).
CURVE_PROPERTY_DEFAULTS: dict[str, dict[str, float | bool | str | None]] = {
    "Thelen2003Muscle": {"FmaxTendonStrain": 0.04, "FmaxMuscleStrain": 0.6, "KshapeActive": 0.45,
                         "KshapePassive": 5.0, "Af": 0.25, "Flen": 1.4,
                         "fv_linear_extrap_threshold": 0.95},
    "Millard2012EquilibriumMuscle": _MILLARD_CURVES,
    "Millard2012AccelerationMuscle": _MILLARD_CURVES,
    "Schutte1993Muscle_Deprecated": _MILLARD_CURVES,
    "DeGrooteFregly2016Muscle": {"active_force_width_scale": 1.0,
                                 "passive_fiber_strain_at_one_norm_force": 0.6,
                                 "tendon_strain_at_one_norm_force": 0.049,
                                 "ignore_passive_fiber_force": False,
                                 "tendon_compliance_dynamics_mode": "explicit",
                                 "default_normalized_tendon_force": 0.5,
                                 "activation_dynamics_smoothing": 0.1},
}
#: The curve set (``muscle_model.curve_sets``) each class is simulated with.
MUSCLE_CURVE_SET = {"Thelen2003Muscle": "thelen2003", "Millard2012EquilibriumMuscle": "millard2012",
                    "Millard2012AccelerationMuscle": "millard2012",
                    "Schutte1993Muscle_Deprecated": "millard2012",
                    "DeGrooteFregly2016Muscle": "degroote2016"}
#: Optional Millard properties OpenSim requires together (all given or all empty).
_OPTIONAL_TOGETHER = (("FiberForceLengthCurve/stiffness_at_low_force",
                       "FiberForceLengthCurve/stiffness_at_one_norm_force",
                       "FiberForceLengthCurve/curviness"),
                      ("TendonForceLengthCurve/stiffness_at_one_norm_force",
                       "TendonForceLengthCurve/curviness"))


@dataclass(frozen=True)
class MuscleProperties:
    """A muscle's own dynamics and curve properties, as OpenSim 4.6 would use them.

    Every value is the file's, or the class's OpenSim 4.6 default where the file has none
    (:data:`MUSCLE_PROPERTY_DEFAULTS`, :data:`CURVE_PROPERTY_DEFAULTS`). Units: v_max in
    optimal fibre lengths per second, time constants s, angles rad, ``fiber_damping``
    normalized (OpenSim's). ``curves``: (property, value) in the order of the class's table
    (``Curve/property`` for the Millard curve objects; None = an empty optional property).
    """

    class_name: str
    max_contraction_velocity: float = 10.0
    activation_time_constant: float = 0.01
    deactivation_time_constant: float = 0.04
    minimum_activation: float = 0.01
    ignore_tendon_compliance: bool = False
    ignore_activation_dynamics: bool = False
    fiber_damping: float = 0.0
    default_activation: float = 0.05
    maximum_pennation_angle: float = _DEFAULT_MAX_PENNATION
    curves: tuple[tuple[str, float | bool | str | None], ...] = ()

    @property
    def curve_set(self) -> str:
        """The curve set the class is simulated with (:data:`MUSCLE_CURVE_SET`)."""
        return MUSCLE_CURVE_SET[self.class_name]

    def curve_properties(self) -> dict[str, float | bool | str | None]:
        """The curve properties, name → value."""
        return dict(self.curves)

    def non_default(self) -> dict[str, float | bool | str | None]:
        """The properties (dynamics and curves) that differ from the class's OpenSim 4.6
        defaults, name → value, in table order."""
        out = {k: getattr(self, k) for k, d in MUSCLE_PROPERTY_DEFAULTS[self.class_name].items()
               if getattr(self, k) != d}
        defaults = CURVE_PROPERTY_DEFAULTS[self.class_name]
        out.update({k: v for k, v in self.curves if v != defaults[k]})
        return out


def _property_value(elem: ET.Element, tag: str, default, source: str, where: str,
                    allow_inf: bool = False):
    """``<tag>`` of ``elem`` parsed like ``default`` (bool, str or float; a None default: an
    optional float, None if empty); absent or empty → ``default``."""
    if isinstance(default, bool):
        return _strict_bool(elem, tag, source, where, default)
    text = elem.findtext(tag)
    if text is None or not text.strip():
        return default
    if isinstance(default, str):
        return text.strip()
    value = float(_floats(text, 1, source, f"{where}/{tag}")[0])
    if math.isnan(value) or (math.isinf(value) and not allow_inf):
        raise _err(source, f"{where}/{tag}", f"{text.strip()!r} is not finite; a finite number is "
                   "supported")
    return value


def read_muscle_properties(m: ET.Element, source: str, where: str) -> MuscleProperties | None:
    """The :class:`MuscleProperties` of a muscle element (None for a class without a table).

    Checked as OpenSim 4.6 checks them (an OsimError naming the element otherwise):
    v_max > 0, time constants > 0, 0 ≤ minimum_activation < 1, fiber_damping ≥ 0, the
    optional Millard curve properties of one curve all given or all empty, DeGroote's
    ``tendon_compliance_dynamics_mode`` "explicit" or "implicit"."""
    cls = m.tag
    if cls not in MUSCLE_PROPERTY_DEFAULTS:
        return None
    values = {}
    act = m.find("MuscleFirstOrderActivationDynamicModel") if cls == \
        "Millard2012AccelerationMuscle" else None
    for k, d in MUSCLE_PROPERTY_DEFAULTS[cls].items():
        tag = "damping" if (cls == "Schutte1993Muscle_Deprecated" and k == "fiber_damping") else k
        if cls == "Schutte1993Muscle_Deprecated" and k not in ("max_contraction_velocity",
                                                              "fiber_damping"):
            values[k] = d                       # mapped: the Millard default
            continue
        owner = act if (act is not None and k in ("activation_time_constant",
                                                  "deactivation_time_constant",
                                                  "minimum_activation")) else m
        values[k] = _property_value(owner, tag, d, source, where)
    curves = []
    for k, d in CURVE_PROPERTY_DEFAULTS[cls].items():
        if cls == "Schutte1993Muscle_Deprecated":
            curves.append((k, d))               # its splines are not read: Millard's curves
            continue
        if "/" in k:
            obj, prop = k.split("/")
            e = m.find(obj)
            curves.append((k, d if e is None else _property_value(e, prop, d, source,
                                                                  f"{where}/{obj}")))
        else:
            curves.append((k, _property_value(m, k, d, source, where)))
    props = MuscleProperties(cls, curves=tuple(curves), **values)
    for k, ok, rule in (("max_contraction_velocity", props.max_contraction_velocity > 0, "> 0"),
                        ("activation_time_constant", props.activation_time_constant > 0, "> 0"),
                        ("deactivation_time_constant", props.deactivation_time_constant > 0,
                         "> 0"),
                        ("minimum_activation", 0 <= props.minimum_activation < 1, "in [0, 1)"),
                        ("fiber_damping", props.fiber_damping >= 0, ">= 0")):
        if not ok:
            raise _err(source, f"{where}/{k}", f"{getattr(props, k)!r} is not {rule}; OpenSim "
                       f"4.6 supports a value {rule}")
    c = props.curve_properties()
    for group in _OPTIONAL_TOGETHER:
        given = [k for k in group if c.get(k, None) is not None]
        if given and len(given) != len(group) and group[0] in c:
            missing = sorted(set(group) - set(given))
            raise _err(source, f"{where}/{group[0].split('/')[0]}",
                       f"{', '.join(g.split('/')[1] for g in given)} given without "
                       f"{', '.join(g.split('/')[1] for g in missing)}; OpenSim 4.6 needs all "
                       "of them or none (then fits them)")
    mode = c.get("tendon_compliance_dynamics_mode")
    if mode is not None and mode not in ("explicit", "implicit"):
        raise _err(source, f"{where}/tendon_compliance_dynamics_mode",
                   f"{mode!r}; supported: 'explicit', 'implicit'")
    return props


@dataclass(frozen=True)
class CoordinateActuator:
    """OpenSim's ``CoordinateActuator``: a generalized force u·optimal_force on ``coordinate``
    (N m or N), the control u ∈ [min_control, max_control] (±inf by default); CMC's reserves."""

    name: str
    coordinate: str
    optimal_force: float = 1.0
    min_control: float = -math.inf
    max_control: float = math.inf


@dataclass(frozen=True)
class CoordinateLimitForce:
    """OpenSim's ``CoordinateLimitForce`` on ``coordinate`` (its properties, the file's units:
    limits and transition in degrees for a rotational coordinate, stiffnesses per degree,
    damping per degree/s; see :mod:`arm_dynamics.osim_forces`, which evaluates it)."""

    name: str
    coordinate: str
    upper_stiffness: float = 1.0
    upper_limit: float = 0.0
    lower_stiffness: float = 1.0
    lower_limit: float = 0.0
    damping: float = 0.001
    transition: float = 0.1
    compute_dissipation_energy: bool = False


#: OpenSim 4.6's default ``Ligament.force_length_curve`` (``Ligament::constructProperties``): a
#: SimmSpline of l/resting_length → force/pcsa_force through these knots (0 up to 1, 2 beyond 1.6)
LIGAMENT_CURVE_X = (-5.0, 0.998, 0.999, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.601, 1.602, 5.0)
LIGAMENT_CURVE_Y = (0.0, 0.0, 0.0, 0.0, 0.035, 0.12, 0.26, 0.55, 1.17, 2.0, 2.0, 2.0, 2.0)


def default_ligament_curve() -> OsimFunction:
    """OpenSim 4.6's default Ligament force-length curve (:data:`LIGAMENT_CURVE_X` / ``_Y``)."""
    return SimmSpline(LIGAMENT_CURVE_X, LIGAMENT_CURVE_Y)


@dataclass(frozen=True)
class Ligament:
    """OpenSim 4.6's ``Ligament`` (``Ligament.cpp``), read with ``urdf_skeleton=False``.

    A GeometryPath (``path_points``, ``path_wraps``, as a muscle's) with tension
    T = pcsa_force · f(l / resting_length) when l > resting_length, 0 otherwise (N; l the path
    length, m); ``force_length_curve`` f is any :mod:`arm_dynamics.osim_functions` function
    (OpenSim's default: :func:`default_ligament_curve`). Defaults: OpenSim's, except that
    ``resting_length`` must be given and > 0 (OpenSim's default 0 divides by zero).
    :func:`arm_dynamics.osim_forces.ligament_tension` evaluates T; :meth:`as_path` hands the
    path to the muscle-path geometry.
    """

    name: str
    path_points: tuple[PathPoint, ...]
    path_wraps: tuple[PathWrap, ...] = ()
    resting_length: float = 0.0
    pcsa_force: float = 0.0
    force_length_curve: OsimFunction = field(default_factory=default_ligament_curve)

    def as_path(self) -> Muscle:
        """The path as a :class:`Muscle` of class ``Ligament`` (no MTU parameters: NaN), the
        form ``muscle_model.osim_paths.ModelPaths`` computes paths of."""
        return _path_only(self.name, "Ligament", self.path_points, self.path_wraps)


@dataclass(frozen=True)
class PathSpring:
    """OpenSim 4.6's ``PathSpring`` (``PathSpring.cpp``), read with ``urdf_skeleton=False``:
    tension T = stiffness · max(l − resting_length, 0) · (1 + dissipation · l̇) along its
    GeometryPath (N; l m, l̇ m/s the path's lengthening speed; stiffness N/m, dissipation s/m).
    OpenSim's defaults are NaN and it refuses them: all three must be given, ≥ 0.
    :func:`arm_dynamics.osim_forces.path_spring_tension` evaluates T."""

    name: str
    path_points: tuple[PathPoint, ...]
    path_wraps: tuple[PathWrap, ...] = ()
    resting_length: float = math.nan
    stiffness: float = math.nan
    dissipation: float = math.nan

    def as_path(self) -> Muscle:
        """The path as a :class:`Muscle` of class ``PathSpring`` (see :meth:`Ligament.as_path`)."""
        return _path_only(self.name, "PathSpring", self.path_points, self.path_wraps)


def _path_only(name: str, class_name: str, points: tuple[PathPoint, ...], wraps: tuple[PathWrap, ...]) -> Muscle:
    return Muscle(name, class_name, math.nan, math.nan, math.nan, 0.0, points,
                  tuple(w.wrap_object for w in wraps), None, path_wraps=wraps)


@dataclass(frozen=True)
class SpringGeneralizedForce:
    """OpenSim 4.6's ``SpringGeneralizedForce`` on ``coordinate``: the generalized force
    τ = −stiffness (q − rest_length) − viscosity q̇ (N m or N; OpenSim's defaults 0, 0, 0),
    :func:`arm_dynamics.osim_forces.spring_generalized_force`."""

    name: str
    coordinate: str
    stiffness: float = 0.0
    rest_length: float = 0.0
    viscosity: float = 0.0


@dataclass(frozen=True)
class BushingForce:
    """OpenSim 4.6's ``BushingForce`` (a ``TwoFrameLinker<Force, PhysicalFrame>``), read with
    ``urdf_skeleton=False``.

    ``socket_frame1`` / ``socket_frame2`` name a PhysicalOffsetFrame of its ``frames`` (on a
    body or ground) or a body: frame F on ``body_1`` at X_B1F = [R(``orientation_1``),
    ``translation_1``] and frame M on ``body_2`` likewise (m; body-fixed X-Y-Z angles, rad).
    The deflection dq = (θ, p): θ the body-fixed X-Y-Z angles of R_FM, p the origin of M in F
    (``TwoFrameLinker::computeDeflection``); the force in the deflection basis
    f = −K ⊙ dq − D ⊙ dq̇ with K = (rotational_stiffness, translational_stiffness) (N m/rad,
    N/m) and D = (rotational_damping, translational_damping) (N m s/rad, N s/m), all Vec3,
    OpenSim's defaults 0. :func:`arm_dynamics.osim_forces.bushing_generalized_force`
    applies it."""

    name: str
    body_1: str
    translation_1: np.ndarray
    orientation_1: np.ndarray
    body_2: str
    translation_2: np.ndarray
    orientation_2: np.ndarray
    rotational_stiffness: np.ndarray = field(default_factory=lambda: np.zeros(3))
    translational_stiffness: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotational_damping: np.ndarray = field(default_factory=lambda: np.zeros(3))
    translational_damping: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def frame_in_body(self, k: int) -> np.ndarray:
        """X_B1F (``k`` 1) or X_B2M (``k`` 2), 4×4."""
        t, o = (self.translation_1, self.orientation_1) if k == 1 else (self.translation_2, self.orientation_2)
        return homogeneous(rotation_xyz_body_fixed(o), t)

    def stiffness_force(self, dq: np.ndarray) -> np.ndarray:
        """f_k (6,) at deflection ``dq`` (6,), the force in the deflection basis being
        f = −f_k − D ⊙ dq̇: K ⊙ dq here."""
        return np.concatenate([self.rotational_stiffness, self.translational_stiffness]) * dq


#: the deflection variables of an ExpressionBasedBushingForce's expressions, in dq's order
BUSHING_VARIABLES = ("theta_x", "theta_y", "theta_z", "delta_x", "delta_y", "delta_z")
#: its expression properties, in dq's order (moments about M's axes, forces along F's)
BUSHING_EXPRESSIONS = ("Mx_expression", "My_expression", "Mz_expression", "Fx_expression", "Fy_expression",
                       "Fz_expression")


@dataclass(frozen=True)
class ExpressionBasedBushingForce(BushingForce):
    """OpenSim 4.6's ``ExpressionBasedBushingForce`` (a ``TwoFrameLinker`` as
    :class:`BushingForce`, its frames read alike): the stiffness force f_k (6,) is its six
    Lepton expressions of the deflection (``Mx_expression`` … ``Fz_expression`` of
    :data:`BUSHING_VARIABLES`; :mod:`arm_dynamics.lepton`; OpenSim's default "0.0"), and
    f = −f_k − D ⊙ dq̇ (``calcStiffnessForce`` is −f_k, ``calcDampingForce`` −D ⊙ dq̇); no
    stiffness vectors (zero here). ``expressions``: the six parsed expressions."""

    expressions: tuple = ()

    def stiffness_force(self, dq: np.ndarray) -> np.ndarray:
        values = dict(zip(BUSHING_VARIABLES, np.asarray(dq, dtype=float)))
        return np.array([float(e(values)) for e in self.expressions])


@dataclass(frozen=True)
class PointToPointSpring:
    """OpenSim 4.6's ``PointToPointSpring`` (Simbody ``Force::TwoPointLinearSpring``), read with
    ``urdf_skeleton=False``: between ``point1`` on ``body1`` and ``point2`` on ``body2`` (m, body
    frames; ``socket_body1/2`` a body or ground), the force k (d − rest_length) along the line
    (d the points' distance; pulls when stretched, pushes when compressed); OpenSim's defaults
    stiffness 1 N/m, rest_length 0, points at the origins.
    :func:`arm_dynamics.osim_forces.point_to_point_spring_generalized_force` applies it."""

    name: str
    body1: str
    body2: str
    point1: np.ndarray = field(default_factory=lambda: np.zeros(3))
    point2: np.ndarray = field(default_factory=lambda: np.zeros(3))
    stiffness: float = 1.0
    rest_length: float = 0.0


#: The forces of the ForceSet read besides muscles, class → reader.
READ_FORCES = ("CoordinateActuator", "CoordinateLimitForce")
#: The passive forces read by :func:`read_passive_forces` (the path-based ones and the bushing
#: only with ``urdf_skeleton=False``)
PASSIVE_FORCES = ("Ligament", "PathSpring", "SpringGeneralizedForce", "BushingForce", "PointToPointSpring")
GENERAL_ONLY_FORCES = ("Ligament", "PathSpring", "BushingForce", "PointToPointSpring", "ExpressionBasedBushingForce")
#: classes read into another class's group of :class:`PassiveForces` (file order kept)
_PASSIVE_GROUP = {"ExpressionBasedBushingForce": "BushingForce"}


def _read_coordinate_actuator(f: ET.Element, source: str, where: str,
                              coordinates: tuple[str, ...]) -> CoordinateActuator:
    coordinate = (f.findtext("coordinate") or "").strip()
    if coordinate not in coordinates:
        raise _err(source, f"{where}/coordinate", f"{coordinate!r} is not a coordinate of the "
                   f"model (it has {list(coordinates)})")
    lo = _property_value(f, "min_control", -math.inf, source, where, allow_inf=True)
    hi = _property_value(f, "max_control", math.inf, source, where, allow_inf=True)
    a = CoordinateActuator(f.get("name", ""), coordinate,
                           _property_value(f, "optimal_force", 1.0, source, where), lo, hi)
    if not lo <= hi:
        raise _err(source, where, f"min_control {lo} > max_control {hi}; min <= max is supported")
    return a


def _read_coordinate_limit_force(f: ET.Element, source: str, where: str,
                                 coordinates: tuple[str, ...]) -> CoordinateLimitForce:
    coordinate = (f.findtext("coordinate") or "").strip()
    if coordinate not in coordinates:
        raise _err(source, f"{where}/coordinate", f"{coordinate!r} is not a coordinate of the "
                   f"model (it has {list(coordinates)})")
    d = CoordinateLimitForce("", "")
    kw = {k: _property_value(f, k, getattr(d, k), source, where)
          for k in ("upper_stiffness", "upper_limit", "lower_stiffness", "lower_limit", "damping",
                    "transition", "compute_dissipation_energy")}
    c = CoordinateLimitForce(f.get("name", ""), coordinate, **kw)
    for k in ("upper_stiffness", "lower_stiffness", "damping"):
        if getattr(c, k) < 0:
            raise _err(source, f"{where}/{k}", f"{getattr(c, k)} < 0; a value >= 0 is supported")
    if not c.transition > 0:
        raise _err(source, f"{where}/transition", f"{c.transition} is not > 0; OpenSim 4.6 "
                   "supports a transition > 0")
    if not c.lower_limit <= c.upper_limit:
        raise _err(source, where, f"lower_limit {c.lower_limit} > upper_limit {c.upper_limit}; "
                   "lower <= upper is supported")
    return c


def read_forces(model_elem: ET.Element, source: str, coordinates: tuple[str, ...]
                ) -> tuple[tuple[CoordinateActuator, ...], tuple[CoordinateLimitForce, ...]]:
    """The CoordinateActuators and CoordinateLimitForces of the ForceSet, in file order
    (``appliesForce`` false or no ``coordinate``: not read, left in ``skipped``; a coordinate
    the model does not have is an OsimError)."""
    actuators, limits = [], []
    for f in _objects(model_elem.find("ForceSet")):
        if f.tag not in READ_FORCES:
            continue
        where = f"ForceSet/{f.tag} {f.get('name', '')!r}"
        if not _strict_bool(f, "appliesForce", source, where, True) or \
                not (f.findtext("coordinate") or "").strip():
            continue                    # disabled, or on no coordinate: listed in ``skipped``
        if f.tag == "CoordinateActuator":
            actuators.append(_read_coordinate_actuator(f, source, where, coordinates))
        else:
            limits.append(_read_coordinate_limit_force(f, source, where, coordinates))
    return tuple(actuators), tuple(limits)


def _coordinate_of(f: ET.Element, source: str, where: str, coordinates: tuple[str, ...]) -> str:
    coordinate = (f.findtext("coordinate") or "").strip()
    if coordinate not in coordinates:
        raise _err(source, f"{where}/coordinate", f"{coordinate!r} is not a coordinate of the "
                   f"model (it has {list(coordinates)})")
    return coordinate


def _non_negative(f: ET.Element, tags: tuple[str, ...], source: str, where: str, defaults: dict,
                  positive: tuple[str, ...] = ()) -> dict:
    """The float properties ``tags`` (``defaults``; NaN: required), each ≥ 0 (> 0 if in ``positive``)."""
    out = {}
    for k in tags:
        v = _property_value(f, k, defaults[k], source, where)
        if math.isnan(v):
            raise _err(source, f"{where}/{k}", "missing; OpenSim 4.6 requires it (its default is NaN)")
        if v < 0 or (k in positive and v == 0):
            raise _err(source, f"{where}/{k}", f"{v} is not {'> 0' if k in positive else '>= 0'}; "
                       f"a value {'> 0' if k in positive else '>= 0'} is supported")
        out[k] = v
    return out


def _vec3_property(f: ET.Element, tag: str, source: str, where: str) -> np.ndarray:
    text = f.findtext(tag)
    v = np.zeros(3) if text is None or not text.strip() else _floats(text, 3, source, f"{where}/{tag}")
    if not np.all(np.isfinite(v)):
        raise _err(source, f"{where}/{tag}", f"{text.strip()!r} is not finite")
    return v


def _read_ligament(f: ET.Element, version: int, source: str, where: str) -> Ligament:
    points, _, wraps = _read_geometry_path(f, version, source, where, urdf_skeleton=False)
    props = _non_negative(f, ("resting_length", "pcsa_force"), source, where,
                          {"resting_length": 0.0, "pcsa_force": 0.0}, positive=("resting_length",))
    fe = function_element(f, "force_length_curve")
    if fe is None:
        if f.find("force_length_curve") is not None:
            raise _err(source, f"{where}/force_length_curve", "no function in it")
        curve = default_ligament_curve()
    else:
        try:
            curve = parse_function(fe, source, f"{where}/force_length_curve")
        except OsimFunctionError as exc:
            raise OsimError(str(exc)) from None
    return Ligament(f.get("name", ""), points, wraps, props["resting_length"], props["pcsa_force"], curve)


def _read_path_spring(f: ET.Element, version: int, source: str, where: str) -> PathSpring:
    points, _, wraps = _read_geometry_path(f, version, source, where, urdf_skeleton=False)
    nan = {k: math.nan for k in ("resting_length", "stiffness", "dissipation")}
    return PathSpring(f.get("name", ""), points, wraps,
                      **_non_negative(f, tuple(nan), source, where, nan))


def _read_spring_generalized_force(f: ET.Element, source: str, where: str,
                                   coordinates: tuple[str, ...]) -> SpringGeneralizedForce:
    d = SpringGeneralizedForce("", "")
    return SpringGeneralizedForce(f.get("name", ""), _coordinate_of(f, source, where, coordinates),
                                  **{k: _property_value(f, k, getattr(d, k), source, where)
                                     for k in ("stiffness", "rest_length", "viscosity")})


def _read_bushing(f: ET.Element, source: str, where: str, bodies: set[str]) -> BushingForce:
    frames = []
    for k in (1, 2):
        body, translation, orientation = _resolve_frame_v4(f, f"socket_frame{k}", source, where, bodies)
        frames += [body, translation, orientation]
    if f.tag == "ExpressionBasedBushingForce":
        from .lepton import LeptonError, parse

        expressions = []
        for k in BUSHING_EXPRESSIONS:
            text = f.findtext(k)
            try:
                expressions.append(parse("0.0" if text is None else text, BUSHING_VARIABLES))
            except LeptonError as exc:
                raise _err(source, f"{where}/{k}", str(exc)) from None
        vecs = {k: _vec3_property(f, k, source, where) for k in ("rotational_damping", "translational_damping")}
        return ExpressionBasedBushingForce(f.get("name", ""), *frames, **vecs, expressions=tuple(expressions))
    vecs = {k: _vec3_property(f, k, source, where) for k in
            ("rotational_stiffness", "translational_stiffness", "rotational_damping", "translational_damping")}
    return BushingForce(f.get("name", ""), *frames, **vecs)


def _read_point_to_point_spring(f: ET.Element, source: str, where: str, bodies: set[str]) -> PointToPointSpring:
    names = []
    for k in (1, 2):
        ref = (f.findtext(f"socket_body{k}") or "").strip()
        body = _socket_body(ref)
        if body not in bodies or ("/" in ref and not ref.startswith(("/bodyset/", "/ground"))):
            raise _err(source, f"{where}/socket_body{k}", f"{ref!r} is not a body or ground (a spring on "
                                                          "an offset frame is not read)")
        names.append(body)
    d = PointToPointSpring("", "", "")
    return PointToPointSpring(f.get("name", ""), *names, _vec3_property(f, "point1", source, where),
                              _vec3_property(f, "point2", source, where),
                              *(_property_value(f, k, getattr(d, k), source, where) for k in ("stiffness", "rest_length")))


class PassiveForces(NamedTuple):
    """The passive forces of a ForceSet (:func:`read_passive_forces`), each in file order."""

    ligaments: tuple[Ligament, ...] = ()
    path_springs: tuple[PathSpring, ...] = ()
    spring_generalized_forces: tuple[SpringGeneralizedForce, ...] = ()
    bushing_forces: tuple[BushingForce, ...] = ()
    point_to_point_springs: tuple[PointToPointSpring, ...] = ()


def read_passive_forces(model_elem: ET.Element, source: str, coordinates: tuple[str, ...],
                        bodies: set[str], version: int, urdf_skeleton: bool = True) -> PassiveForces:
    """The Ligaments, PathSprings, SpringGeneralizedForces, BushingForces (and
    ExpressionBasedBushingForces, in file order among them) and PointToPointSprings of the ForceSet
    (each class's docstring). ``appliesForce`` false: not read (left in ``skipped``). With
    ``urdf_skeleton`` True only the SpringGeneralizedForces (the others stay in ``skipped``,
    as before). OpenSim 3 files (Version < 40000) are read for the SpringGeneralizedForces
    only (the 3.x bushing and path formats differ)."""
    out: dict[str, list] = {k: [] for k in PASSIVE_FORCES}
    for f in _objects(model_elem.find("ForceSet")):
        if f.tag not in PASSIVE_FORCES + tuple(_PASSIVE_GROUP) or \
                (f.tag in GENERAL_ONLY_FORCES and (urdf_skeleton or version < 40000)):
            continue
        where = f"ForceSet/{f.tag} {f.get('name', '')!r}"
        if not _strict_bool(f, "appliesForce", source, where, True):
            continue
        if f.tag == "Ligament":
            out[f.tag].append(_read_ligament(f, version, source, where))
        elif f.tag == "PathSpring":
            out[f.tag].append(_read_path_spring(f, version, source, where))
        elif f.tag == "SpringGeneralizedForce":
            out[f.tag].append(_read_spring_generalized_force(f, source, where, coordinates))
        elif f.tag == "PointToPointSpring":
            out[f.tag].append(_read_point_to_point_spring(f, source, where, bodies))
        else:
            out[_PASSIVE_GROUP.get(f.tag, f.tag)].append(_read_bushing(f, source, where, bodies))
    return PassiveForces(*(tuple(out[k]) for k in PASSIVE_FORCES))


def _strict_bool(elem: ET.Element, tag: str, source: str, where: str, default: bool) -> bool:
    """``<tag>`` of ``elem`` read as OpenSim 4.6 reads a bool: "true" / "false" in any case, or
    "1" / "0" (``default`` if absent). OpenSim warns and takes the default for anything else;
    here that is an OsimError."""
    t = elem.findtext(tag)
    if t is None:
        return default
    v = t.strip().lower()
    if v not in ("true", "false", "1", "0"):
        raise _err(source, f"{where}/{tag}", f"expected true or false, got {t.strip()!r}")
    return v in ("true", "1")


def _constraint_enforced(e: ET.Element, source: str, where: str) -> bool:
    """OpenSim 4's ``isEnforced`` (default true), or OpenSim 3's ``isDisabled`` negated."""
    enforced = _strict_bool(e, "isEnforced", source, where, True)
    if e.find("isDisabled") is not None:
        disabled = _strict_bool(e, "isDisabled", source, where, False)
        if e.find("isEnforced") is not None and enforced == disabled:
            raise _err(source, where, f"isEnforced {str(enforced).lower()} and isDisabled "
                                      f"{str(disabled).lower()} contradict each other")
        enforced = not disabled
    return enforced


def _read_coupler(e: ET.Element, source: str, where: str, coordinates: tuple[str, ...]) -> CoordinateCoupler:
    name = e.get("name", "")
    independent = tuple((e.findtext("independent_coordinate_names") or "").split())
    dependent = (e.findtext("dependent_coordinate_name") or "").strip()
    enforced = _constraint_enforced(e, source, where)
    if not independent:
        raise _err(source, f"{where}/independent_coordinate_names", "no independent coordinate")
    if not dependent:
        raise _err(source, f"{where}/dependent_coordinate_name", "no dependent coordinate")
    for n, prop in [(n, "independent_coordinate_names") for n in independent] + [(dependent, "dependent_coordinate_name")]:
        if n not in coordinates:
            raise _err(source, f"{where}/{prop}", f"{n!r} is not a coordinate of the model "
                                                  f"(coordinates: {list(coordinates)})")
    if dependent in independent:
        raise _err(source, where, f"coordinate {dependent!r} is both dependent and independent")
    fn = function_element(e, "coupled_coordinates_function")
    if fn is None:
        raise _err(source, where, "missing <coupled_coordinates_function>")
    fw = f"{where}/coupled_coordinates_function"
    if len(independent) > 1 or fn.tag == "MultivariatePolynomialFunction":
        # OpenSim 4.6 evaluates the function of all the independent coordinates, in their order
        try:
            function = parse_multivariate_function(fn, source, fw)
        except OsimFunctionError as exc:
            raise OsimError(f"{exc} ({len(independent)} independent coordinates {list(independent)})") from None
        if function.dimension != len(independent):
            raise _err(source, f"{fw}/{fn.tag}/dimension", f"{function.dimension} arguments for "
                                                           f"{len(independent)} independent coordinates "
                                                           f"{list(independent)}")
    else:
        function = _axis_function(fn, source, fw)
    scale = _float(e, "scale_factor", source, where, 1.0)
    if not math.isfinite(scale):
        raise _err(source, f"{where}/scale_factor", f"not finite: {scale}")
    return CoordinateCoupler(name, independent, dependent, function, scale, enforced)


SUPPORTED_CONSTRAINTS = ("CoordinateCouplerConstraint", "PointConstraint", "WeldConstraint")


def _read_point_constraint(e: ET.Element, source: str, where: str, bodies: set[str]) -> PointConstraint:
    """OpenSim 4's ``socket_body_1/2`` (a body or ground; OpenSim 3: ``body_1/2``) and
    ``location_body_1/2`` (m, in that body)."""
    names, locations = [], []
    for k in (1, 2):
        ref = (e.findtext(f"socket_body_{k}") or e.findtext(f"body_{k}") or "").strip()
        body = _socket_body(ref)
        if body not in bodies or ("/" in ref and not ref.startswith(("/bodyset/", "/ground"))):
            raise _err(source, f"{where}/socket_body_{k}", f"{ref!r} is not a body or ground (a constraint on "
                                                          "an offset frame is not read)")
        names.append(body)
        locations.append(_floats(e.findtext(f"location_body_{k}") or "0 0 0", 3, source,
                                 f"{where}/location_body_{k}"))
    return PointConstraint(e.get("name", ""), names[0], names[1], locations[0], locations[1],
                           _constraint_enforced(e, source, where))


def _frame_elements(model: ET.Element) -> dict[tuple[str, ...], ET.Element]:
    """Every PhysicalOffsetFrame (or other frame element) a component path can name: the
    ``<frames>`` of each joint (/jointset/J/F) and constraint (/constraintset/C/F), the
    ``<components>`` of each body (/bodyset/B/F) and of ground (/ground/F)."""
    out: dict[tuple[str, ...], ET.Element] = {}
    for set_tag, set_name, child in (("JointSet", "jointset", "frames"), ("ConstraintSet", "constraintset", "frames"),
                                     ("BodySet", "bodyset", "components")):
        for owner in _objects(model.find(set_tag)):
            holder = owner.find(child)
            for f in list(holder) if holder is not None else []:
                out[(set_name, owner.get("name", ""), f.get("name", ""))] = f
    ground = model.find("Ground")
    holder = ground.find("components") if ground is not None else None
    for f in list(holder) if holder is not None else []:
        out[("ground", f.get("name", ""))] = f
    return out


def _component_path(ref: str, owner: tuple[str, ...]) -> tuple[str, ...] | None:
    """OpenSim's ComponentPath: absolute ("/a/b") from the model, else relative to ``owner``
    ("f", "../f", "./f"); None if it climbs above the model."""
    ref = ref.strip()
    parts = [] if ref.startswith("/") else list(owner)
    for p in ref.split("/"):
        if p in ("", "."):
            continue
        if p == "..":
            if not parts:
                return None
            parts.pop()
            continue
        parts.append(p)
    return tuple(parts)


def _resolve_physical_frame(ref: str, owner: tuple[str, ...], frames: dict[tuple[str, ...], ET.Element],
                            bodies: set[str], ground: str, source: str, where: str,
                            depth: int = 0) -> tuple[str, np.ndarray]:
    """(base body, X_body,frame 4×4) of the frame ``ref`` names (a socket of the component at
    path ``owner``): a body, ground, or a PhysicalOffsetFrame — its ``socket_parent`` resolved
    the same way (chains of offset frames compose: ``findTransformInBaseFrame``)."""
    path = _component_path(ref, owner)
    if path is None:
        raise _err(source, where, f"{ref!r} climbs above the model (relative to /{'/'.join(owner)})")
    if path in (("ground",), (ground,)):
        return ground, np.eye(4)
    if len(path) == 2 and path[0] == "bodyset" and path[1] in bodies:
        return path[1], np.eye(4)
    f = frames.get(path)
    if f is None and "/" not in ref.strip() and ref.strip() in bodies:
        return ref.strip(), np.eye(4)            # a bare body name (no frame of the owner is called so)
    if f is None:
        raise _err(source, where, f"{ref!r} names no body, ground or offset frame of the model (a frame of the "
                                  "constraint's <frames>, a joint's <frames> or a body's <components>)")
    fwhere = f"{where}/{f.tag} {f.get('name', '')!r}"
    if f.tag != "PhysicalOffsetFrame":
        raise _err(source, fwhere, "only PhysicalOffsetFrame frames are supported")
    if depth > 20:
        raise _err(source, fwhere, "offset frames nested more than 20 deep (a cycle?)")
    parent = (f.findtext("socket_parent") or "").strip()
    if not parent:
        raise _err(source, fwhere, "missing <socket_parent>")
    body, x_bp = _resolve_physical_frame(parent, path, frames, bodies, ground, source, fwhere, depth + 1)
    x_pf = homogeneous(rotation_xyz_body_fixed(_floats(f.findtext("orientation") or "0 0 0", 3, source,
                                                       f"{fwhere}/orientation")),
                       _floats(f.findtext("translation") or "0 0 0", 3, source, f"{fwhere}/translation"))
    return body, x_bp @ x_pf


def _read_weld_constraint(e: ET.Element, source: str, where: str, bodies: set[str], ground: str,
                          frames: dict[tuple[str, ...], ET.Element]) -> WeldConstraint:
    """OpenSim 4's ``socket_frame1/2`` (resolved by :func:`_resolve_physical_frame`, relative
    paths from the constraint /constraintset/<name>), or OpenSim 3's ``body_1/2`` with
    ``location_body_1/2`` (m) and ``orientation_body_1/2`` (rad, body-fixed X-Y-Z) — the frame
    OpenSim 4's ``updateFromXMLNode`` makes of them."""
    name = e.get("name", "")
    owner = ("constraintset", name)
    out = []
    for k in (1, 2):
        ref = (e.findtext(f"socket_frame{k}") or "").strip()
        if ref:
            out.append(_resolve_physical_frame(ref, owner, frames, bodies, ground, source,
                                               f"{where}/socket_frame{k}"))
            continue
        body = _socket_body(e.findtext(f"body_{k}") or "")
        if not body:
            raise _err(source, where, f"missing <socket_frame{k}> (OpenSim 3: <body_{k}>)")
        if body not in bodies:
            raise _err(source, f"{where}/body_{k}", f"{body!r} is not a body or ground")
        x = homogeneous(rotation_xyz_body_fixed(_floats(e.findtext(f"orientation_body_{k}") or "0 0 0", 3, source,
                                                        f"{where}/orientation_body_{k}")),
                        _floats(e.findtext(f"location_body_{k}") or "0 0 0", 3, source, f"{where}/location_body_{k}"))
        out.append((body, x))
    (b1, x1), (b2, x2) = out
    if b1 == b2:
        raise _err(source, where, f"both frames are on {b1!r}: a weld of a body to itself constrains nothing")
    return WeldConstraint(name, b1, b2, x1, x2, _constraint_enforced(e, source, where))


def _read_constraints(model: ET.Element, source: str, coordinates: tuple[str, ...], urdf_skeleton: bool,
                      bodies: set[str] = frozenset(), ground: str = "ground"
                      ) -> tuple[tuple[CoordinateCoupler, ...], tuple[tuple[str, str], ...], tuple[PointConstraint, ...],
                                 tuple[WeldConstraint, ...]]:
    """(couplers, unread (class, name), point constraints, weld constraints) of the model's
    ConstraintSet (OsimModel's docstring)."""
    couplers, unread, points, welds = [], [], [], []
    frames: dict[tuple[str, ...], ET.Element] | None = None
    for e in _objects(model.find("ConstraintSet")):
        name = e.get("name", "")
        if urdf_skeleton:                     # the constraints are not read (as before couplers were)
            unread.append((e.tag, name))
            continue
        where = f"ConstraintSet/{e.tag} {name!r}"
        if e.tag == "CoordinateCouplerConstraint":
            couplers.append(_read_coupler(e, source, where, coordinates))
        elif e.tag == "PointConstraint":
            points.append(_read_point_constraint(e, source, where, bodies))
        elif e.tag == "WeldConstraint":
            if frames is None:
                frames = _frame_elements(model)
            welds.append(_read_weld_constraint(e, source, where, bodies, ground, frames))
        elif _constraint_enforced(e, source, where):
            raise _err(source, where, f"unsupported constraint type {e.tag} (supported: "
                                      f"{', '.join(SUPPORTED_CONSTRAINTS)}; a constraint with isEnforced false "
                                      "is listed as unread)")
        else:
            unread.append((e.tag, name))
    return tuple(couplers), tuple(unread), tuple(points), tuple(welds)


#: model sets read past, and why (their objects are listed in ``OsimModel.skipped``)
_SKIPPED_SETS = {"ContactGeometrySet": "contact geometry (no contact forces are modelled)",
                 "ProbeSet": "a probe (output only)",
                 "ControllerSet": "a controller (the project's controllers drive the muscles)",
                 "ComponentSet": "a model component this reader does not read"}


#: OpenSim 4.6's actuators read past: force = control × optimal force (or a body torque of the
#: control), and no controller of the project drives them, so without a control OpenSim applies
#: none of their force either (CoordinateActuators on a coordinate are read: the reserves)
CONTROLLED_ACTUATORS = ("PointActuator", "TorqueActuator", "BodyActuator", "PointToPointActuator",
                        "ActivationCoordinateActuator", "PathActuator", "CoordinateActuator")
_DISABLED_FORCE = "appliesForce false: OpenSim applies no force"
_ACTUATOR = "an actuator no controller drives here (OpenSim applies no force without a control)"
_FORCE_NOT_READ = "a force this reader does not model"


def _is_muscle_tag(tag: str) -> bool:
    return tag in MUSCLE_CLASSES or tag.endswith("Muscle") or "Muscle_" in tag


def _force_skipped_why(f: ET.Element) -> str:
    """Why a force of the ForceSet not read is read past (module docstring)."""
    if (f.findtext("appliesForce") or "true").strip().lower() in ("false", "0"):
        return _DISABLED_FORCE
    return _ACTUATOR if f.tag in CONTROLLED_ACTUATORS else _FORCE_NOT_READ


def _skipped_elements(model: ET.Element, frames: list[ET.Element], wraps_read: bool = False) -> list[tuple[str, str]]:
    """(element path, why) of the objects read past: forces other than muscles (why:
    :func:`_force_skipped_why`), wrap objects
    unless ``wraps_read`` (their geometry; paths keep their names), display geometry and components on ``frames``
    (ground and the bodies), and the objects of :data:`_SKIPPED_SETS` (constraints are
    ``couplers`` / ``unread_constraints``)."""
    out = []
    for f in _objects(model.find("ForceSet")):
        if not _is_muscle_tag(f.tag):
            out.append((f"ForceSet/{f.tag} {f.get('name', '')!r}", _force_skipped_why(f)))
    for b in frames:
        bw = f"{b.tag} {b.get('name', '')!r}"
        for w in [] if wraps_read else _objects(b.find("WrapObjectSet")):
            out.append((f"{bw}/WrapObjectSet/{w.tag} {w.get('name', '')!r}",
                        "wrap geometry not read by this reader (muscle paths keep its name)"))
        g_set, c_set = b.find("attached_geometry"), b.find("components")
        for g in list(g_set) if g_set is not None else []:
            out.append((f"{bw}/attached_geometry/{g.tag} {g.get('name', '')!r}", "display geometry"))
        for c in list(c_set) if c_set is not None else []:
            out.append((f"{bw}/components/{c.tag} {c.get('name', '')!r}",
                        "not read: the joints, markers and path points read here name bodies or joint frames"))
    for tag, why in _SKIPPED_SETS.items():
        for o in _objects(model.find(tag)):
            out.append((f"{tag}/{o.tag} {o.get('name', '')!r}", why))
    return out


def _with_forces(m: OsimModel, model_elem: ET.Element, source: str, urdf_skeleton: bool = True) -> OsimModel:
    """``m`` with the CoordinateActuators and CoordinateLimitForces read (:func:`read_forces`)
    and the passive forces (:func:`read_passive_forces`), and those no longer listed in ``skipped``.
    The paths of the Ligaments and PathSprings are checked as the muscles' are (coordinates of
    their points, wrap objects of their PathWraps, two points at least)."""
    actuators, limits = read_forces(model_elem, source, m.coordinate_names)
    passive = read_passive_forces(model_elem, source, m.coordinate_names, {b.name for b in m.bodies},
                                  m.version, urdf_skeleton)
    for f in passive.ligaments + passive.path_springs:
        where = f"ForceSet/{type(f).__name__} {f.name!r}/GeometryPath"
        if len(f.path_points) < 2:
            raise _err(source, where, f"{len(f.path_points)} path point(s); a path of 2 or more is supported")
        for p in f.path_points:
            if p.coordinate is not None and p.coordinate not in m.coordinate_names:
                raise _err(source, f"{where}/{p.kind} {p.name!r}", f"coordinate {p.coordinate!r} is not a "
                                                                  "coordinate of the model")
            if p.body not in {b.name for b in m.bodies}:
                raise _err(source, f"{where}/{p.kind} {p.name!r}", f"body {p.body!r} is not a body of the model")
        names = {w.name for w in m.wrap_objects}
        for pw in f.path_wraps:
            if pw.wrap_object not in names:
                raise _err(source, f"{where}/PathWrapSet/PathWrap {pw.name!r}/wrap_object",
                           f"{pw.wrap_object!r} is not a wrap object of the model (wrap objects: {sorted(names)})")
    read = {f"ForceSet/CoordinateActuator {a.name!r}" for a in actuators} | \
        {f"ForceSet/CoordinateLimitForce {c.name!r}" for c in limits} | \
        {f"ForceSet/{type(f).__name__} {f.name!r}" for group in passive for f in group}
    if not urdf_skeleton:
        for f in _objects(model_elem.find("ForceSet")):
            where = f"ForceSet/{f.tag} {f.get('name', '')!r}"
            if where in read or _is_muscle_tag(f.tag) or f.tag in CONTROLLED_ACTUATORS or \
                    not _strict_bool(f, "appliesForce", source, where, True):
                continue
            if f.tag in GENERAL_ONLY_FORCES:           # only an OpenSim 3 file's are not read
                raise UnsupportedForce(f"{source}: {where}: an OpenSim 3 file's {f.tag} is not read (those of "
                                       "OpenSim 4 files are: open and save the model in OpenSim 4)",
                                       where, f.get("name", ""))
            raise UnsupportedForce(f"{source}: {where}: a force this reader does not model; the forces "
                                   f"supported are the muscles, {', '.join(READ_FORCES + PASSIVE_FORCES)}, "
                                   "ExpressionBasedBushingForce and actuators no controller drives (read past)",
                                   where, f.get("name", ""))
    return replace(m, coordinate_actuators=actuators, coordinate_limit_forces=limits,
                   ligaments=passive.ligaments, path_springs=passive.path_springs,
                   spring_generalized_forces=passive.spring_generalized_forces,
                   bushing_forces=passive.bushing_forces, point_to_point_springs=passive.point_to_point_springs,
                   skipped=tuple(s for s in m.skipped if s[0] not in read))


def parse_osim(text: str, source: str = "<string>", urdf_skeleton: bool = True) -> OsimModel:
    """Parse the XML text of an .osim file; ``source`` names it in errors.

    ``urdf_skeleton`` True: refuse what the URDF skeleton cannot hold; False: read any supported
    function of one coordinate on any axis (module docstring).
    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise OsimError(f"{source}: not well-formed XML: {exc}") from None
    if root.tag != "OpenSimDocument":
        raise _err(source, root.tag, "the root element must be OpenSimDocument")
    try:
        version = int(root.get("Version", "0"))
    except ValueError:
        raise _err(source, "OpenSimDocument", f"Version {root.get('Version')!r} is not an integer") from None
    model = root.find("Model")
    if model is None:
        raise _err(source, "OpenSimDocument", "missing <Model>")
    gravity = _floats(model.findtext("gravity") or "0 -9.80665 0", 3, source, "Model/gravity")
    body_elems = _objects(model.find("BodySet"))
    if not body_elems:
        raise _err(source, "Model/BodySet", "no bodies")
    bodies = [_read_body(b, version, source) for b in body_elems]
    if version >= 40000:
        ground_elem = model.find("Ground")
        ground = ground_elem.get("name", "ground") if ground_elem is not None else "ground"
        bodies.insert(0, OsimBody(ground, 0.0, np.zeros(3), np.zeros((3, 3))))
    body_names = {b.name for b in bodies}
    joints = []
    if version < 40000:
        ground = ""
        for b in body_elems:
            jw = b.find("Joint")
            kids = list(jw) if jw is not None else []
            if not kids:
                if ground:
                    raise _err(source, f"Body {b.get('name')!r}", f"a second body without a joint (ground is {ground!r})")
                ground = b.get("name", "")
                continue
            joints.append(_read_joint(kids[0], version, source, b.get("name", ""), body_names, urdf_skeleton))
    else:
        for j in _objects(model.find("JointSet")):
            joints.append(_read_joint(j, version, source, None, body_names, urdf_skeleton))
    markers = []
    for mk in _objects(model.find("MarkerSet")):
        w = f"Marker {mk.get('name')!r}"
        body = _socket_body(mk.findtext("socket_parent_frame") or mk.findtext("body") or "")
        if body not in body_names:
            raise _err(source, w, f"body {body!r} is not a body")
        markers.append(Marker(mk.get("name", ""), body, _floats(mk.findtext("location"), 3, source, f"{w}/location"),
                              (mk.findtext("fixed") or "").strip().lower() == "true"))
    muscles = []
    for f in _objects(model.find("ForceSet")):
        if f.tag in MUSCLE_CLASSES or f.tag.endswith("Muscle") or "Muscle_" in f.tag:
            muscles.append(_read_muscle(f, version, source, urdf_skeleton))
    coordinate_names = tuple(c.name for j in joints for c in j.coordinates)
    couplers, unread, point_constraints, weld_constraints = _read_constraints(model, source, coordinate_names,
                                                                              urdf_skeleton, body_names, ground)
    for mu in muscles:
        for p in mu.path_points:
            if p.functions is not None and p.coordinate is not None and p.coordinate not in coordinate_names:
                raise _err(source, f"{mu.class_name} {mu.name!r}/GeometryPath/{p.kind} {p.name!r}",
                           f"coordinate {p.coordinate!r} is not a coordinate of the model")
    frames = [e for e in [model.find("Ground")] if e is not None] + body_elems
    wrap_objects = () if urdf_skeleton else _read_wrap_objects(frames, source)
    names = {w.name for w in wrap_objects}
    for mu in muscles:
        for pw in mu.path_wraps:
            if pw.wrap_object not in names:
                raise _err(source, f"{mu.class_name} {mu.name!r}/GeometryPath/PathWrapSet/PathWrap {pw.name!r}/"
                                   "wrap_object", f"{pw.wrap_object!r} is not a wrap object of the model "
                                                  f"(wrap objects: {sorted(names)})")
    m = OsimModel(model.get("name", ""), source, version, gravity, ground, tuple(bodies), tuple(joints),
                  tuple(markers), tuple(muscles), couplers, unread,
                  skipped=tuple(_skipped_elements(model, frames, not urdf_skeleton)),
                  point_constraints=point_constraints, weld_constraints=weld_constraints,
                  wrap_objects=wrap_objects)
    body_transforms(m)          # every joint reachable from ground
    coupler_order(m)            # no coordinate set twice, no cycle
    return _with_forces(m, model, source, urdf_skeleton)


def load_osim(path: str | Path, urdf_skeleton: bool = True) -> OsimModel:
    """Read an .osim file (errors name the file; ``urdf_skeleton`` as in :func:`parse_osim`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise OsimError(f"{p}: no such .osim file") from None
    except OSError as exc:
        raise OsimError(f"{p}: cannot read: {exc}") from None
    return parse_osim(text, str(p), urdf_skeleton)
