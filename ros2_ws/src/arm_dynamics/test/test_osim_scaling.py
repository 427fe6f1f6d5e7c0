"""arm_dynamics.osim_scaling against OpenSim 4.6's own Model.scale (committed reference).

``test/data/scale_reference_macaque-arm.json`` (``tools/opensim/scale_reference.py``) holds what
OpenSim computes when it scales the limblab model with the macaque-arm body factors
(``Model.scale(state, ScaleSet, preserveMassDist=False)``, the Scale tool's manual scaling).
Tolerances: geometry 1e-12 m (both are a product of the same doubles: measured ≤ 5e-16 m);
masses/inertias 1e-12 relative. Path-length ratios (l_opt, l_s): the straight-path ratio of
this module equals OpenSim's wrapped one to 1e-9 for muscles without wrap objects; with wrap
objects it differs by up to 1.8 % (anconeus), bounded in WRAPPED_RATIO_BOUND.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics import osim_scaling as sc
from arm_dynamics.osim import OsimError, body_transforms, load_osim, parse_osim
from arm_dynamics.skeleton import find_model_file

REF = Path(__file__).resolve().parent / "data" / "scale_reference_macaque-arm.json"
GEOMETRY_TOL = 1e-12          # m
WRAPPED_RATIO_BOUND = 0.02    # |ratio(straight) − ratio(OpenSim wrapped)|, measured 0.0179
# OpenSim 4.6 reads an OpenSim 3.0 file's joint locations at 6 significant digits when it
# upgrades the file (measured: the elbow 2.3e-7 m, the wrist 4.8e-7 m off the written value),
# so its l_MT of the committed (3.0-format) file differ from its in-memory scaled model by
# that much, more where a wrap switches near the pose (tricep_lat 1.4e-5 m).
COMMITTED_LENGTH_BOUND = 2e-5  # m


@pytest.fixture(scope="module")
def ref():
    return json.loads(REF.read_text())


@pytest.fixture(scope="module")
def scaled_tree(ref):
    tree = sc.read_tree(find_model_file("limblab-monkey-arm/monkeyArm_current.osim"))
    return sc.scale_tree(tree, ref["body_factors"])


@pytest.fixture(scope="module")
def scaled(scaled_tree):
    return parse_osim(sc.tree_text(scaled_tree), "scaled")


def test_joint_frames_markers_and_path_points(ref, scaled):
    s = ref["scaled"]
    for j in scaled.joints:
        np.testing.assert_allclose(j.parent_location, s["joints"][j.name]["parent_location"], rtol=0, atol=GEOMETRY_TOL)
        np.testing.assert_allclose(j.child_location, s["joints"][j.name]["child_location"], rtol=0, atol=GEOMETRY_TOL)
    for mk in scaled.markers:
        np.testing.assert_allclose(mk.location, s["markers"][mk.name], rtol=0, atol=GEOMETRY_TOL)
    for m in scaled.muscles:
        np.testing.assert_allclose([p.location for p in m.path_points], s["muscles"][m.name]["path_points"],
                                   rtol=0, atol=GEOMETRY_TOL, err_msg=m.name)


def test_wrap_objects(ref, scaled_tree):
    n = 0
    for b in scaled_tree.getroot().find("Model").find("BodySet").find("objects"):
        ws = b.find("WrapObjectSet")
        for w in (list(ws.find("objects")) if ws is not None and ws.find("objects") is not None else []):
            key = f"{b.get('name')}/{w.get('name')}"
            if key not in ref["scaled"]["wraps"]:          # OpenSim 4 moves ground's to Ground
                assert b.get("name") not in ref["body_factors"]
                continue
            r = ref["scaled"]["wraps"][key]
            np.testing.assert_allclose(np.array(w.findtext("translation").split(), float), r["translation"],
                                       rtol=0, atol=GEOMETRY_TOL, err_msg=key)
            for tag in ("radius", "length", "inner_radius", "outer_radius"):
                if tag in r:
                    assert abs(float(w.findtext(tag)) - r[tag]) <= GEOMETRY_TOL, key
            if "dimensions" in r:
                np.testing.assert_allclose(np.array(w.findtext("dimensions").split(), float), r["dimensions"],
                                           rtol=0, atol=GEOMETRY_TOL, err_msg=key)
            n += 1
    assert n == 11


def test_masses_centres_and_inertias(ref, scaled):
    for b in scaled.bodies:
        if b.name not in ref["scaled"]["bodies"]:
            continue
        r = ref["scaled"]["bodies"][b.name]
        assert b.mass == pytest.approx(r["mass"], rel=1e-12, abs=1e-15)
        np.testing.assert_allclose(b.mass_center, r["mass_center"], rtol=0, atol=GEOMETRY_TOL)
        i6 = np.array([b.inertia[0, 0], b.inertia[1, 1], b.inertia[2, 2],
                       b.inertia[0, 1], b.inertia[0, 2], b.inertia[1, 2]])
        np.testing.assert_allclose(i6, r["inertia"], rtol=1e-12, atol=1e-20)


def test_marker_positions_at_poses(ref, scaled):
    """Markers in ground by this project's kinematics of the scaled model = OpenSim's, to
    1e-8 m: OpenSim's upgrade of the 3.0 file rounds joint orientations to 6 significant
    digits (measured 3.2e-9 m here; the unscaled model's own test allows 1e-6 m)."""
    for pose, markers in zip(ref["poses"], ref["opensim_scaled_at_poses"]["markers_in_ground"]):
        x = body_transforms(scaled, pose)
        for mk in scaled.markers:
            p = x[mk.body][:3, :3] @ mk.location + x[mk.body][:3, 3]
            np.testing.assert_allclose(p, markers[mk.name], rtol=0, atol=1e-8)


def test_path_length_ratios(ref):
    original = load_osim(find_model_file("limblab-monkey-arm/monkeyArm_current.osim"))
    tree = sc.scale_tree(sc.read_tree(find_model_file("limblab-monkey-arm/monkeyArm_current.osim")),
                         ref["body_factors"])
    ratios = sc.polyline_length_ratios(original, parse_osim(sc.tree_text(tree), "scaled"))
    for m in original.muscles:
        opensim = ref["scaled"]["muscles"][m.name]["optimal_fiber_length"] / \
            ref["before"]["muscles"][m.name]["optimal_fiber_length"]
        tendon = ref["scaled"]["muscles"][m.name]["tendon_slack_length"] / \
            ref["before"]["muscles"][m.name]["tendon_slack_length"]
        assert opensim == pytest.approx(tendon, rel=1e-12)
        bound = WRAPPED_RATIO_BOUND if m.wrap_objects else 1e-9
        assert abs(ratios[m.name] - opensim) <= bound, m.name


def test_committed_model_has_openSim_lengths(ref):
    """OpenSim's l_MT of the committed macaque-arm.osim = of its own scaled model (bound in
    the module docstring), and the reference was made from the committed file."""
    import hashlib
    path = find_model_file("macaque-arm/macaque-arm.osim")
    assert hashlib.sha256(path.read_bytes()).hexdigest() == ref["committed_sha256"], \
        "macaque-arm.osim changed: rerun tools/opensim/scale_reference.py"
    a = np.array(ref["opensim_scaled_at_poses"]["lengths"])
    b = np.array(ref["committed_at_poses"]["lengths"])
    assert np.abs(a - b).max() <= COMMITTED_LENGTH_BOUND


def test_errors_name_the_body():
    tree = sc.read_tree(find_model_file("limblab-monkey-arm/monkeyArm_current.osim"))
    with pytest.raises(OsimError, match="femur"):
        sc.scale_tree(tree, {"femur": 1.1})
    with pytest.raises(OsimError, match="positive"):
        sc.scale_tree(tree, {"humerus": -1.0})
    with pytest.raises(OsimError, match="non-uniform"):
        sc.scale_tree(tree, {"humerus": [1.0, 1.1, 1.0]})


def test_uniform_factor_one_changes_nothing():
    path = find_model_file("limblab-monkey-arm/monkeyArm_current.osim")
    a = load_osim(path)
    b = parse_osim(sc.tree_text(sc.scale_tree(sc.read_tree(path), {"humerus": 1.0})), "same")
    for ja, jb in zip(a.joints, b.joints):
        np.testing.assert_array_equal(ja.parent_location, jb.parent_location)
    for ma, mb in zip(a.muscles, b.muscles):
        np.testing.assert_array_equal([p.location for p in ma.path_points], [p.location for p in mb.path_points])


def test_segment_lengths_of_the_derived_model():
    """The derived model's segments have the seed's lengths (P ch. 2) measured as defined."""
    m = load_osim(find_model_file("macaque-arm/macaque-arm.osim"))
    humerus = np.linalg.norm(sc.joint_centre(m, "shoulder") - sc.joint_centre(m, "elbow"))
    radius = np.linalg.norm(sc.joint_centre(m, "ulnar_radial") - sc.joint_centre(m, "wrist"))
    assert humerus == pytest.approx(0.105, abs=1e-12)
    assert radius == pytest.approx(0.108, abs=1e-12)
    path = find_model_file("macaque-arm/macaque-arm.osim")
    assert sc.mesh_extent(path, "ulna") == pytest.approx(0.119, abs=1e-9)   # mesh in float32 text
    assert sc.mesh_extent(path, "hand") == pytest.approx(0.064, abs=1e-9)


def test_preserving_the_mass_distribution_with_a_subject_mass(ref):
    """OpenSim's preserveMassDist=True with a final mass: masses keep their proportions and sum
    to it, inertias × s² × the mass factor (1e-12 relative)."""
    path = find_model_file("limblab-monkey-arm/monkeyArm_current.osim")
    tree = sc.scale_tree(sc.read_tree(path), ref["body_factors"], preserve_mass_distribution=True,
                         final_mass=ref["preserved_final_mass"])
    model = parse_osim(sc.tree_text(tree), "preserved")
    total = 0.0
    for b in model.bodies:
        if b.name not in ref["preserved_bodies"]:
            continue
        r = ref["preserved_bodies"][b.name]
        assert b.mass == pytest.approx(r["mass"], rel=1e-12, abs=1e-15), b.name
        i6 = np.array([b.inertia[0, 0], b.inertia[1, 1], b.inertia[2, 2],
                       b.inertia[0, 1], b.inertia[0, 2], b.inertia[1, 2]])
        np.testing.assert_allclose(i6, r["inertia"], rtol=1e-12, atol=1e-20, err_msg=b.name)
        total += b.mass
    assert total == pytest.approx(ref["preserved_final_mass"], rel=1e-12)
