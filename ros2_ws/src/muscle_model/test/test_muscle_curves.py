"""Thelen 2003 and Millard 2012 curves against OpenSim 4.6 (P ch. 2, P 2.5-2.9).

Reference values: ``test/data/opensim_mtu_reference.json``, written by
``tools/opensim/mtu_reference.py`` with OpenSim 4.6 (not needed here).

Tolerance 1e-6 (absolute, on normalized forces/velocities and their slopes), the brief's
bound. Why it is safe and meaningful: both sides evaluate the same closed forms / Bézier
polynomials in double precision; OpenSim solves X(u) = x to 100·eps (UTOL of
SmoothSegmentedFunction) and so do we, so values agree to ~1e-13 (measured ≤ 4e-14; slopes
≤ 2e-11, the tendon's steep linear part). The Thelen slopes of f_L, f_PE and f_V are central
differences of OpenSim values with h = 1e-6 (f_V: 1e-5): truncation h²·|f'''| ≲ 1e-10,
round-off eps/h ≈ 1e-10 (measured ≤ 2e-8 for f_V, whose steps are in fv, not ṽ).
"""
import json
from pathlib import Path

import numpy as np
import pytest

from muscle_model import millard2012_curves as millard
from muscle_model import thelen2003_curves as thelen
from muscle_model.curve_sets import CURVE_SETS, curve_set
from muscle_model.quintic_bezier import bezier_derivative, bezier_value, corner_control_points

REF = json.loads((Path(__file__).parent / "data" / "opensim_mtu_reference.json").read_text())
TOL = 1e-6

MILLARD = {
    "active_force_length": (millard.active_force_length, millard.active_force_length_derivative),
    "fiber_force_length": (millard.passive_force_length, millard.passive_force_length_derivative),
    "tendon_force_length": (millard.tendon_force_length, millard.tendon_force_length_derivative),
    "force_velocity": (millard.force_velocity, millard.force_velocity_derivative),
    "force_velocity_inverse": (millard.force_velocity_inverse,
                               millard.force_velocity_inverse_derivative),
    "muscle_force_velocity_inverse": (millard.muscle_force_velocity_inverse,
                                      millard.muscle_force_velocity_inverse_derivative),
}


@pytest.mark.parametrize("name", sorted(MILLARD))
def test_millard_default_curves_match_opensim(name):
    ref = REF["millard2012"][name]
    x = np.array(ref["x"])
    value, derivative = MILLARD[name]
    assert np.max(np.abs(value(x) - ref["value"])) < TOL
    assert np.max(np.abs(derivative(x) - ref["derivative"])) < TOL


def test_millard_samples_cover_both_extrapolations():
    # the grids reach past the Bézier domain on both sides, where OpenSim extrapolates linearly
    for name, curve in millard.default_curves().items():
        x = REF["millard2012"][name]["x"]
        assert min(x) < curve.x_start and max(x) > curve.x_end, name


def test_millard_parameters_are_opensims_defaults():
    p = REF["millard2012"]["parameters"]
    assert p["active_force_length"] == pytest.approx([0.4441, 0.73, 1.8123, 0.8616, 0.1])
    assert p["fiber_force_length"] == pytest.approx([0.0, 0.7, 0.2, 2.0 / 0.7, 0.75])
    assert p["tendon_force_length"] == pytest.approx([0.049, 1.375 / 0.049, 2.0 / 3.0, 0.5])


def test_millard_key_points():
    assert millard.active_force_length(1.0) == pytest.approx(1.0, abs=1e-12)
    assert millard.active_force_length_derivative(1.0) == pytest.approx(0.0, abs=1e-9)
    assert millard.active_force_length(0.2) == pytest.approx(0.1)          # floor f_L ≥ 0.1
    assert millard.passive_force_length(1.7) == pytest.approx(1.0, abs=1e-12)
    assert millard.tendon_force_length(1.049) == pytest.approx(1.0, abs=1e-12)
    assert millard.tendon_force_length(1.0) == 0.0
    assert millard.force_velocity(0.0) == pytest.approx(1.0, abs=1e-12)
    assert millard.force_velocity(-1.0) == pytest.approx(0.0, abs=1e-12)
    assert millard.force_velocity(1.0) == pytest.approx(1.4, abs=1e-12)
    assert millard.force_velocity_inverse(1.0) == pytest.approx(0.0, abs=1e-12)


