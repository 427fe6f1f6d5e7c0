"""The general reader's pieces the thoracoscapular shoulder model (TSM) needs, on small
models: coordinate-free axes holding a MultiplierFunction of a Constant, MovingPathPoints,
the ``skipped`` list; and that the default reader still refuses them with the messages it
always gave.
"""
from __future__ import annotations

import numpy as np
import pytest

from arm_dynamics.osim import OsimError, body_transforms, parse_osim, path_point_location, point_constraint_gap
from arm_dynamics.osim_functions import Constant, MultiplierFunction, SimmSpline


# ---------------------------------------------------------------- small models

MINI = """<?xml version="1.0"?>
<OpenSimDocument Version="40000"><Model name="mini"><Ground name="ground"/>
 <BodySet><objects><Body name="link"><mass>1</mass><mass_center>0 0 0</mass_center>
  <inertia>0.1 0.1 0.1 0 0 0</inertia>
  <WrapObjectSet><objects><WrapSphere name="ball"><radius>0.02</radius></WrapSphere></objects></WrapObjectSet>
 </Body></objects></BodySet>
 <JointSet><objects><CustomJoint name="j">
  <socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/link</socket_child_frame>
  <coordinates><Coordinate name="q"><range>-1 1</range><default_value>0.2</default_value></Coordinate></coordinates>
  <SpatialTransform>
   <TransformAxis name="rotation1"><coordinates>q</coordinates><axis>0 0 1</axis>
    <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
   <TransformAxis name="translation1"><coordinates></coordinates><axis>1 0 0</axis>{free}</TransformAxis>
  </SpatialTransform></CustomJoint></objects></JointSet>
 <ConstraintSet><objects><PointConstraint name="pc"><socket_body_1>/ground</socket_body_1>
  <socket_body_2>{body_2}</socket_body_2><location_body_1>0.4 0 0</location_body_1>
  <location_body_2>0.1 0 0</location_body_2></PointConstraint></objects></ConstraintSet>
 <ForceSet><objects><Thelen2003Muscle name="m"><max_isometric_force>10</max_isometric_force>
  <optimal_fiber_length>0.1</optimal_fiber_length><tendon_slack_length>0.2</tendon_slack_length>
  <GeometryPath><PathPointSet><objects>
   <PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame><location>0 0.1 0</location></PathPoint>
   {point}
  </objects></PathPointSet></GeometryPath></Thelen2003Muscle>
  <CoordinateActuator name="reserve"/></objects></ForceSet>
 <ProbeSet><objects><JointInternalPowerProbe name="power"/></objects></ProbeSet>
</Model></OpenSimDocument>"""
FREE = ('<MultiplierFunction name="function"><function><MultiplierFunction><function><Constant><value>0.3</value>'
        '</Constant></function><scale>2</scale></MultiplierFunction></function><scale>0.5</scale></MultiplierFunction>')
SPLINE = "<SimmSpline><x>-1 0 1</x><y>0.01 0.02 0.05</y></SimmSpline>"
MOVING = (f'<MovingPathPoint name="i"><socket_parent_frame>/bodyset/link</socket_parent_frame>'
          f'<socket_x_coordinate>/jointset/j/{{x}}</socket_x_coordinate>'
          f'<socket_y_coordinate>/jointset/j/q</socket_y_coordinate>'
          f'<socket_z_coordinate>/jointset/j/q</socket_z_coordinate>'
          f'<x_location>{SPLINE}</x_location><y_location><Constant><value>-0.04</value></Constant></y_location>'
          f'</MovingPathPoint>')


def _mini(free=FREE, point=MOVING.format(x="q"), body_2="/bodyset/link"):
    return MINI.format(free=free, point=point, body_2=body_2)


def test_a_coordinate_free_axis_may_hold_a_multiplier_of_a_constant():
    m = parse_osim(_mini(point=""), "m.osim", urdf_skeleton=False)
    ax = m.joints[0].transform[1]
    assert ax.coordinate is None and ax.offset == pytest.approx(0.3) and isinstance(ax.function, MultiplierFunction)
    x = body_transforms(m, {"q": 0.4})["link"]
    np.testing.assert_allclose(x[:3, 3], [0.3, 0.0, 0.0], rtol=0, atol=1e-15)
    # by default refused as before
    with pytest.raises(OsimError, match=r"m\.osim: CustomJoint 'j'/SpatialTransform/TransformAxis 'translation1'/"
                                        r"MultiplierFunction: an axis without a coordinate must be a Constant$"):
        parse_osim(_mini(point=""), "m.osim")


