"""OpenSim Function classes read from .osim XML (arm_dynamics.osim_functions) against OpenSim 4.6.

The reference data (``data/function_reference.json``) is made by
``tools/opensim/function_reference.py`` in the OpenSim side venv: each function's XML as
OpenSim writes it, and OpenSim's ``calcValue`` / ``calcDerivative`` (order 1, 2) of what
OpenSim reads back from that XML, at points below, at, just inside, between and on the knots
and above them; and a one-joint model whose TransformAxes hold such functions.

Tolerance: |ours − OpenSim| ≤ 1e-12·|OpenSim| + 1e-15. The arithmetic is OpenSim's, statement
for statement, so the two agree to round-off; on the machine the data was made on they agree
bit for bit (a different compiler contracting a·b + c into one fused multiply-add could
change the last bits, hence the tolerance rather than equality). numpy only, no OpenSim.
"""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim_functions import (Constant, LinearFunction, MultiplierFunction, OsimFunctionError,
                                         PiecewiseConstantFunction, PiecewiseLinearFunction, PolynomialFunction,
                                         SimmSpline, function_element, parse_function, parse_function_xml)
from neuromuscular_common.errors import BadInput

DATA = Path(__file__).parent / "data" / "function_reference.json"
RTOL, ATOL = 1e-12, 1e-15
CLASSES = {"Constant": Constant, "LinearFunction": LinearFunction, "PolynomialFunction": PolynomialFunction,
           "SimmSpline": SimmSpline, "PiecewiseLinearFunction": PiecewiseLinearFunction,
           "PiecewiseConstantFunction": PiecewiseConstantFunction, "MultiplierFunction": MultiplierFunction}


@pytest.fixture(scope="module")
def ref() -> dict:
    return json.loads(DATA.read_text(encoding="utf-8"))


def _close(got: np.ndarray, want, what: str) -> None:
    np.testing.assert_allclose(got, np.asarray(want, dtype=float), rtol=RTOL, atol=ATOL, err_msg=what)


def test_reference_covers_every_kind(ref):
    names = {c["name"] for c in ref["functions"]}
    assert {"simm_2", "simm_3", "simm_5", "simm_12", "natural_cubic_spline_5", "multiplier_simm_5"} <= names
    assert {f"polynomial_deg{d}" for d in range(5)} <= names
    assert {c["class_read"] for c in ref["functions"]} == set(CLASSES)


def test_values_and_derivatives_match_opensim(ref):
    for case in ref["functions"]:
        f = parse_function_xml(case["xml"], "ref.xml")
        assert isinstance(f, CLASSES[case["class_read"]]), case["name"]
        x = np.array(case["x"])
        _close(f.value(x), case["value"], f"{case['name']} value")
        _close(f(x), case["value"], f"{case['name']} __call__")
        _close(f.derivative(x, 1), case["d1"], f"{case['name']} d1")
        _close(f.derivative(x, 2), case["d2"], f"{case['name']} d2")


def test_natural_cubic_spline_is_read_as_opensim_reads_it(ref):
    case = next(c for c in ref["functions"] if c["name"] == "natural_cubic_spline_5")
    assert case["class_read"] == "SimmSpline"          # OpenSim 4 renames the class on reading
    f = parse_function_xml(case["xml"])
    assert isinstance(f, SimmSpline) and f.tag == "NaturalCubicSpline"


def test_transform_axes_of_an_opensim_written_model(ref):
    root = ET.fromstring(ref["model"]["osim"])
    axes = {ta.get("name"): ta for ta in root.iter("TransformAxis")}
    for want in ref["model"]["axes"]:
        ta = axes[want["name"]]
        assert (ta.findtext("coordinates") or "").split() == want["coordinates"]
        fn = function_element(ta)
        assert fn is not None and fn.get("name") == "function"         # OpenSim 4: <Class name="function">
        f = parse_function(fn, "model.osim", f"TransformAxis {want['name']!r}")
        assert type(f).__name__ == want["class"]
        x = np.array(want["x"])
        _close(f.value(x), want["value"], want["name"])
        _close(f.derivative(x, 1), want["d1"], want["name"])
        _close(f.derivative(x, 2), want["d2"], want["name"])


def test_opensim3_wrapped_form_and_multiplier_inner_function():
    ta = ET.fromstring("<TransformAxis name='translation1'><coordinates>knee</coordinates><axis>1 0 0</axis>"
                       "<function><SimmSpline><x>0 1 2</x><y>0 1 0</y></SimmSpline></function></TransformAxis>")
    f = parse_function(function_element(ta))
    assert isinstance(f, SimmSpline)
    # three knots: the parabola through them (zero third derivative at both ends)
    x = np.linspace(0.0, 2.0, 9)
    np.testing.assert_allclose(f(x), x * (2.0 - x), rtol=0, atol=1e-15)
    m = parse_function_xml("<MultiplierFunction><SimmSpline name='function'><x>0 1 2</x><y>0 1 0</y></SimmSpline>"
                           "<scale>2</scale></MultiplierFunction>")
    np.testing.assert_allclose(m(x), 2.0 * x * (2.0 - x), rtol=0, atol=1e-15)


# ---------------------------------------------------------------- OpenSim's semantics, on their own

