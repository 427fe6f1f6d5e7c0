"""OpenSim's WrapCylinder in numpy (muscle_model.path_cylinder) against independent answers:
the planar closed form, a numerically minimised polyline on the cylinder (the geodesic), the
switches of OpenSim's rules, and complex-step derivatives against finite differences."""
import numpy as np
import pytest
from scipy.optimize import minimize

from muscle_model.path_cylinder import (INSIDE, MANDATORY, NO_WRAP, WRAPPED, wrap_cylinder)

R, L = 0.01, 0.05


def _planar(p1, p2, around_minus_y=False):
    """Length of the path in the plane z = 0 from p1 to p2 around the circle of radius R:
    the two tangent lengths √(ρ² − R²) plus R × (the angle between p1 and p2 about the axis,
    the short way or through −y, less arccos(R/ρ1) + arccos(R/ρ2))."""
    r1, r2 = np.hypot(*p1[:2]), np.hypot(*p2[:2])
    gap = abs(np.arctan2(p2[1], p2[0]) - np.arctan2(p1[1], p1[0]))
    gap = min(gap, 2 * np.pi - gap)
    if around_minus_y:
        gap = 2 * np.pi - gap
    theta = gap - np.arccos(R / r1) - np.arccos(R / r2)
    return np.sqrt(r1 ** 2 - R ** 2) + np.sqrt(r2 ** 2 - R ** 2) + R * theta


def _brute_geodesic(p1, p2):
    """The shortest path p1 → T1 → (helix) → T2 → p2 with the tangent points at the angles
    of the planar tangents (p1 at angle φ1 and p2 at φ2 > φ1 about the axis, wrapping
    counter-clockwise: φ1 + arccos(R/ρ1), φ2 − arccos(R/ρ2)) and their heights minimised
    (scipy), the helix, the geodesic between two points of a cylinder, of length
    √((R Δφ)² + Δz²)."""
    f1 = np.arctan2(p1[1], p1[0]) + np.arccos(R / np.hypot(*p1[:2]))
    f2 = np.arctan2(p2[1], p2[0]) - np.arccos(R / np.hypot(*p2[:2]))

    def length(z):
        t1 = np.array([R * np.cos(f1), R * np.sin(f1), z[0]])
        t2 = np.array([R * np.cos(f2), R * np.sin(f2), z[1]])
        return (np.linalg.norm(p1 - t1) + np.hypot(R * (f2 - f1), z[1] - z[0])
                + np.linalg.norm(t2 - p2))

    res = minimize(length, [p1[2], p2[2]], method="Nelder-Mead",
                   options={"xatol": 1e-13, "fatol": 1e-16, "maxiter": 40000})
    return res.fun


def test_planar_wrap_is_the_tangent_arc_tangent_path():
    p1, p2 = np.array([0.03, 0.002, 0.0]), np.array([-0.025, 0.004, 0.0])
    action, length, r1, r2 = wrap_cylinder(p1[None], p2[None], R, L)
    assert action[0] == MANDATORY
    assert abs(length[0] - _planar(p1, p2)) < 1e-12
    np.testing.assert_allclose(np.hypot(r1[0, 0], r1[0, 1]), R, rtol=1e-12)
    assert abs(np.dot(p1 - r1[0], r1[0] * [1, 1, 0])) < 1e-15    # tangent at r1


@pytest.mark.parametrize("dz", [0.004, 0.02, -0.03])
def test_multi_wrap_length_is_the_geodesic(dz):
    """Several wrap objects (OpenSim iterates r1, r2 to tangency): the helical geodesic, here
    against the numerically minimised tangent-helix-tangent path."""
    p1, p2 = np.array([0.03, 0.003, -dz / 2]), np.array([-0.02, 0.005, dz / 2])
    action, length, r1, r2 = wrap_cylinder(p1[None], p2[None], R, 1.0)
    assert action[0] == MANDATORY
    ref = _brute_geodesic(p1, p2)
    assert abs(ref - length[0]) < 1e-11
    # the unrolled straight line: tangent lines p1 r1, r2 p2 and the helix have one slope
    d1 = np.linalg.norm((p1 - r1[0])[:2])
    assert abs((r1[0, 2] - p1[2]) / d1 - dz / (length[0] ** 2 - dz ** 2) ** 0.5) < 1e-12