def test_bezier_curves_are_c1_at_segment_joins():
    # the chained corners share end points and end slopes (C², footnote 5 of P 2.1.2)
    for curve in millard.default_curves().values():
        for i in range(len(curve.x_points) - 1):
            xj = curve.x_points[i, 5]
            h = 1e-7 * max(1.0, abs(xj))
            assert curve.value(xj - h) == pytest.approx(curve.value(xj + h), abs=1e-5)
            assert curve.derivative(xj - h) == pytest.approx(curve.derivative(xj + h), abs=1e-4)


def test_corner_control_points_and_bezier_derivative():
    x, y = corner_control_points(0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 0.5)
    assert (x[0], y[0], x[5], y[5]) == (0.0, 0.0, 1.0, 1.0)
    u = np.linspace(0.0, 1.0, 11)
    # slope dy/dx at the ends is the lines' slope
    s = bezier_derivative(u, y) / bezier_derivative(u, x)
    assert s[0] == pytest.approx(0.0, abs=1e-12) and s[-1] == pytest.approx(3.0)
    h = 1e-6
    fd = (bezier_value(u[1:-1] + h, x) - bezier_value(u[1:-1] - h, x)) / (2 * h)
    assert np.allclose(fd, bezier_derivative(u[1:-1], x), atol=1e-8)
    with pytest.raises(ValueError):
        corner_control_points(0.0, 0.0, 1.0, 1.0, 1.0, 1.0 + 1e-3, 0.5)     # not a corner


def test_thelen_properties_are_opensim_46_defaults():
    p = REF["thelen2003"]["properties"]
    d = thelen.DEFAULT
    for name in ("FmaxTendonStrain", "FmaxMuscleStrain", "KshapeActive", "KshapePassive", "Af",
                 "Flen", "fv_linear_extrap_threshold"):
        assert getattr(d, name) == pytest.approx(p[name]), name


def test_thelen_force_length_curves_match_opensim():
    ref = REF["thelen2003"]["force_length"]
    x = np.array(ref["x"])
    assert np.max(np.abs(thelen.active_force_length(x) - ref["active"])) < TOL
    assert np.max(np.abs(thelen.active_force_length_derivative(x) - ref["active_derivative"])) < TOL
    assert np.max(np.abs(thelen.passive_force_length(x) - ref["passive"])) < TOL
    assert np.max(np.abs(thelen.passive_force_length_derivative(x)
                         - ref["passive_derivative"])) < TOL


def test_thelen_tendon_curve_matches_opensim():
    ref = REF["thelen2003"]["tendon_force_length"]
    x = np.array(ref["x"])
    assert np.max(np.abs(thelen.tendon_force_length(x) - ref["value"])) < TOL
    assert np.max(np.abs(thelen.tendon_force_length_derivative(x) - ref["derivative"])) < TOL
    assert min(x) < 1.0 and max(x) - 1.0 > thelen._tendon_constants(thelen.DEFAULT)[0]


def test_thelen_force_velocity_and_inverse_match_opensim():
    ref = REF["thelen2003"]["force_velocity"]
    a, f, v = (np.array(ref[k]) for k in ("activation", "fv", "velocity"))
    dv = np.array(ref["dvelocity_dfv"])
    assert np.max(np.abs(thelen.force_velocity_inverse(f, a) - v)) < TOL
    assert np.max(np.abs(thelen.force_velocity(v, a) - f)) < TOL
    assert np.max(np.abs(thelen.force_velocity_inverse_derivative(f, a) - dv)) < TOL
    assert np.max(np.abs(thelen.force_velocity_derivative(v, a) - 1.0 / dv)) < TOL
    assert f.max() > 0.95 * 1.4                       # the eccentric extrapolation is sampled


