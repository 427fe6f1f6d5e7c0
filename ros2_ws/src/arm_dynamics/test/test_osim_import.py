"""OpenSim import (arm_dynamics.osim) and the URDF of the skeleton (arm_dynamics.urdf).

Reference numbers are OpenSim 4.6's own (tools/opensim/skeleton_reference.py, committed as
test/data/skeleton_reference_<model>.json); OpenSim is not needed here. Bounds: the file's
numbers are read exactly (OpenSim reports the same doubles), so masses, CoMs and inertias are
compared to 1e-15 and arm26's joint frames to 1e-12 (round-off of the Euler rotations).
OpenSim 4.6's upgrade of the macaque's 3.0 file rounds joint orientations to 6 significant
digits (ulnar_radial orientation_in_parent 0.03551583 → 0.0355158, 0.01308997 → 0.01309; seen
with PhysicalOffsetFrame.get_orientation), so OpenSim's macaque is off the file by up to 3e-8
in rotation entries: its frames and body transforms are compared to 1e-7 (we read the file).
"""

UPGRADE_ROUNDING = 1e-7
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import (OsimError, body_transforms, joint_frame_transforms, load_osim, parse_osim,
                               rotation_about, rotation_xyz_body_fixed)
from arm_dynamics.urdf import osim_to_urdf, rpy_from_matrix

ROOT = Path(__file__).resolve().parents[4]
DATA = Path(__file__).resolve().parent / "data"
MODELS = {
    "limblab-monkey-arm": ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim",
    "opensim-arm26": ROOT / "models/opensim-arm26/arm26.osim",
}


def _ref(name: str) -> dict:
    return json.loads((DATA / f"skeleton_reference_{name}.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module", params=sorted(MODELS))
def loaded(request):
    return request.param, load_osim(MODELS[request.param]), _ref(request.param)


def test_both_models_load_with_what_their_readmes_list():
    monkey = load_osim(MODELS["limblab-monkey-arm"])
    assert monkey.version == 30000 and monkey.ground == "ground"
    assert monkey.coordinate_names == ("shoulder_adduction", "shoulder_rotation", "shoulder_flexion",
                                       "elbow_flexion", "radial_pronation", "wrist_flexion", "wrist_abduction")
    assert len(monkey.bodies) == 11 and len(monkey.markers) == 13 and len(monkey.muscles) == 39
    assert sum(len(m.path_points) for m in monkey.muscles) == 135        # 134 + 1 conditional
    cond = [p for m in monkey.muscles for p in m.path_points if p.kind == "ConditionalPathPoint"]
    assert [(p.name, p.body, p.coordinate, p.range) for p in cond] == [
        ("flex_digit_profundus-P2", "radius", "radial_pronation", (-1.5708, 0.352382))]
    assert {m.class_name for m in monkey.muscles} == {"Schutte1993Muscle_Deprecated"}
    shoulder = next(j for j in monkey.joints if j.name == "shoulder")
    rot = [(a.coordinate, tuple(a.axis)) for a in shoulder.transform if a.coordinate]
    assert rot == [("shoulder_adduction", (1, 0, 0)), ("shoulder_rotation", (0, 1, 0)),
                   ("shoulder_flexion", (0, 0, 1))]                    # R_S = Rx Ry Rz (P ch. 2)
    arm26 = load_osim(MODELS["opensim-arm26"])
    assert arm26.version == 40000 and arm26.coordinate_names == ("r_shoulder_elev", "r_elbow_flex")
    assert [m.name for m in arm26.muscles] == ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]
    tri = arm26.muscles[0]
    assert (tri.class_name, tri.max_isometric_force, tri.optimal_fiber_length, tri.tendon_slack_length,
            tri.pennation_angle_at_optimal) == ("Thelen2003Muscle", 798.52, 0.134, 0.143, 0.20943951)
    assert tri.wrap_objects == ("TRI", "TRIlonghh", "TRIlongglen")
    assert arm26.coordinates[0].range == (-1.57079633, 3.14159265)


