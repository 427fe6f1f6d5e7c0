"""OpenSim's multi-object wrapping (muscle_model.path_multiwrap) on cases with known answers,
and against OpenSim 4.6's held-out l_MT of the limblab arm's biceps, whose paths wrap three
objects (ELBOW_EXTENSOR and BICEPS_SUP cylinders, SHOULDER_HUMERUS ellipsoid)."""
import sys
from pathlib import Path

import numpy as np
import pytest

from muscle_model.path_cylinder import wrap_cylinder
from muscle_model.path_multiwrap import path_length

R = 0.01
CYL = {"kind": "cylinder", "radius": R, "length": 0.05, "quadrant": "all"}
REPO = Path(__file__).resolve().parents[4]


def _at(offset):
    t = np.eye(4)
    t[:3, 3] = offset
    return t


def test_no_wrap_object_met_is_the_polyline():
    pts = [np.array([0.0, 0.05, 0.0]), np.array([0.05, 0.05, 0.0]), np.array([0.1, 0.06, 0.0])]
    straight = np.linalg.norm(pts[1] - pts[0]) + np.linalg.norm(pts[2] - pts[1])
    assert path_length(pts, [(CYL, _at([0, 0, 0]), "hybrid"),
                             (CYL, _at([0.1, 0, 0]), "hybrid")]) == pytest.approx(straight,
                                                                                   abs=1e-15)


def test_two_cylinders_on_two_segments_add_their_wraps():
    """Each cylinder meets one segment only: the length is the sum of each segment wrapped
    alone (path_cylinder, multi-wrap geodesic), whatever the order of the objects."""
    a, b, c = np.array([-0.03, 0.003, 0.0]), np.array([0.05, 0.004, 0.002]), \
        np.array([0.13, 0.005, -0.003])
    c2 = np.array([0.1, 0.0, 0.0])
    ref = (wrap_cylinder(a[None], b[None], R, 0.05)[1][0]
           + wrap_cylinder((b - c2)[None], (c - c2)[None], R, 0.05)[1][0])
    objs = [(CYL, _at([0, 0, 0]), "hybrid"), (CYL, _at(c2), "hybrid")]
    assert path_length([a, b, c], objs) == pytest.approx(ref, abs=1e-14)
    assert path_length([a, b, c], objs[::-1]) == pytest.approx(ref, abs=1e-14)
    assert ref > np.linalg.norm(b - a) + np.linalg.norm(c - b) + 1e-4


def test_two_cylinders_on_one_segment_wrap_in_turn():
    """One segment over two parallel cylinders (planar, z = 0): after its passes the path goes
    tangent → arc → common tangent → arc → tangent, whose length is the closed form of the two
    circles (the second wraps the segment from the first's second tangent point). That is the
    ideal iteration; OpenSim 4.6's, with its stale wrap-point locations (path_multiwrap
    module doc), differs by less than 1 mm here."""
    a, c = np.array([-0.04, 0.004, 0.0]), np.array([0.14, 0.004, 0.0])
    c2 = np.array([0.1, 0.0, 0.0])
    import muscle_model.path_multiwrap as pm
    objs = [(CYL, _at([0, 0, 0]), "hybrid"), (CYL, _at(c2), "hybrid")]
    length = path_length([a, c], objs)      # the ideal iteration (the default)
    try:                                    # OpenSim 4.6: its first tangent points' cache
        pm.STALE_WRAP_POINTS = True
        stale = path_length([a, c], objs)
    finally:
        pm.STALE_WRAP_POINTS = False
    assert 0 < abs(stale - length) < 1e-3
    # closed form: both circles of radius R at y = 0, points above; the path runs along
    # y = R between them (the common tangent), so: tangent from a to circle 1, arc to the top,
    # 0.1 straight, arc, tangent to c
    def part(p):
        rho = np.hypot(*p[:2])
        phi = np.arctan2(p[1], abs(p[0]))         # elevation of p seen from the centre
        return np.sqrt(rho ** 2 - R ** 2) + R * (np.pi / 2 - phi - np.arccos(R / rho))
    ref = part(a) + 0.1 + part(c - c2)
    assert length == pytest.approx(ref, abs=1e-9)


def test_biceps_lengths_are_opensims():
    """bicep_lh, bicep_sh of limblab-monkey-arm on 60 held-out poses: OpenSim's getLength to
    within 0.05 mm at every pose (measured 0.033 mm max on the first 100, 0.050 on all the
    self-consistent ones: the ellipsoid's polyline and
    the cylinder's 0.1° tangency)."""
    sys.path.insert(0, str(REPO / "tools" / "opensim"))
    from multi_wrap_check import HELDOUT, MultiWrapPaths
    paths = MultiWrapPaths("limblab-monkey-arm", ["bicep_lh", "bicep_sh"])
    with np.load(HELDOUT / "limblab-monkey-arm_heldout.npz") as d:
        names, q, ref = list(d["muscles"]), d["poses"][:60], d["lengths"][:60]
    got = paths.lengths(q)
    for j, name in enumerate(["bicep_lh", "bicep_sh"]):
        err = np.abs(got[:, j] - ref[:, names.index(name)])
        assert err.max() < 5e-5, (name, err.max())


@pytest.fixture(scope="module")
def biceps():
    sys.path.insert(0, str(REPO / "tools" / "opensim"))
    from multi_wrap_check import HELDOUT, MultiWrapPaths
    paths = MultiWrapPaths("limblab-monkey-arm", ["bicep_lh", "bicep_sh"])
    with np.load(HELDOUT / "limblab-monkey-arm_heldout.npz") as d:
        q = d["poses"][:60]
    return paths, q


def test_vectorised_equals_the_per_pose_reference(biceps):
    paths, q = biceps
    np.testing.assert_allclose(paths.lengths_vectorized(q), paths.lengths(q), rtol=0,
                               atol=1e-15)


def test_complex_step_is_the_finite_difference(biceps):
    """∂l/∂q_j by complex step (points and wrap frames moved along ∂/∂q_j) against the
    central difference of the lengths (h = 1e-6 rad: truncation and rounding ≲ 1e-10 m)."""
    from muscle_model.path_multiwrap import path_lengths
    paths, q = biceps
    q = q[:30]
    for j in range(q.shape[1]):
        cs = np.stack([np.imag(path_lengths(w, o)) / 1e-30
                       for w, o in paths.inputs(q, velocity_of=j)], axis=1)
        e = np.zeros(q.shape[1])
        e[j] = 1e-6
        fd = (paths.lengths_vectorized(q + e) - paths.lengths_vectorized(q - e)) / 2e-6
        assert np.abs(cs - fd).max() < 1e-8, j