def test_thelen_force_velocity_is_the_exact_inverse_including_extrapolation():
    a = np.array([0.01, 0.3, 1.0])[:, None]
    f = np.linspace(0.0, 2.0, 81)[None, :]
    back = thelen.force_velocity(thelen.force_velocity_inverse(f, a), a)
    assert np.max(np.abs(back - f)) < 1e-12
    assert np.all(thelen.force_velocity(-2.0, a) == 0.0)     # OpenSim: max(0, fv)


@pytest.mark.parametrize("name", sorted(CURVE_SETS))
def test_curve_sets_compose_named_curves(name):
    c = curve_set(name)
    assert c.name == name
    x = np.linspace(0.6, 1.4, 5)
    assert c.active_force_length(x).shape == (5,)
    assert c.force_velocity(np.zeros(5), np.full(5, 0.5)) == pytest.approx(np.ones(5))
    with pytest.raises(KeyError, match="known"):
        curve_set("hill1938")


@pytest.mark.parametrize("name", sorted(CURVE_SETS))
def test_with_derivative_equals_value_and_derivative(name):
    """The ``*_with_derivative`` functions (one Bézier inversion for Millard) return what the
    separate value and derivative functions return: exactly, except Thelen's f_V derivative
    (closed form there, 1/(dṽ/df) in ``force_velocity_derivative``: rounding, 1e-12)."""
    c = curve_set(name)
    x = np.linspace(0.3, 1.9, 161)            # past both ends of the Bézier domains
    v = np.linspace(-1.2, 1.2, 161)
    a = np.linspace(0.01, 1.0, 161)
    for both, value, derivative in (
            (c.active_force_length_with_derivative, c.active_force_length,
             c.active_force_length_derivative),
            (c.passive_force_length_with_derivative, c.passive_force_length,
             c.passive_force_length_derivative)):
        y, d = both(x)
        np.testing.assert_array_equal(y, value(x))
        np.testing.assert_array_equal(d, derivative(x))
    lt = np.linspace(0.98, 1.06, 161)
    y, d = c.tendon_force_length_with_derivative(lt)
    np.testing.assert_array_equal(y, c.tendon_force_length(lt))
    np.testing.assert_array_equal(d, c.tendon_force_length_derivative(lt))
    y, d = c.force_velocity_with_derivative(v, a)
    np.testing.assert_array_equal(y, c.force_velocity(v, a))
    np.testing.assert_allclose(d, c.force_velocity_derivative(v, a), rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", sorted(CURVE_SETS))
def test_mtu_curves_together_equal_the_curves(name):
    """``mtu_curves_with_derivatives`` (Millard: the four curves inverted in one Newton
    iteration) equals the curves one by one, to rounding (1e-13: the joint iteration may
    stop one step later for a point, at the 4 ε tolerance on x)."""
    c = curve_set(name)
    shape = (3, 41)                            # any shape, as the backward-Euler solver uses
    l = np.linspace(0.3, 1.9, 123).reshape(shape)
    v = np.linspace(-1.2, 1.2, 123).reshape(shape)
    a = np.linspace(0.01, 1.0, 41)
    lt = np.linspace(0.98, 1.06, 123).reshape(shape)
    got = c.mtu_curves_with_derivatives(l, v, a, lt)
    want = (c.active_force_length(l), c.active_force_length_derivative(l),
            c.passive_force_length(l), c.passive_force_length_derivative(l),
            c.force_velocity(v, a), c.force_velocity_derivative(v, a),
            c.tendon_force_length(lt), c.tendon_force_length_derivative(lt))
    for g, w in zip(got, want):
        assert g.shape == shape
        np.testing.assert_allclose(g, w, rtol=1e-13, atol=1e-13)