def test_bodies_equal_what_opensim_reports(loaded):
    _, model, ref = loaded
    np.testing.assert_allclose(model.gravity, ref["gravity"], rtol=0, atol=1e-15)
    assert set(ref["bodies"]) == {b.name for b in model.bodies} - {model.ground}
    for name, r in ref["bodies"].items():
        b = model.body(name)
        assert b.mass == pytest.approx(r["mass"], abs=1e-15)
        np.testing.assert_allclose(b.mass_center, r["mass_center"], rtol=0, atol=1e-15)
        np.testing.assert_allclose(b.inertia, r["inertia"], rtol=0, atol=1e-15)


def test_joint_frames_equal_what_opensim_reports(loaded):
    _, model, ref = loaded
    assert [j.name for j in model.joints] == list(ref["joints"])
    for j in model.joints:
        r = ref["joints"][j.name]
        assert (j.type, j.parent_body, j.child_body) == (r["type"], r["parent_body"], r["child_body"])
        x_pf, x_bm = joint_frame_transforms(j)
        tol = UPGRADE_ROUNDING if model.version < 40000 else 1e-12
        np.testing.assert_allclose(x_pf, r["parent_frame_in_body"], rtol=0, atol=tol)
        np.testing.assert_allclose(x_bm, r["child_frame_in_body"], rtol=0, atol=tol)


def test_numpy_kinematics_equal_opensim_body_transforms(loaded):
    _, model, ref = loaded
    tol = UPGRADE_ROUNDING if model.version < 40000 else 1e-12
    for s in ref["samples"]:
        x = body_transforms(model, dict(zip(model.coordinate_names, s["q"])))
        for body, t in s["body_in_ground"].items():
            np.testing.assert_allclose(x[body], t, rtol=0, atol=tol)