def test_simm_spline_end_conditions_reproduce_a_cubic_and_extrapolate_linearly():
    # Four or more knots: the end third derivatives come from the cubic through the end knots,
    # so any cubic is reproduced exactly (a natural spline would not: it has f'' = 0 at the ends).
    x = np.array([-1.0, -0.3, 0.2, 0.9, 1.4, 2.0])
    cubic = np.poly1d([0.4, -0.7, 0.2, 0.1])
    f = SimmSpline(x, cubic(x))
    t = np.linspace(-1.0, 2.0, 61)
    np.testing.assert_allclose(f(t), cubic(t), rtol=0, atol=1e-13)
    np.testing.assert_allclose(f.derivative(t, 1), cubic.deriv(1)(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.derivative(t, 2), cubic.deriv(2)(t), rtol=0, atol=1e-11)
    out = np.array([-3.0, 2.5, 10.0])
    ends = np.where(out < 0, -1.0, 2.0)
    np.testing.assert_allclose(f(out), cubic(ends) + (out - ends) * cubic.deriv(1)(ends), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(f.derivative(out, 2), 0.0)
    two = SimmSpline([0.0, 2.0], [1.0, 2.0])
    np.testing.assert_allclose(two([-1.0, 1.0, 3.0]), [0.5, 1.5, 2.5], rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="order 3 > 2"):
        f.derivative(t, 3)


def test_shapes_scalars_and_nan():
    f = parse_function_xml("<SimmSpline><x>0 1 2 3</x><y>0 1 0 2</y></SimmSpline>")
    grid = np.linspace(-1.0, 4.0, 12).reshape(3, 4)
    assert f(grid).shape == (3, 4) and f.derivative(grid, 2).shape == (3, 4)
    np.testing.assert_array_equal(f(grid).ravel(), f(grid.ravel()))
    assert np.shape(f(1.5)) == () and float(f(1.5)) == float(f(np.array([1.5]))[0])
    for g in (f, PiecewiseConstantFunction([0.0, 1.0], [1.0, 2.0]), PiecewiseLinearFunction([0.0, 1.0], [1.0, 2.0]),
              PolynomialFunction((1.0, 2.0)), MultiplierFunction(f, 2.0)):
        assert np.isnan(g(np.array([np.nan, 0.5]))[0]), g
    assert Constant(0.5)(np.zeros(3)).tolist() == [0.5] * 3


# ---------------------------------------------------------------- errors name the element

@pytest.mark.parametrize("xml, where, message", [
    ("<StepFunction name='function'><start_value>0</start_value></StepFunction>",
     "StepFunction", "unsupported function StepFunction (supported: Constant, LinearFunction"),
    ("<MultiplierFunction><function><GCVSpline/></function><scale>2</scale></MultiplierFunction>",
     "MultiplierFunction/GCVSpline", "unsupported function GCVSpline"),
    ("<MultiplierFunction><scale>2</scale></MultiplierFunction>", "MultiplierFunction", "missing <function>"),
    ("<MultiplierFunction><function><Constant><value>1</value></Constant></function></MultiplierFunction>",
     "MultiplierFunction", "missing <scale>"),
    ("<SimmSpline><x>0 1 2</x></SimmSpline>", "SimmSpline", "missing <y>"),
    ("<SimmSpline><x>0 1 2</x><y>0 1</y></SimmSpline>", "SimmSpline", "3 x values but 2 y values"),
    ("<SimmSpline><x>0</x><y>0</y></SimmSpline>", "SimmSpline", "1 points: at least 2 are needed"),
    ("<NaturalCubicSpline><x>0 2 1</x><y>0 1 2</y></NaturalCubicSpline>", "NaturalCubicSpline/x",
     "x must be strictly increasing"),
    ("<PiecewiseLinearFunction><x>0 1 1</x><y>0 1 2</y></PiecewiseLinearFunction>", "PiecewiseLinearFunction/x",
     "strictly increasing"),
    ("<PiecewiseConstantFunction><x/><y/></PiecewiseConstantFunction>", "PiecewiseConstantFunction",
     "0 points: at least 1"),
    ("<SimmSpline><x>0 a</x><y>0 1</y></SimmSpline>", "SimmSpline/x", "not numbers: '0 a'"),
    ("<SimmSpline><x>0 1</x><y>0 nan</y></SimmSpline>", "SimmSpline/y", "not finite"),
    ("<LinearFunction><coefficients>1 2 3</coefficients></LinearFunction>", "LinearFunction/coefficients",
     "3 coefficients: only a LinearFunction of one argument"),
    ("<PolynomialFunction><coefficients></coefficients></PolynomialFunction>", "PolynomialFunction/coefficients",
     "no coefficients"),
    ("<Constant name='function'/>", "Constant", "missing <value>"),
    ("<Constant><value>1 2</value></Constant>", "Constant/value", "expected one number"),
])
def test_bad_function_elements_name_file_and_path(xml, where, message):
    axis = "CustomJoint 'knee'/SpatialTransform/TransformAxis 'translation1'"
    with pytest.raises(OsimFunctionError) as exc:
        parse_function(ET.fromstring(xml), "bad.osim", axis)
    assert str(exc.value).startswith(f"bad.osim: {axis}/{where}: "), str(exc.value)
    assert message in str(exc.value)
    assert isinstance(exc.value, BadInput)


def test_malformed_xml_names_the_source():
    with pytest.raises(OsimFunctionError, match="f.xml: not well-formed XML"):
        parse_function_xml("<SimmSpline>", "f.xml")
