"""OpenSim's WrapSphere and WrapTorus in numpy (muscle_model.path_sphere, path_torus), alone and
with a cylinder in one path (path_multiwrap), against OpenSim 4.6 and against closed forms.

The OpenSim data (``data/opensim_sphere_torus_wraps.json``, models in ``data/wraps/``) are
made by ``tools/opensim/sphere_torus_wraps.py``: per pose the muscles' lengths, their
``computeMomentArm`` about each coordinate, and every body's frame and its velocity per unit
coordinate speed. The geometry here is evaluated in those frames (so this checks the wrap
objects, not the kinematics); moment arms are −∂l/∂q by complex step along the recorded
velocities."""
import json
from pathlib import Path

import numpy as np
import pytest

from muscle_model.path_cylinder import INSIDE, MANDATORY, NO_WRAP, WRAPPED
from muscle_model.path_multiwrap import path_length, path_lengths
from muscle_model.path_sphere import quadrant_axis, wrap_sphere
from muscle_model.path_torus import closest_circle_point, wrap_torus

DATA = Path(__file__).resolve().parent / "data" / "opensim_sphere_torus_wraps.json"
H = 1e-30


@pytest.fixture(scope="module")
def reference():
    return json.loads(DATA.read_text())


@pytest.fixture(autouse=True)
def opensim_stale_wrap_points():
    """These tests compare with OpenSim 4.6: its stale wrap-point locations on
    (path_multiwrap.STALE_WRAP_POINTS, off by default)."""
    import muscle_model.path_multiwrap as pm
    pm.STALE_WRAP_POINTS = True
    yield
    pm.STALE_WRAP_POINTS = False


def _skew(w):
    z = np.zeros(w.shape[:-1])
    return np.stack([np.stack([z, -w[..., 2], w[..., 1]], -1),
                     np.stack([w[..., 2], z, -w[..., 0]], -1),
                     np.stack([-w[..., 1], w[..., 0], z], -1)], -2)


def _inputs(model: dict, muscle: str, direction: int | None = None):
    """(points (n, N, 3), objects) of ``path_lengths`` at the recorded poses, world frame;
    with ``direction`` j, complex-stepped by i H along ∂/∂q_j."""
    bodies = model["bodies"]
    rot, org = np.asarray(model["rotation"]), np.asarray(model["origin"])      # (n, b, ...)
    om, ve = np.asarray(model["omega"]), np.asarray(model["velocity"])          # (n, c, b, 3)
    entry = model["muscles"][muscle]

    def point(body, x):
        b = bodies.index(body)
        w = np.einsum("nij,j->ni", rot[:, b], x) + org[:, b]
        if direction is None:
            return w
        v = np.cross(om[:, direction, b], w - org[:, b]) + ve[:, direction, b]
        return w + 1j * H * v

    pts = np.stack([point(b, np.asarray(x)) for b, x in entry["points"]], axis=1)
    objects = []
    for o in entry["objects"]:
        b = bodies.index(o["body"])
        t = np.asarray(o["transform"])
        r = rot[:, b] @ t[:3, :3]
        origin = point(o["body"], t[:3, 3])
        if direction is not None:
            r = r + 1j * H * (_skew(om[:, direction, b]) @ r)
        objects.append((o, r, origin, o["method"]))
    return pts, objects


def _compare(model, muscle):
    pts, objs = _inputs(model, muscle)
    length = np.real(path_lengths(pts, objs))
    arms = np.stack([-np.imag(path_lengths(*_inputs(model, muscle, j))) / H
                     for j in range(len(model["coordinates"]))], axis=1)
    return (length, np.asarray(model["lengths"][muscle]), arms,
            np.asarray(model["moment_arms"][muscle]), np.asarray(model["path_points"][muscle]))


def _far_side(model, muscle):
    """Poses where a segment of the path wraps the far side of a sphere (OpenSim's negative
    surface length), (n,) bool: checked segment by segment over the fixed points."""
    pts, objs = _inputs(model, muscle)
    far = np.zeros(pts.shape[0], bool)
    for o, r, origin, _ in objs:
        if o["kind"] != "sphere":
            continue
        local = np.einsum("nji,nsj->nsi", r, pts - origin[:, None, :])
        a, b = local[:, :-1].reshape(-1, 3), local[:, 1:].reshape(-1, 3)
        action, length, r1, r2 = wrap_sphere(a, b, o["radius"], o["quadrant"])
        surf = length - np.linalg.norm(a - r1, axis=-1) - np.linalg.norm(r2 - b, axis=-1)
        far |= (((action == WRAPPED) | (action == MANDATORY)) & (surf < 0)).reshape(
            len(far), -1).any(axis=1)
    return far


SPHERES = ["s_all", "s_negx", "s_posz", "s_via", "s_biart", "s_far"]