def test_urdf_has_one_revolute_per_coordinate_limits_and_inertias(loaded):
    _, model, _ = loaded
    root = ET.fromstring(osim_to_urdf(model))
    rev = {j.get("name"): j for j in root.findall("joint") if j.get("type") == "revolute"}
    assert set(rev) == set(model.coordinate_names)
    for c in model.coordinates:
        lim = rev[c.name].find("limit")
        assert (float(lim.get("lower")), float(lim.get("upper"))) == c.range
    links = {lk.get("name"): lk for lk in root.findall("link")}
    for b in model.bodies:
        inertial = links[b.name].find("inertial")
        if b.mass == 0.0 and not b.inertia.any():
            assert inertial is None
            continue
        assert float(inertial.find("mass").get("value")) == b.mass
        assert [float(v) for v in inertial.find("origin").get("xyz").split()] == list(b.mass_center)
        i = inertial.find("inertia")
        got = [float(i.get(k)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")]
        assert got == [b.inertia[0, 0], b.inertia[1, 1], b.inertia[2, 2], b.inertia[0, 1],
                       b.inertia[0, 2], b.inertia[1, 2]]


def test_rpy_round_trip():
    e = np.eye(3)
    for angles in ([0.3, -0.2, 1.1], [0.0355, 0.0, 0.0131], [-2.0, 1.2, 3.0]):
        r = rotation_xyz_body_fixed(np.array(angles))
        roll, pitch, yaw = rpy_from_matrix(r)
        back = rotation_about(e[2], yaw) @ rotation_about(e[1], pitch) @ rotation_about(e[0], roll)
        np.testing.assert_allclose(back, r, rtol=0, atol=1e-15)


# ---------------------------------------------------------------- errors name file and element

def test_missing_file_names_the_file(tmp_path):
    missing = tmp_path / "nope.osim"
    with pytest.raises(OsimError, match="nope.osim: no such .osim file"):
        load_osim(missing)


def _arm26_text() -> str:
    return MODELS["opensim-arm26"].read_text(encoding="utf-8")


def test_unsupported_joint_type_names_file_and_joint():
    text = _arm26_text().replace('<CustomJoint name="r_elbow">', '<BallJoint name="r_elbow">', 1)
    text = text.replace("</CustomJoint>\n\t\t\t</objects>\n\t\t</JointSet>", "</BallJoint>\n\t\t\t</objects>\n\t\t</JointSet>")
    with pytest.raises(OsimError, match=r"bad\.osim: BallJoint 'r_elbow': unsupported joint type BallJoint"):
        parse_osim(text, "bad.osim")


def test_spline_in_a_spatial_transform_names_the_axis():
    text = _arm26_text()
    start = text.index('<LinearFunction name="function">', text.index('<CustomJoint name="r_elbow">'))
    end = text.index("</LinearFunction>", start) + len("</LinearFunction>")
    text = text[:start] + '<SimmSpline name="function"><x>0 1</x><y>0 1</y></SimmSpline>' + text[end:]
    with pytest.raises(OsimError, match=r"bad\.osim: CustomJoint 'r_elbow'/SpatialTransform/"
                                        r"TransformAxis 'rotation1'/SimmSpline: unsupported function"):
        parse_osim(text, "bad.osim")


def test_malformed_xml_and_unknown_body_name_the_file():
    with pytest.raises(OsimError, match="x.osim: not well-formed XML"):
        parse_osim("<OpenSimDocument><Model>", "x.osim")
    text = _arm26_text()
    start = text.index("<socket_parent_frame>", text.index('<Marker name="r_humerus_epicondyle">'))
    end = text.index("</socket_parent_frame>", start)
    text = text[:start] + "<socket_parent_frame>/bodyset/femur" + text[end:]
    with pytest.raises(OsimError, match=r"bad\.osim: Marker 'r_humerus_epicondyle': body 'femur'"):
        parse_osim(text, "bad.osim")


PIN_MODEL = """<?xml version="1.0"?>
<OpenSimDocument Version="40000"><Model name="pin_test">
 <gravity>0 -9.81 0</gravity><Ground name="ground"/>
 <BodySet><objects><Body name="link"><mass>1.5</mass><mass_center>0 -0.2 0.01</mass_center>
  <inertia>0.02 0.003 0.02 0.001 0 0</inertia></Body></objects></BodySet>
 <JointSet><objects><{tag} name="hinge">
  <socket_parent_frame>ground_offset</socket_parent_frame><socket_child_frame>link_offset</socket_child_frame>
  <coordinates><Coordinate name="theta"><default_value>0.1</default_value><range>-1 2</range></Coordinate></coordinates>
  <frames><PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent>
    <translation>0.1 0.5 0</translation><orientation>0.3 0.2 -0.4</orientation></PhysicalOffsetFrame>
   <PhysicalOffsetFrame name="link_offset"><socket_parent>/bodyset/link</socket_parent>
    <translation>0 0.05 0</translation><orientation>0 0 0.25</orientation></PhysicalOffsetFrame></frames>
  {transform}</{tag}></objects></JointSet>
 <MarkerSet><objects><Marker name="tip"><socket_parent_frame>/bodyset/link</socket_parent_frame>
  <location>0.01 -0.4 0.02</location></Marker></objects></MarkerSet>
</Model></OpenSimDocument>"""
CUSTOM_Z = """<SpatialTransform>
 <TransformAxis name="rotation1"><coordinates>theta</coordinates><axis>0 0 1</axis>
  <LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
 <TransformAxis name="rotation2"><coordinates/><axis>0 1 0</axis><Constant name="function"><value>0</value></Constant></TransformAxis>
 <TransformAxis name="rotation3"><coordinates/><axis>1 0 0</axis><Constant name="function"><value>0</value></Constant></TransformAxis>
 <TransformAxis name="translation1"><coordinates/><axis>1 0 0</axis><Constant name="function"><value>0</value></Constant></TransformAxis>
 <TransformAxis name="translation2"><coordinates/><axis>0 1 0</axis><Constant name="function"><value>0</value></Constant></TransformAxis>
 <TransformAxis name="translation3"><coordinates/><axis>0 0 1</axis><Constant name="function"><value>0</value></Constant></TransformAxis>
</SpatialTransform>"""


def test_pin_joint_equals_a_custom_joint_about_z_and_the_urdf():
    from arm_dynamics import rigid_body as rb

    pin_model = parse_osim(PIN_MODEL.format(tag="PinJoint", transform=""), "pin.osim")
    custom = parse_osim(PIN_MODEL.format(tag="CustomJoint", transform=CUSTOM_Z), "custom.osim")
    for theta in (-0.7, 0.1, 1.3):
        a = body_transforms(pin_model, {"theta": theta})["link"]
        b = body_transforms(custom, {"theta": theta})["link"]
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-15)
        body = rb.from_osim(pin_model)
        tip = a @ np.array([0.01, -0.4, 0.02, 1.0])
        np.testing.assert_allclose(rb.marker_positions(body, np.array([theta]))[0], tip[:3], rtol=0, atol=1e-15)