def test_a_coordinate_free_axis_of_an_argument_function_is_refused():
    free = f'<MultiplierFunction name="function"><function>{SPLINE}</function><scale>2</scale></MultiplierFunction>'
    with pytest.raises(OsimError, match=r"TransformAxis 'translation1'/MultiplierFunction: an axis without a "
                                        r"coordinate must be a Constant, or a MultiplierFunction of one"):
        parse_osim(_mini(free=free, point=""), "m.osim", urdf_skeleton=False)


def test_a_moving_path_point_is_read_with_its_functions():
    m = parse_osim(_mini(), "m.osim", urdf_skeleton=False)
    (mu,) = m.muscles
    pt = mu.path_points[1]
    assert (pt.kind, pt.body, pt.coordinate) == ("MovingPathPoint", "link", "q")
    assert isinstance(pt.functions[0], SimmSpline) and pt.functions[1] == Constant(-0.04)
    assert pt.functions[2] == Constant(0.0)               # OpenSim's default z_location
    spline = pt.functions[0]
    np.testing.assert_allclose(path_point_location(m, pt, {"q": 0.5}), [spline.value(0.5), -0.04, 0.0])
    np.testing.assert_allclose(path_point_location(m, pt), [spline.value(0.2), -0.04, 0.0])     # default q
    np.testing.assert_allclose(path_point_location(m, pt, {"q": 3.0}), [0.05, -0.04, 0.0])      # clamped to 1
    assert dict(m.skipped) == {"ForceSet/CoordinateActuator 'reserve'": "a force this reader does not model",
                               "Body 'link'/WrapObjectSet/WrapSphere 'ball'":
                                   "wrap geometry not read by this reader (muscle paths keep its name)",
                               "ProbeSet/JointInternalPowerProbe 'power'": "a probe (output only)"}


def test_moving_path_point_errors_name_the_element():
    with pytest.raises(OsimError, match=r"m\.osim: Thelen2003Muscle 'm'/GeometryPath/MovingPathPoint 'i': "
                                        r"unsupported path point type MovingPathPoint$"):
        parse_osim(_mini(free=""), "m.osim")                   # the default reader, as before
    with pytest.raises(OsimError, match=r"GeometryPath/MovingPathPoint 'i': x, y and z location depend on "
                                        r"coordinates \['p', 'q', 'q'\]"):
        parse_osim(_mini(point=MOVING.format(x="p")), "m.osim", urdf_skeleton=False)
    bad = MOVING.format(x="q").replace("/jointset/j/q", "/jointset/j/r")
    with pytest.raises(OsimError, match=r"Thelen2003Muscle 'm'/GeometryPath/MovingPathPoint 'i': coordinate 'r' "
                                        r"is not a coordinate of the model"):
        parse_osim(_mini(point=bad), "m.osim", urdf_skeleton=False)


def test_a_point_constraint_is_read_not_enforced():
    m = parse_osim(_mini(), "m.osim", urdf_skeleton=False)
    (pc,) = m.point_constraints
    assert (pc.name, pc.body_1, pc.body_2, pc.enforced) == ("pc", "ground", "link", True)
    assert m.unread_constraints == () and "ConstraintSet/PointConstraint 'pc'" not in dict(m.skipped)
    np.testing.assert_allclose(point_constraint_gap(m, pc, {"q": 0.0}), [0.0, 0.0, 0.0], atol=1e-15)
    # open-chain: the pose is not assembled, the gap is what the coordinates give
    np.testing.assert_allclose(point_constraint_gap(m, pc, {"q": np.pi / 2}), [-0.1, 0.1, 0.0], atol=1e-15)
    default = parse_osim(_mini(free="", point=""), "m.osim")     # by default unread, as before
    assert default.point_constraints == () and default.unread_constraints == (("PointConstraint", "pc"),)
    with pytest.raises(OsimError, match=r"m\.osim: ConstraintSet/PointConstraint 'pc'/socket_body_2: "
                                        r"'/bodyset/link/offset' is not a body or ground"):
        parse_osim(_mini(body_2="/bodyset/link/offset"), "m.osim", urdf_skeleton=False)