@pytest.mark.parametrize("muscle", SPHERES)
def test_sphere_paths_are_opensims(reference, muscle):
    """WrapSphere alone: OpenSim computes the surface length exactly (R θ), so the lengths
    agree to rounding (measured ≤ 3e-16 m), far-side wraps included, where OpenSim makes
    the surface length negative (``s_far``: l_MT < 0 at some poses, reproduced). Moment arms
    (OpenSim's from the path's force directions; the path is tangent and on a great circle,
    so −∂l/∂q) within 1e-5 m (measured ≤ 2e-14), except at far-side wraps: there OpenSim's
    force directions are those of the real (positive) wrap, not the derivative of its
    negative length (measured up to 40 mm apart), so they are not compared."""
    model = reference["models"]["sphere_arm"]
    length, ref, arms, ref_arms, n_pts = _compare(model, muscle)
    n_fixed = len(model["muscles"][muscle]["points"])
    assert np.any(n_pts > n_fixed) and np.any(n_pts == n_fixed), "wrapped and unwrapped poses"
    assert np.abs(length - ref).max() < 1e-6
    far = _far_side(model, muscle)
    if muscle == "s_far":
        assert far.sum() >= 5 and np.all(ref[far] < np.min(ref[~far]))
    assert np.abs(arms - ref_arms)[~far].max() < 1e-5


@pytest.mark.parametrize("muscle", ["t_all", "t_posy"])
def test_torus_paths_are_opensims(reference, muscle):
    """WrapTorus alone (single wrap: OpenSim keeps the cylinder's slid tangent points): the
    lengths to rounding (measured ≤ 3e-17 m); the moment arms within 1e-5 m (measured 1.9e-6:
    OpenSim's come from the force directions at the slid points, which are not exactly
    tangent, so they differ from −∂l/∂q by that much)."""
    model = reference["models"]["torus_arm"]
    length, ref, arms, ref_arms, n_pts = _compare(model, muscle)
    n_fixed = len(model["muscles"][muscle]["points"])
    assert np.any(n_pts > n_fixed) and np.any(n_pts == n_fixed), "wrapped and unwrapped poses"
    assert np.abs(length - ref).max() < 1e-6
    assert np.abs(arms - ref_arms).max() < 1e-5


@pytest.mark.parametrize("muscle", ["sc_cyl_first", "sc_sphere_first"])
def test_sphere_and_cylinder_paths_are_opensims(reference, muscle):
    """A cylinder and a sphere on one path, in both PathWrapSet orders (path_multiwrap's
    passes). Lengths within 2e-6 m (measured 1.5e-6): the method differs in one point,
    OpenSim slides a multi-wrap cylinder's tangent points until a chord of its polyline is
    within 0.1° of the tangent lines, path_cylinder takes the exact geodesic. With the
    sphere listed first, some poses need OpenSim 4.6's stale wrap-point locations
    (path_multiwrap.STALE_WRAP_POINTS): without them those are up to 2 mm off. Moment arms
    within 1e-5 m (measured 5.4e-6) where the stale locations do not change the length; at
    the others OpenSim's force directions come from the stale points and its moment arm is
    not a derivative of its length (measured up to 39 mm apart): not compared."""
    import muscle_model.path_multiwrap as pm
    model = reference["models"]["sphere_cylinder_arm"]
    length, ref, arms, ref_arms, n_pts = _compare(model, muscle)
    n_fixed = len(model["muscles"][muscle]["points"])
    assert np.any(n_pts > n_fixed) and np.any(n_pts == n_fixed)
    if muscle == "sc_sphere_first":
        assert np.any(n_pts == n_fixed + 4), "both objects wrapped at some poses"
    assert np.abs(length - ref).max() < 2e-6
    try:
        pm.STALE_WRAP_POINTS = False
        fresh = np.real(path_lengths(*_inputs(model, muscle)))
    finally:
        pm.STALE_WRAP_POINTS = True
    stale = np.abs(fresh - length) > 1e-12
    if muscle == "sc_sphere_first":
        assert stale.sum() >= 3 and np.abs(fresh - ref).max() > 1e-3
    assert np.abs(arms - ref_arms)[~stale].max() < 1e-5


def test_vectorised_equals_the_per_pose_reference(reference):
    """path_lengths (vectorised) and path_length (one pose, the reference) agree on the mixed
    paths, stale wrap points included."""
    model = reference["models"]["sphere_cylinder_arm"]
    for muscle in model["muscles"]:
        pts, objs = _inputs(model, muscle)
        vec = np.real(path_lengths(pts, objs))
        for i in range(0, len(vec), 3):
            tw = []
            for o, r, origin, method in objs:
                t = np.eye(4)
                t[:3, :3], t[:3, 3] = r[i], origin[i]
                tw.append((o, t, method))
            assert abs(path_length(list(pts[i]), tw) - vec[i]) < 1e-15


