"""The joint types arm_dynamics.osim reads with ``urdf_skeleton=False`` besides Weld/Pin/Custom:
ScapulothoracicJoint, SliderJoint, UniversalJoint, BallJoint, FreeJoint, EllipsoidJoint,
GimbalJoint, PlanarJoint.

Each is checked against OpenSim 4.6 (``data/joint_reference.json`` and the models
``data/joints/<JointType>.osim``, made by ``tools/opensim/joint_reference.py``: two bodies, a
weld and the joint under test between rotated offset frames, the default and 12 random poses):
every body's transform in ground within 1e-9 m and 1e-9 rad (the angle of R_ref⁻¹ R);
measured at most 2.2e-16 m and 2.4e-16 rad (round-off). With the default ``urdf_skeleton=True`` and
in the URDF they are refused with the message they have always had. Scaled by
:func:`arm_dynamics.osim_scaling.scale_tree`, an EllipsoidJoint's and a ScapulothoracicJoint's
radii (and winging axis origin) and body transforms are OpenSim's ``Model.scale`` (1e-15
relative, 1e-9 m).
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import (GENERAL_JOINTS, SUPPORTED_JOINTS, OsimError, body_transforms, mobilizer_transform,
                               parse_osim, require_urdf_skeleton)
from arm_dynamics.osim_scaling import read_tree, scale_tree, tree_text
from arm_dynamics.urdf import osim_to_urdf

DATA = Path(__file__).parent / "data"
REF = json.loads((DATA / "joint_reference.json").read_text(encoding="utf-8"))["joints"]
KINDS = tuple(REF)
POS_TOL = 1e-9      # m
ROT_TOL = 1e-9      # rad


def _text(kind: str) -> str:
    return (DATA / REF[kind]["osim"]).read_text(encoding="utf-8")


def _angle(r_ref: np.ndarray, r: np.ndarray) -> float:
    """The rotation angle (rad) of r_ref⁻¹ r, accurate near 0 (from the skew part)."""
    d = r_ref.T @ r
    s = 0.5 * np.linalg.norm([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]])
    return math.atan2(s, 0.5 * (np.trace(d) - 1.0))


def test_every_joint_type_of_the_slice_is_read():
    assert set(KINDS) == set(GENERAL_JOINTS) - set(SUPPORTED_JOINTS)


@pytest.mark.parametrize("kind", KINDS)
def test_body_transforms_match_opensim(kind):
    ref = REF[kind]
    m = parse_osim(_text(kind), f"{kind}.osim", urdf_skeleton=False)
    joint = next(j for j in m.joints if j.name == ref["joint"])
    assert joint.type == kind
    assert [c.name for c in joint.coordinates] == ref["coordinates"]
    assert {c.name: c.motion_type for c in joint.coordinates} == ref["motion_types"]
    worst_p = worst_r = 0.0
    for pose in ref["poses"]:
        x = body_transforms(m, pose["q"])
        for body, x_ref in pose["X_GB"].items():
            x_ref = np.array(x_ref)
            worst_p = max(worst_p, float(np.max(np.abs(x[body][:3, 3] - x_ref[:3, 3]))))
            worst_r = max(worst_r, _angle(x_ref[:3, :3], x[body][:3, :3]))
    assert worst_p < POS_TOL and worst_r < ROT_TOL, (worst_p, worst_r)
    assert body_transforms(m)["link"] == pytest.approx(np.array(ref["poses"][0]["X_GB"]["link"]), abs=POS_TOL)


def test_scapulothoracic_parameters_and_the_ellipsoid_surface():
    m = parse_osim(_text("ScapulothoracicJoint"), "st.osim", urdf_skeleton=False)
    (joint,) = [j for j in m.joints if j.type == "ScapulothoracicJoint"]
    np.testing.assert_array_equal(joint.parameters["radii"], [0.07, 0.16, 0.09])
    np.testing.assert_array_equal(joint.parameters["winging_origin"], [-0.012, 0.021])
    np.testing.assert_array_equal(joint.parameters["winging_direction"], [0.37])
    assert joint.transform == ()
    rng = np.random.default_rng(3)
    r = joint.parameters["radii"]
    for _ in range(20):
        q = dict(zip([c.name for c in joint.coordinates], rng.uniform(-1.2, 1.2, 3).tolist() + [0.0]))
        x = mobilizer_transform(joint, q)
        # without winging the joint frame M lies on the ellipsoid whose radii are along F's x, y, z
        assert np.sum((x[:3, 3] / r) ** 2) == pytest.approx(1.0, abs=1e-14)
        # winging turns M about an axis through the winging origin, leaving that point in place
        q["scapula_winging"] = 0.8
        xw = mobilizer_transform(joint, q)
        o = np.array([-0.012, 0.021, 0.0, 1.0])
        d = np.array([-math.sin(0.37), math.cos(0.37), 0.0])
        np.testing.assert_allclose(xw @ o, x @ o, rtol=0, atol=1e-15)
        np.testing.assert_allclose(xw[:3, :3] @ d, x[:3, :3] @ d, rtol=0, atol=1e-15)


def test_omitted_winging_properties_are_opensims_zero():
    text = re.sub(r"<scapula_winging_axis_origin>.*?</scapula_winging_axis_origin>", "", _text("ScapulothoracicJoint"))
    text = re.sub(r"<scapula_winging_axis_direction>.*?</scapula_winging_axis_direction>", "", text)
    (joint,) = [j for j in parse_osim(text, "st.osim", urdf_skeleton=False).joints if j.type == "ScapulothoracicJoint"]
    np.testing.assert_array_equal(joint.parameters["winging_origin"], [0.0, 0.0])
    np.testing.assert_array_equal(joint.parameters["winging_direction"], [0.0])


@pytest.mark.parametrize("kind", KINDS)
def test_refused_as_before_by_default_and_by_the_urdf(kind):
    name = REF[kind]["joint"]
    message = (rf"^{kind}\.osim: {kind} '{name}': unsupported joint type {kind} "
               r"\(supported: WeldJoint, PinJoint, CustomJoint\)$")
    with pytest.raises(OsimError, match=message):
        parse_osim(_text(kind), f"{kind}.osim")
    m = parse_osim(_text(kind), f"{kind}.osim", urdf_skeleton=False)
    with pytest.raises(OsimError, match=message):
        require_urdf_skeleton(m)
    with pytest.raises(OsimError, match=message):
        osim_to_urdf(m)


@pytest.mark.parametrize("kind", ["EllipsoidJoint", "ScapulothoracicJoint"])
def test_scaling_scales_the_radii_as_opensim(kind):
    ref = REF[kind]["scaled"]
    tree = read_tree(DATA / REF[kind]["osim"])
    m = parse_osim(tree_text(scale_tree(tree, ref["factors"], source=kind)), kind, urdf_skeleton=False)
    (joint,) = [j for j in m.joints if j.type == kind]
    np.testing.assert_allclose(joint.parameters["radii"], ref["radii"], rtol=1e-15, atol=0)
    if kind == "ScapulothoracicJoint":       # OpenSim 4.6 scales it by the child's factors
        np.testing.assert_allclose(joint.parameters["winging_origin"], ref["winging_origin"], rtol=1e-15, atol=0)
    for pose in ref["poses"]:
        x = body_transforms(m, pose["q"])
        for body, x_ref in pose["X_GB"].items():
            np.testing.assert_allclose(x[body], np.array(x_ref), rtol=0, atol=POS_TOL, err_msg=body)


def _edit(kind: str, old: str, new: str) -> str:
    text = _text(kind)
    assert text.count(old) == 1, old
    return text.replace(old, new)


def _drop_coordinate(kind: str, name: str) -> str:
    return re.sub(rf'<Coordinate name="{name}">.*?</Coordinate>', "", _text(kind), flags=re.S)


ST = "ScapulothoracicJoint 'scapulothoracicjoint_joint'"
RADII = "<thoracic_ellipsoid_radii_x_y_z>0.070000000000000007 0.16 0.089999999999999997</thoracic_ellipsoid_radii_x_y_z>"


@pytest.mark.parametrize("text, message", [
    (lambda: _edit("BallJoint", "<BallJoint name", "<ScrewJoint name").replace("</BallJoint>", "</ScrewJoint>"),
     r"m\.osim: ScrewJoint 'balljoint_joint': unsupported joint type ScrewJoint \(supported: WeldJoint, PinJoint, "
     r"CustomJoint, SliderJoint, UniversalJoint, BallJoint, FreeJoint, EllipsoidJoint, ScapulothoracicJoint, "
     r"GimbalJoint, PlanarJoint\)$"),
    (lambda: _drop_coordinate("FreeJoint", "free_q5"),
     r"m\.osim: FreeJoint 'freejoint_joint': a FreeJoint has 6 coordinates, got 5$"),
    (lambda: _drop_coordinate("ScapulothoracicJoint", "scapula_winging"),
     rf"m\.osim: {ST}: a ScapulothoracicJoint has 4 coordinates, got 3$"),
    (lambda: _edit("ScapulothoracicJoint", RADII, ""),
     rf"m\.osim: {ST}: missing <thoracic_ellipsoid_radii_x_y_z>$"),
    (lambda: _edit("ScapulothoracicJoint", RADII, RADII.replace("0.16", "-0.16")),
     rf"m\.osim: {ST}/thoracic_ellipsoid_radii_x_y_z: the radii must be positive and finite"),
    (lambda: _edit("ScapulothoracicJoint", RADII, RADII.replace("0.16", "NaN")),
     rf"m\.osim: {ST}/thoracic_ellipsoid_radii_x_y_z: the radii must be positive and finite"),
    (lambda: _edit("ScapulothoracicJoint", "-0.012 0.021000000000000001", "-0.012 0.021 0"),
     rf"m\.osim: {ST}/scapula_winging_axis_origin: expected 2 numbers"),
    (lambda: _edit("ScapulothoracicJoint", ">0.37<", ">inf<"),
     rf"m\.osim: {ST}/scapula_winging_axis_direction: not finite"),
    (lambda: _edit("EllipsoidJoint", "<radii_x_y_z>0.050000000000000003 0.11", "<radii_x_y_z>0 0.11"),
     r"m\.osim: EllipsoidJoint 'ellipsoidjoint_joint'/radii_x_y_z: the radii must be positive and finite"),
    (lambda: _edit("SliderJoint", "</coordinates>", "</coordinates><reverse>true</reverse>"),
     r"m\.osim: SliderJoint 'sliderjoint_joint': reverse = true is not supported$"),
])
def test_errors_name_the_element(text, message):
    with pytest.raises(OsimError, match=message):
        parse_osim(text(), "m.osim", urdf_skeleton=False)
