"""TransformAxis functions in arm_dynamics.osim: any supported function of one coordinate, on
rotations and translations, with ``urdf_skeleton=False``; the URDF refusals unchanged by default.

The kinematics of a model with spline, multiplier, polynomial and piecewise-linear axes (one
rotational and one translational coordinate, poses inside and outside the knots) are checked
against OpenSim 4.6's body transform (``data/function_reference.json``, made by
``tools/opensim/function_reference.py``): 1e-14 m / 1e-14 per matrix entry, measured 2e-16.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import (LinearFunction, OsimError, body_transforms, load_osim, parse_osim,
                               require_urdf_skeleton)
from arm_dynamics.osim_functions import MultiplierFunction, PolynomialFunction, SimmSpline
from arm_dynamics.urdf import osim_to_urdf

ROOT = Path(__file__).resolve().parents[4]
DATA = Path(__file__).parent / "data" / "function_reference.json"
MODELS = (ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim", ROOT / "models/opensim-arm26/arm26.osim")
SPLINE_REFUSAL = (r"fa\.osim: CustomJoint 'hinge_slide'/SpatialTransform/TransformAxis 'rotation1'/SimmSpline: "
                  r"unsupported function: only a LinearFunction of one coordinate \(slope ±1\) is supported")


@pytest.fixture(scope="module")
def model_ref() -> dict:
    return json.loads(DATA.read_text(encoding="utf-8"))["model"]


def test_function_axes_match_opensim_body_transforms(model_ref):
    m = parse_osim(model_ref["osim"], "fa.osim", urdf_skeleton=False)
    (joint,) = m.joints
    kinds = [type(a.function) for a in joint.transform]
    assert kinds[:2] == [SimmSpline, PolynomialFunction] and kinds[3] is MultiplierFunction
    assert joint.transform[4].kind == "translation" and joint.transform[4].coordinate == "slide"
    # OpenSim 4.6 reports flex Coupled (its rotation is a spline) and slide Translational
    assert [c.motion_type for c in joint.coordinates] == ["coupled", "translational"]
    assert np.isnan(joint.transform[0].slope) and not joint.transform[0].is_linear
    for pose in model_ref["poses"]:
        x = body_transforms(m, {"flex": pose["flex"], "slide": pose["slide"]})["link"]
        np.testing.assert_allclose(x, np.array(pose["X_GB"]), rtol=0, atol=1e-14, err_msg=str(pose))


def test_by_default_the_refusal_is_unchanged_and_moves_to_the_urdf(model_ref):
    with pytest.raises(OsimError, match=SPLINE_REFUSAL):
        parse_osim(model_ref["osim"], "fa.osim")
    m = parse_osim(model_ref["osim"], "fa.osim", urdf_skeleton=False)
    with pytest.raises(OsimError, match=SPLINE_REFUSAL):
        require_urdf_skeleton(m)
    with pytest.raises(OsimError, match=SPLINE_REFUSAL):
        osim_to_urdf(m)


@pytest.mark.parametrize("path", MODELS, ids=lambda p: p.parent.name)
def test_shipped_models_read_the_same_either_way(path):
    strict, general = load_osim(path), load_osim(path, urdf_skeleton=False)
    require_urdf_skeleton(general)
    assert osim_to_urdf(general) == osim_to_urdf(strict)
    for js, jg in zip(strict.joints, general.joints):
        for a, b in zip(js.transform, jg.transform):
            assert (a.name, a.coordinate, a.slope, a.offset) == (b.name, b.coordinate, b.slope, b.offset)
            assert a.is_linear and (a.coordinate is None or a.function == LinearFunction(a.slope, a.offset))
    rng = np.random.default_rng(7)
    q = {c.name: float(rng.uniform(*c.range)) for c in strict.coordinates}
    xs, xg = body_transforms(strict, q), body_transforms(general, q)
    for name in xs:
        np.testing.assert_array_equal(xs[name], xg[name])


MINI = """<?xml version="1.0"?>
<OpenSimDocument Version="40000"><Model name="mini"><Ground name="ground"/>
 <BodySet><objects><Body name="link"><mass>1</mass><mass_center>0 0 0</mass_center>
  <inertia>0.1 0.1 0.1 0 0 0</inertia></Body></objects></BodySet>
 <JointSet><objects><CustomJoint name="j">
  <socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/link</socket_child_frame>
  <coordinates>{coords}</coordinates>
  <SpatialTransform>{axes}</SpatialTransform></CustomJoint></objects></JointSet>