def test_single_wrap_keeps_openSims_slid_points_and_is_not_shorter_than_the_geodesic():
    p1, p2 = np.array([0.03, -0.002, -0.01]), np.array([-0.025, -0.004, 0.012])
    _, geo, *_ = wrap_cylinder(p1[None], p2[None], R, L)
    _, single, *_ = wrap_cylinder(p1[None], p2[None], R, L, single_wrap=True)
    assert single[0] >= geo[0]
    assert single[0] - geo[0] < 1e-5


def test_no_wrap_cases():
    far = wrap_cylinder(np.array([[0.03, 0.02, 0.0]]), np.array([[-0.03, 0.02, 0.0]]), R, L)
    assert far[0][0] == NO_WRAP
    assert far[1][0] == pytest.approx(0.06, abs=1e-15)
    inside = wrap_cylinder(np.array([[0.005, 0.0, 0.0]]), np.array([[-0.03, 0.0, 0.0]]), R, L)
    assert inside[0][0] == INSIDE
    # the segment crosses the axis' line beyond the cylinder's length: both tangent points
    # beyond ±L/2
    beyond = wrap_cylinder(np.array([[0.03, 0.001, 0.2]]), np.array([[-0.03, 0.001, 0.2]]), R, L)
    assert beyond[0][0] == NO_WRAP
    # the segment stops short of the cylinder (t12 outside (0, 1))
    short = wrap_cylinder(np.array([[0.05, 0.001, 0.0]]), np.array([[0.02, 0.001, 0.0]]), R, L)
    assert short[0][0] == NO_WRAP


def test_constrained_quadrant_sends_the_path_round_the_active_side():
    """quadrant −y, both points on +y: OpenSim wraps (WRAPPED, no intersection needed) round
    −y, the long way; quadrant +y: the short way over +y."""
    p1, p2 = np.array([0.02, 0.001, 0.0]), np.array([-0.02, 0.001, 0.0])
    action, length, r1, _ = wrap_cylinder(p1[None], p2[None], R, L, "-y")
    assert action[0] == WRAPPED and r1[0, 1] < 0
    assert abs(length[0] - _planar(p1, p2, around_minus_y=True)) < 1e-12
    action, length, r1, _ = wrap_cylinder(p1[None], p2[None], R, L, "+y")
    assert action[0] == MANDATORY and r1[0, 1] > 0
    assert abs(length[0] - _planar(p1, p2)) < 1e-12
    # one point on the active side, the line not meeting the cylinder: wrapped if the line
    # passes the axis on the inactive side, else no wrap
    on = wrap_cylinder(np.array([[0.02, -0.001, 0.0]]), np.array([[-0.02, 0.03, 0.0]]), R, L,
                       "-y")
    assert on[0][0] == WRAPPED
    off = wrap_cylinder(np.array([[0.02, -0.02, 0.0]]), np.array([[0.04, 0.01, 0.0]]), R, L,
                        "-y")
    assert off[0][0] == NO_WRAP


@pytest.mark.parametrize("quadrant", ["all", "-y"])
def test_complex_step_is_the_finite_difference(quadrant):
    rng = np.random.default_rng(3)
    p1 = np.array([0.03, 0.003, -0.004])
    p2 = np.array([-0.02, 0.005, 0.006])
    for _ in range(5):
        v1, v2 = rng.normal(size=3), rng.normal(size=3)
        h = 1e-30
        _, lc, *_ = wrap_cylinder((p1 + 1j * h * v1)[None], (p2 + 1j * h * v2)[None], R, L,
                                  quadrant)
        e = 1e-7
        _, lp, *_ = wrap_cylinder((p1 + e * v1)[None], (p2 + e * v2)[None], R, L, quadrant)
        _, lm, *_ = wrap_cylinder((p1 - e * v1)[None], (p2 - e * v2)[None], R, L, quadrant)
        assert abs(np.imag(lc[0]) / h - (lp[0] - lm[0]) / (2 * e)) < 1e-8
        assert np.real(lc[0]) == wrap_cylinder(p1[None], p2[None], R, L, quadrant)[1][0]


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="quadrant"):
        wrap_cylinder(np.zeros((1, 3)), np.ones((1, 3)), R, L, "z")
    with pytest.raises(ValueError, match="radius"):
        wrap_cylinder(np.zeros((1, 3)), np.ones((1, 3)), -1.0, L)
