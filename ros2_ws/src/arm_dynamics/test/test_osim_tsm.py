"""The thoracoscapular shoulder model (``models/tsm-shoulder``) in the general reader
(``urdf_skeleton=False``), against OpenSim 4.6 (``data/tsm_reference.json``, made by
``tools/opensim/tsm_reference.py``).

The reference poses are open-chain: OpenSim set every coordinate without enforcing the AC
PointConstraint and never assembled, which is what :func:`body_transforms` computes (the
reader holds the constraint in ``OsimModel.point_constraints``, not enforced). Tolerance 1e-9 m / 1e-9 per rotation
matrix entry for the body frames, 1e-9 m for markers and path points (MovingPathPoints
included); measured: 4.4e-16 m and 7.8e-16 for the frames, 8.9e-16 m for markers and path
points. The AC constraint's gap p₂ − p₁ matches OpenSim's at those poses (4.4e-16 m), and
at OpenSim's assembled default pose it is closed (2.8e-17 m). Beyond its range a
MovingPathPoint's coordinate is clamped, as OpenSim's.

Also here: the reader's pieces the TSM needs, on small models — coordinate-free axes holding
a MultiplierFunction of a Constant, MovingPathPoints, the ``skipped`` list, a PointConstraint —
and that the default reader still refuses or leaves them unread as it always did.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import (OsimError, body_transforms, load_osim, parse_osim, path_point_location,
                               point_constraint_gap, require_urdf_skeleton)
from arm_dynamics.osim_functions import Constant, MultiplierFunction, SimmSpline
from arm_dynamics.scale_settings import model_marker_positions

ROOT = Path(__file__).resolve().parents[4]
TSM = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
DATA = Path(__file__).parent / "data" / "tsm_reference.json"
TOL = 1e-9


@pytest.fixture(scope="module")
def ref() -> dict:
    return json.loads(DATA.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def tsm():
    return load_osim(TSM, urdf_skeleton=False)


def test_the_tsm_loads_in_the_general_reader(tsm, ref):
    assert [j.type for j in tsm.joints] == ["CustomJoint", "CustomJoint", "ScapulothoracicJoint", "CustomJoint",
                                           "CustomJoint", "CustomJoint", "WeldJoint"]
    assert set(tsm.coordinate_names) == set(ref["coordinates"]) and len(tsm.coordinate_names) == 17
    for c in tsm.coordinates:
        assert c.range == tuple(ref["coordinates"][c.name]["range"])
        assert c.default_value == ref["coordinates"][c.name]["default"]
    assert len(tsm.markers) == 24 and len(tsm.muscles) == 33
    # the scaled translations of the sternoclavicular joint: MultiplierFunctions of Constant 0
    sc = next(j for j in tsm.joints if j.name == "sternoclavicular")
    t1 = next(a for a in sc.transform if a.name == "translation1")
    assert t1.coordinate is None and isinstance(t1.function, MultiplierFunction) and t1.offset == 0.0
    moving = [p for mu in tsm.muscles for p in mu.path_points if p.kind == "MovingPathPoint"]
    assert len(moving) == 5 and {p.coordinate for p in moving} == {"shoulder_elv"}
    assert all(np.isnan(p.location).all() and p.functions is not None for p in moving)
    (ac,) = tsm.point_constraints
    assert (ac.name, ac.body_1, ac.body_2, ac.enforced) == ("AC", "clavicle", "scapula", True)
    assert tsm.unread_constraints == () and tsm.couplers == ()
    skipped = dict(tsm.skipped)
    assert len(tsm.coordinate_actuators) == 17 and not any(k.startswith("ForceSet/") for k in skipped)
    # the wrap objects are read in the general reader (muscle_model.osim_paths uses them), not skipped
    assert not any("WrapObjectSet" in k for k in skipped)
    hhead = tsm.wrap_object("hhead")
    assert (hhead.kind, hhead.body, hhead.quadrant, hhead.active) == ("WrapSphere", "humerus", "all", True)


def test_body_frames_markers_and_path_points_match_opensim(tsm, ref):
    assert len(ref["poses"]) == 17
    for pose in ref["poses"]:
        x = body_transforms(tsm, pose["q"])
        assert set(x) == set(pose["X_GB"])
        for body, xr in pose["X_GB"].items():
            np.testing.assert_allclose(x[body], np.array(xr), rtol=0, atol=TOL, err_msg=body)
        markers = model_marker_positions(tsm, pose["q"])
        assert set(markers) == set(pose["markers"])
        for name, p in pose["markers"].items():
            np.testing.assert_allclose(markers[name], p, rtol=0, atol=TOL, err_msg=name)
        n = 0
        for mu in tsm.muscles:
            for pt in mu.path_points:
                xb = x[pt.body]
                g = xb[:3, :3] @ path_point_location(tsm, pt, pose["q"]) + xb[:3, 3]
                np.testing.assert_allclose(g, pose["path_points"][f"{mu.name}/{pt.name}"], rtol=0, atol=TOL,
                                           err_msg=f"{mu.name}/{pt.name}")
                n += 1
        assert n == len(pose["path_points"]) == 78


def test_the_ac_gap_matches_opensim_and_closes_at_its_assembled_pose(tsm, ref):
    (ac,) = tsm.point_constraints
    for pose in ref["poses"]:
        np.testing.assert_allclose(point_constraint_gap(tsm, ac, pose["q"]), pose["ac_gap"], rtol=0, atol=TOL)
    assert max(np.linalg.norm(p["ac_gap"]) for p in ref["poses"]) > 0.01        # open chain: the loop is open
    assembled = ref["assembled"]
    gap = point_constraint_gap(tsm, ac, assembled["q"])
    assert np.linalg.norm(gap) < assembled["assembly_accuracy"]              # measured 2.8e-17 m
    np.testing.assert_allclose(gap, assembled["ac_gap"], rtol=0, atol=TOL)


def test_a_moving_point_clamps_its_coordinate_to_its_range(tsm, ref):
    beyond = ref["beyond_range"]
    elv = next(c for c in tsm.coordinates if c.name == "shoulder_elv")
    assert beyond["q"]["shoulder_elv"] > elv.range[1]
    for mu in tsm.muscles:
        for pt in mu.path_points:
            key = f"{mu.name}/{pt.name}"
            if pt.kind != "MovingPathPoint":
                continue
            want = beyond["moving_points"][key]["body"]
            np.testing.assert_allclose(path_point_location(tsm, pt, beyond["q"]), want, rtol=0, atol=TOL)
            # unclamped, the spline would have moved on: the check has teeth
            assert np.abs(pt.location_at(beyond["q"]["shoulder_elv"]) - want).max() > 1e-5


TSM_REFUSAL = (r"TSM_subject_noWeight\.osim: CustomJoint 'ground_thorax'/SpatialTransform/TransformAxis "
               r"'translation1': translation driven by coordinate 'ground_thorax_tx': only rotations may be "
               r"coordinate-driven$")


def test_the_default_reader_still_refuses_the_tsm(tsm):
    with pytest.raises(OsimError, match=TSM_REFUSAL):
        load_osim(TSM)
    with pytest.raises(OsimError, match=TSM_REFUSAL):      # and so does the URDF skeleton's check
        require_urdf_skeleton(tsm)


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
    # the general reader reads the wrap sphere (WrapObject), so it is not skipped
    assert dict(m.skipped) == {"ForceSet/CoordinateActuator 'reserve'":       # on no coordinate
                               "an actuator no controller drives here (OpenSim applies no force without a control)",
                               "ProbeSet/JointInternalPowerProbe 'power'": "a probe (output only)"}
    assert m.wrap_object("ball").kind == "WrapSphere"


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
