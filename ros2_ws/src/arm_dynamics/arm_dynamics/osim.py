"""Read an OpenSim ``.osim`` model (XML only) into a plain model description.

The subset read is what the two shipped models use (``models/limblab-monkey-arm``, OpenSim
3.0 format, Version 30000; ``models/opensim-arm26``, OpenSim 4 format, Version 40000), see
SPEC §4 and ARCHITECTURE "Musculoskeletal models from OpenSim":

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
  the wrap objects on the path; the wrap geometry itself is not read).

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
a non-Constant function on an axis without a coordinate, an unsupported function class.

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
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from neuromuscular_common.errors import BadInput

from .osim_functions import (Constant, LinearFunction, OsimFunction, OsimFunctionError, function_element,
                             parse_function)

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


@dataclass(frozen=True)
class OsimBody:
    """A rigid body: mass (kg), centre of mass (m, body frame), inertia (kg m², about the CoM, body axes)."""

    name: str
    mass: float
    mass_center: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class Coordinate:
    """A generalized coordinate: ``range`` (lower, upper) in rad (m if translational)."""

    name: str
    default_value: float
    range: tuple[float, float]
    clamped: bool
    locked: bool
    motion_type: str = "rotational"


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
    """A marker fixed on ``body`` at ``location`` (m, body frame)."""

    name: str
    body: str
    location: np.ndarray


@dataclass(frozen=True)
class PathPoint:
    """A muscle path point on ``body`` (m, body frame); a ConditionalPathPoint is active while
    ``coordinate`` lies in ``range``."""

    name: str
    body: str
    location: np.ndarray
    kind: str = "PathPoint"
    coordinate: str | None = None
    range: tuple[float, float] | None = None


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


@dataclass(frozen=True)
class OsimModel:
    """The model description read from one .osim file (bodies include ground, mass 0)."""

    name: str
    source: str
    version: int
    gravity: np.ndarray
    ground: str
    bodies: tuple[OsimBody, ...]
    joints: tuple[OsimJoint, ...]
    markers: tuple[Marker, ...]
    muscles: tuple[Muscle, ...]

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


def _read_coordinate(c: ET.Element, source: str, where: str) -> Coordinate:
    name = c.get("name", "")
    rng = _floats(c.findtext("range"), 2, source, f"{where}/Coordinate {name!r}/range")
    motion = (c.findtext("motion_type") or "rotational").strip()
    return Coordinate(name, _float(c, "default_value", source, where, 0.0), (float(rng[0]), float(rng[1])),
                      _bool(c, "clamped"), _bool(c, "locked"), motion)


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
    ``model`` has an axis or coordinate the URDF skeleton cannot hold (module docstring)."""
    for j in model.joints:
        where = f"{j.type} {j.name!r}"
        if j.type not in SUPPORTED_JOINTS:
            raise _err(model.source, where, _unsupported_joint(j.type, SUPPORTED_JOINTS))
        if j.type == "CustomJoint":
            for ax in j.transform:
                _urdf_axis_check(model.source, f"{where}/SpatialTransform/TransformAxis {ax.name!r}", ax)
        _urdf_joint_check(model.source, where, j)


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
            raise _err(source, f"{w}/{fn.tag}", "an axis without a coordinate must be a Constant")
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
    coords = tuple(_read_coordinate(c, source, where) for c in coord_elems)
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


def _read_path_point(p: ET.Element, version: int, source: str, where: str) -> PathPoint:
    name = p.get("name", "")
    w = f"{where}/{p.tag} {name!r}"
    if p.tag not in ("PathPoint", "ConditionalPathPoint"):
        raise _err(source, w, f"unsupported path point type {p.tag}")
    body = _socket_body(p.findtext("socket_parent_frame") or p.findtext("body") or "")
    loc = _floats(p.findtext("location"), 3, source, f"{w}/location")
    if p.tag == "PathPoint":
        return PathPoint(name, body, loc)
    coord = (p.findtext("socket_coordinate") or p.findtext("coordinate") or "").strip()
    rng = _floats(p.findtext("range"), 2, source, f"{w}/range")
    return PathPoint(name, _socket_body(body), loc, p.tag, _socket_body(coord), (float(rng[0]), float(rng[1])))


def _read_muscle(m: ET.Element, version: int, source: str) -> Muscle:
    name = m.get("name", "")
    where = f"{m.tag} {name!r}"
    gp = m.find("GeometryPath")
    if gp is None:
        raise _err(source, where, "missing <GeometryPath>")
    points = tuple(_read_path_point(p, version, source, f"{where}/GeometryPath")
                   for p in _objects(gp.find("PathPointSet")))
    wraps = tuple((w.findtext("wrap_object") or "").strip() for w in _objects(gp.find("PathWrapSet")))
    return Muscle(name, m.tag, _float(m, "max_isometric_force", source, where),
                  _float(m, "optimal_fiber_length", source, where),
                  _float(m, "tendon_slack_length", source, where),
                  _float(m, "pennation_angle_at_optimal", source, where, 0.0), points, wraps)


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
        markers.append(Marker(mk.get("name", ""), body, _floats(mk.findtext("location"), 3, source, f"{w}/location")))
    muscles = []
    for f in _objects(model.find("ForceSet")):
        if f.tag in MUSCLE_CLASSES or f.tag.endswith("Muscle") or "Muscle_" in f.tag:
            muscles.append(_read_muscle(f, version, source))
    m = OsimModel(model.get("name", ""), source, version, gravity, ground, tuple(bodies), tuple(joints),
                  tuple(markers), tuple(muscles))
    body_transforms(m)          # every joint reachable from ground
    return m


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