</Model></OpenSimDocument>"""
Q = '<Coordinate name="{0}"><default_value>0</default_value><range>-1 1</range></Coordinate>'


def _axis(name: str, coords: str, function: str, axis: str = "1 0 0") -> str:
    return f'<TransformAxis name="{name}"><coordinates>{coords}</coordinates><axis>{axis}</axis>{function}</TransformAxis>'


def _mini(axes: list[str], coords=("q",)) -> str:
    return MINI.format(coords="".join(Q.format(c) for c in coords), axes="".join(axes))


LIN = '<LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction>'


def test_translation_driven_by_a_coordinate():
    text = _mini([_axis("rotation1", "", '<Constant name="function"><value>0</value></Constant>'),
                  _axis("translation1", "q", LIN, "0 1 0")])
    with pytest.raises(OsimError, match=r"m\.osim: CustomJoint 'j'/SpatialTransform/TransformAxis 'translation1': "
                                        r"translation driven by coordinate 'q': only rotations may be coordinate-driven"):
        parse_osim(text, "m.osim")
    m = parse_osim(text, "m.osim", urdf_skeleton=False)
    np.testing.assert_allclose(body_transforms(m, {"q": 0.3})["link"][:3, 3], [0.0, 0.3, 0.0], rtol=0, atol=0)


def test_one_coordinate_on_several_axes_and_a_scaled_spline():
    spline = ('<MultiplierFunction name="function"><function><SimmSpline name="f"><x>-1 0 1</x><y>0 0.5 0</y>'
              "</SimmSpline></function><scale>2</scale></MultiplierFunction>")
    text = _mini([_axis("rotation1", "q", LIN, "0 0 1"), _axis("translation1", "q", spline)])
    with pytest.raises(OsimError, match=r"TransformAxis 'translation1'/MultiplierFunction: unsupported function"):
        parse_osim(text, "m.osim")
    m = parse_osim(text, "m.osim", urdf_skeleton=False)
    x = body_transforms(m, {"q": 0.5})["link"]
    np.testing.assert_allclose(x[:3, 3], [2.0 * (0.5 - 0.5 * 0.25), 0.0, 0.0], rtol=0, atol=1e-15)
    with pytest.raises(OsimError, match=r"TransformAxis 'translation1'/MultiplierFunction: unsupported function"):
        require_urdf_skeleton(m)


def test_a_coordinate_on_two_linear_axes():
    text = _mini([_axis("rotation1", "q", LIN, "0 0 1"), _axis("rotation2", "q", LIN, "0 1 0")])
    two_axes = r"m\.osim: CustomJoint 'j'/Coordinate 'q': drives 2 transform axes: exactly one is supported"
    with pytest.raises(OsimError, match=two_axes):
        parse_osim(text, "m.osim")
    m = parse_osim(text, "m.osim", urdf_skeleton=False)
    assert m.coordinates[0].motion_type == "rotational"
    with pytest.raises(OsimError, match=two_axes):
        require_urdf_skeleton(m)


@pytest.mark.parametrize("axes, coords, message", [
    ([_axis("rotation1", "q", '<StepFunction name="function"/>')], ("q",),
     r"m\.osim: CustomJoint 'j'/SpatialTransform/TransformAxis 'rotation1'/StepFunction: unsupported function "
     r"StepFunction \(supported: Constant"),
    ([_axis("rotation1", "q", '<SimmSpline name="function"><x>0 1</x><y>0</y></SimmSpline>')], ("q",),
     r"TransformAxis 'rotation1'/SimmSpline: 2 x values but 1 y values"),
    ([_axis("rotation1", "q", "")], ("q",),
     r"TransformAxis 'rotation1': coordinate 'q' drives no function \(missing <function>\)"),
    ([_axis("rotation1", "", '<SimmSpline name="function"><x>0 1</x><y>0 1</y></SimmSpline>')], (),
     r"TransformAxis 'rotation1'/SimmSpline: an axis without a coordinate must be a Constant"),
    ([_axis("rotation1", "q p", LIN)], ("q", "p"), r"driven by 2 coordinates \['q', 'p'\]: only one is supported"),
    ([_axis("rotation1", "q", LIN)], ("q", "p"), r"CustomJoint 'j'/Coordinate 'p': drives no transform axis"),
])
def test_errors_of_the_general_reader_name_the_element(axes, coords, message):
    with pytest.raises(OsimError, match=message):
        parse_osim(_mini(axes, coords), "m.osim", urdf_skeleton=False)