def test_sphere_wrap_is_the_great_circle_path():
    """Unconstrained: |p1 − r1| + R θ + |r2 − p2| in the plane of p1, p2 and the centre,
    θ = ∠(p1, p2) − acos(R/|p1|) − acos(R/|p2|), action WRAPPED (not MANDATORY); straight
    when the line misses; INSIDE when a point is inside."""
    r = 0.01
    p1, p2 = np.array([0.03, 0.004, 0.001]), np.array([-0.025, 0.006, -0.002])
    action, length, t1, t2 = wrap_sphere(p1[None], p2[None], r)
    n1, n2 = np.linalg.norm(p1), np.linalg.norm(p2)
    theta = np.arccos(p1 @ p2 / (n1 * n2)) - np.arccos(r / n1) - np.arccos(r / n2)
    assert action[0] == WRAPPED
    assert abs(length[0] - (np.sqrt(n1 ** 2 - r ** 2) + np.sqrt(n2 ** 2 - r ** 2) + r * theta)) \
        < 1e-15
    np.testing.assert_allclose(np.linalg.norm(t1), r, rtol=1e-13)
    assert abs((p1 - t1[0]) @ t1[0]) < 1e-16                          # tangent at r1
    assert wrap_sphere(p1[None], (p2 + [0, 0.02, 0])[None], r)[0][0] == NO_WRAP
    assert wrap_sphere(np.array([[0.005, 0, 0]]), p2[None], r)[0][0] == INSIDE


def test_constrained_sphere_goes_round_the_active_side():
    """Quadrant −y with both points above: OpenSim's far side, surface length −R (2π − θ)
    (θ the short angle between the tangent points); +y: the short way, MANDATORY."""
    r = 0.02
    p1, p2 = np.array([-0.01769, 0.01484, 0.003]), np.array([0.01769, 0.01484, 0.0])
    action, length, t1, t2 = wrap_sphere(p1[None], p2[None], r, "-y")
    assert action[0] == WRAPPED
    theta = np.arccos(t1[0] @ t2[0] / r ** 2)
    tangents = np.linalg.norm(p1 - t1[0]) + np.linalg.norm(p2 - t2[0])
    assert abs(length[0] - (tangents - r * (2 * np.pi - theta))) < 1e-15
    action, length, t1, _ = wrap_sphere(p1[None], p2[None], r, "+y")
    assert action[0] == MANDATORY and t1[0, 1] > 0


@pytest.mark.parametrize("kind", ["sphere", "torus"])
def test_complex_step_is_the_finite_difference(kind):
    rng = np.random.default_rng(5)
    if kind == "sphere":
        p1, p2 = np.array([0.03, 0.003, -0.004]), np.array([-0.02, 0.005, 0.006])
        f = lambda a, b: wrap_sphere(a[None], b[None], 0.01, "-x")[1][0]      # noqa: E731
    else:
        p1, p2 = np.array([0.004, 0.002, 0.05]), np.array([0.045, -0.001, -0.05])
        f = lambda a, b: wrap_torus(a[None], b[None], 0.01, 0.03)[1][0]       # noqa: E731
    assert f(p1, p2) > np.linalg.norm(p1 - p2) + 1e-5                        # it wraps
    for _ in range(4):
        v1, v2 = rng.normal(size=3), rng.normal(size=3)
        cs = np.imag(f(p1 + 1j * H * v1, p2 + 1j * H * v2)) / H
        e = 1e-7
        fd = (f(p1 + e * v1, p2 + e * v2) - f(p1 - e * v1, p2 - e * v2)) / (2 * e)
        assert abs(cs - fd) < 1e-7


def test_torus_closest_point_is_on_the_circle_nearest_the_line():
    """A line through the hole, off the axis: OpenSim's point is the radial projection of
    the line's stationary point of the distance to the circle of radius 2R (its factor)."""
    p1, p2 = np.array([[0.006, 0.001, 0.05]]), np.array([[0.01, 0.003, -0.05]])
    found, c = closest_circle_point(p1, p2, 0.03)
    assert found[0] and abs(np.linalg.norm(c[0]) - 0.03) < 1e-15 and c[0, 2] == 0.0
    u = np.linspace(-0.2, 0.2, 400001)
    d = (p2 - p1)[0] / np.linalg.norm(p2 - p1)
    x = p1[0] + u[:, None] * d
    g = np.sum(x * x, axis=1) - 4 * 0.03 * np.hypot(x[:, 0], x[:, 1])
    best = x[np.argmin(g)]
    np.testing.assert_allclose(c[0, :2], best[:2] * 0.03 / np.hypot(*best[:2]), atol=1e-6)
    assert not closest_circle_point(p1, p2, 0.03, "-x")[0][0]     # both line points on +x


def test_quadrant_names_are_opensims():
    assert quadrant_axis("X") == (0, 1) and quadrant_axis("-Y") == (1, -1)
    assert quadrant_axis("ALL") == (None, 0) and quadrant_axis("+z") == (2, 1)
    with pytest.raises(ValueError, match="quadrant"):
        quadrant_axis("w")
