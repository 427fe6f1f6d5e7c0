"""OpenSim's WrapEllipsoid in numpy (muscle_model.path_wrap) on cases with known answers.

Against OpenSim itself: the wrapped paths of the packaged surrogates are checked on the
held-out OpenSim samples in test_path_surrogate.py (lengths within micrometres there)."""
import numpy as np
import pytest

from muscle_model.path_wrap import (ARC_SEGMENTS, PINNED, closest_point, wrap_ellipsoid)


def _brute_closest(u, a, n=400):
    """The closest of n × n points on the ellipsoid (longitude-latitude grid), then refined
    on a finer local grid: a reference to ~1e-6 of the semi-axes."""
    th, ph = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(-np.pi, np.pi, 2 * n))
    pts = np.stack([a[0] * np.sin(th) * np.cos(ph), a[1] * np.sin(th) * np.sin(ph),
                    a[2] * np.cos(th)], axis=-1).reshape(-1, 3)
    k = np.argmin(np.sum((pts - u) ** 2, axis=1))
    t0, p0 = th.reshape(-1)[k], ph.reshape(-1)[k]
    th, ph = np.meshgrid(t0 + np.linspace(-0.02, 0.02, 401), p0 + np.linspace(-0.02, 0.02, 401))
    pts = np.stack([a[0] * np.sin(th) * np.cos(ph), a[1] * np.sin(th) * np.sin(ph),
                    a[2] * np.cos(th)], axis=-1).reshape(-1, 3)
    return pts[np.argmin(np.sum((pts - u) ** 2, axis=1))]


@pytest.mark.parametrize("u", [[0.9, 0.5, -0.3], [2.0, -1.0, 0.5], [0.1, 0.05, 0.6],
                               [-0.4, 0.2, 0.1], [0.0, 0.0, 2.0]])
def test_closest_point_is_the_nearest_ellipsoid_point(u):
    """Inside and outside, against a dense search of the surface: on the surface, and no
    farther than the searched nearest (to its grid's resolution)."""
    a = np.array([1.3, 0.8, 1.0])
    u = np.array(u, float)
    x = closest_point(u[None], a)[0]
    assert abs(np.sum((x / a) ** 2) - 1.0) < 1e-12
    ref = _brute_closest(u, a)
    assert np.linalg.norm(x - u) <= np.linalg.norm(ref - u) + 1e-6
    np.testing.assert_allclose(x, ref, atol=2e-4)


def test_closest_point_with_a_pinned_axis_is_the_ellipse_solution():
    """Semi-axis PINNED × a on an axis where u is 0: the closest point of the ellipse of the
    other two (OpenSim's Frans technique), here an ellipse (1.3, 0.8) in x-y, inside point."""
    a = np.array([1.3, 0.8, 1.0])
    u = np.array([[0.5, 0.2, 0.0]])
    x = closest_point(u, np.array([[1.3, 0.8, PINNED * 1.3]]))[0]
    assert x[2] == 0.0
    phi = np.linspace(-np.pi, np.pi, 2_000_001)
    ell = np.stack([a[0] * np.cos(phi), a[1] * np.sin(phi)], axis=1)
    ref = ell[np.argmin(np.sum((ell - u[0, :2]) ** 2, axis=1))]
    np.testing.assert_allclose(x[:2], ref, atol=1e-5)


def test_wrap_over_a_sphere_is_the_great_circle_path():
    """A sphere of radius R (all semi-axes R) and p1, p2 on either side: the path lies in the
    plane of p1, p2 and the centre; length = the two tangent lengths √(|p|² − R²) plus the
    arc between the tangent points as ARC_SEGMENTS equal chords, 2 N R sin(θ / 2N), θ = the
    angle between p1 and p2 less arccos(R/|p1|) + arccos(R/|p2|)."""
    r = 0.01
    p1 = np.array([[0.03, 0.004, 0.001]])
    p2 = np.array([[-0.025, 0.006, -0.002]])
    wrapped, length = wrap_ellipsoid(p1, p2, [r, r, r])
    assert wrapped[0]
    n1, n2 = np.linalg.norm(p1), np.linalg.norm(p2)
    theta = (np.arccos(np.dot(p1[0], p2[0]) / (n1 * n2)) - np.arccos(r / n1) - np.arccos(r / n2))
    n = ARC_SEGMENTS
    expected = (np.sqrt(n1 ** 2 - r ** 2) + np.sqrt(n2 ** 2 - r ** 2)
                + 2 * n * r * np.sin(theta / (2 * n)))
    np.testing.assert_allclose(length[0], expected, rtol=0, atol=1e-12)


def test_no_wrap_when_the_segment_misses_or_starts_inside():
    """Straight (and not wrapped) when the line misses the ellipsoid, when both intersections
    are not between the points (the ellipsoid beyond p2), or when a point is inside."""
    a = [0.01, 0.006, 0.008]
    p1 = np.array([[0.03, 0.02, 0.0], [0.03, 0.0, 0.0], [0.005, 0.0, 0.0]])
    p2 = np.array([[-0.03, 0.02, 0.0], [0.015, 0.0, 0.0], [-0.03, 0.0, 0.0]])
    wrapped, length = wrap_ellipsoid(p1, p2, a)
    assert not wrapped.any()
    np.testing.assert_allclose(length, np.linalg.norm(p1 - p2, axis=1), rtol=0, atol=1e-15)


def test_wrapped_length_is_longer_than_straight_and_continuous_at_contact():
    """Moving p2 so that the line sinks into the ellipsoid: 0 excess where it touches, then
    growing continuously (no jump at contact)."""
    a = np.array([0.01, 0.006, 0.008])
    heights = np.linspace(0.0065, 0.004, 60)               # y of the line at x = 0
    p1 = np.stack([np.full_like(heights, 0.03), heights, np.zeros_like(heights)], axis=1)
    p2 = np.stack([np.full_like(heights, -0.03), heights, np.zeros_like(heights)], axis=1)
    wrapped, length = wrap_ellipsoid(p1, p2, a)
    excess = length - np.linalg.norm(p1 - p2, axis=1)
    assert not wrapped[0] and wrapped[-1]
    assert np.all(excess >= -1e-15) and np.all(np.diff(excess) >= -1e-12)
    assert np.max(np.diff(excess)) < 1e-5      # m per step of 42 µm: no jump
