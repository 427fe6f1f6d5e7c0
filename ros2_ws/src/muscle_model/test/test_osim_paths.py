"""Muscle paths of whole OpenSim models from their own geometry (``muscle_model.osim_paths``)
against OpenSim 4.6 (``tools/opensim/model_paths_reference.py``, numpy only here), and the
general reader's wrap objects and PathWraps (``arm_dynamics.osim``).

Reference: 20 random poses per model, assembled by OpenSim (the TSM's AC PointConstraint
closed), every muscle's ``getLength`` and ``computeMomentArm`` about every coordinate with the
constraints disabled; for the TSM also 25 held-out poses of a bulk stream (``tsm_heldout``:
12 random ones and the worst of a 5000-pose bulk check, ``model_paths_reference.py --bulk``).
Tolerances:

* whole wrapped paths — the brief's acceptance, l_MT 0.5 mm RMS / 2 mm max per muscle, moment
  arms 1 mm RMS / 3 mm max per muscle and coordinate set: the wrap modules are OpenSim's
  algorithms up to their discretisation (OpenSim's ellipsoid surface a polyline of ~1 mm
  chords, here 16 arcs; the cylinder's 0.1° tangency; the torus's lmdif tolerance 1e-4),
  micrometres to a few tenths of a millimetre; the measured worst (TSM) is 0.25 mm in l_MT,
  0.25 mm in a moment arm;
* paths without wrap objects — 1 µm: straight segments between points placed by the same
  kinematics (exact to rounding) and central differences (truncation and rounding < 1e-10 m,
  ``osim_paths`` docstring); the reference has 10 significant digits.
"""
from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from arm_dynamics import osim
from arm_dynamics.osim import OsimError, load_osim, parse_osim
from muscle_model.osim_paths import ModelPaths, coupled_moment_arms, speed_matrix

ROOT = Path(__file__).resolve().parents[4]
REF = json.loads((Path(__file__).parent / "data" / "model_paths_reference.json").read_text(encoding="utf-8"))
TSM = ROOT / "models/tsm-shoulder/TSM_subject_noWeight.osim"
ARM26 = ROOT / "models/opensim-arm26/arm26.osim"
LIMBLAB = ROOT / "models/limblab-monkey-arm/monkeyArm_current.osim"

LENGTH_RMS, LENGTH_MAX = 0.5e-3, 2e-3       # m
ARM_RMS, ARM_MAX = 1e-3, 3e-3               # m
EXACT = 1e-6                                # m, paths without wrap objects

#: limblab muscles whose OpenSim paths this reimplementation does not reproduce (measured):
#: tricep_lat — OpenSim's WrapTorus gives 0.91 m and 1.09 m at two extended-elbow poses for a
#: 0.12 m muscle (the torus's state-dependent "wrapped without wrap points", path_torus
#: docstring).
LIMBLAB_DIVERGENT = {"tricep_lat"}
#: TSM muscles outside the acceptance (l_MT > 2 mm or a moment arm > 3 mm off) at some poses of
#: a bulk check (5000 random poses' lengths, 2000's moment arms, against OpenSim 4.6), with
#: those poses' indices in the bulk stream (``tsm_heldout``'s ``pose_indices``). None now; the
#: 25 held-out poses include the worst of the 9 muscles once out (8.6-58 mm, TeresMajor 3.3 m
#: where OpenSim's own path is 3.46 m), each fixed by one of: the ellipsoid's tangent points
#: where OpenSim's iteration ends (osim_paths.ITERATED_TANGENTS: SerratusAnterior_I/M,
#: LatissimusDorsi_M, PectoralisMinor), the hybrid fan summed as OpenSim does with its closest
#: points (EXACT_FAN: TrapeziusScapula_I, SerratusAnterior_M), the cylinder's helix angle and
#: tangency iteration as OpenSim 4.6's (path_cylinder steps 5, 6; SPIRAL_ITERATION:
#: TeresMajor, Infraspinatus_I/S, Subscapularis_I).
TSM_DIVERGENT: dict[str, set[int]] = {}
TSM_RANDOM = 12                            # the first poses of tsm_heldout: random draws
#: limblab muscles over the RADIUS_SUP ellipsoid (axial) whose second tangent point, near the
#: ellipsoid's tip, is not the root nearest c1 at some poses (osim_paths.ITERATED_TANGENTS)
RADIUS_SUP_MUSCLES = ("ext_carpi_ulnaris", "flex_carpi_radialis", "flex_carpi_ulnaris", "flex_digit_superficialis")


def arm26_flipped(text: str) -> str:
    """arm26 with its two constrained ellipsoids' quadrants reversed (TRIlonghh z → -z,
    BIClonghh -y → +y): their paths then wrap round the far side, OpenSim's wrong-way rule."""
    for old, new in (("<quadrant>z</quadrant>", "<quadrant>-z</quadrant>"),
                     ("<quadrant>-y</quadrant>", "<quadrant>+y</quadrant>")):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return text


def arm26_variant(text: str) -> str:
    """The edits of ``tools/opensim/model_paths_reference.py``'s ``arm26_variant``: both
    constrained ellipsoids made quadrant all, the TRIlongglen cylinder inactive, TRIlat's
    PathWrap range 1 3."""
    for old in ("<quadrant>z</quadrant>", "<quadrant>-y</quadrant>"):
        assert text.count(old) == 1
        text = text.replace(old, "<quadrant>all</quadrant>")
    start = text.index('<WrapCylinder name="TRIlongglen">')
    k = text.index("<active>true</active>", start)
    text = text[:k] + "<active>false</active>" + text[k + len("<active>true</active>"):]
    k = text.index("<range>-1 -1</range>", text.index('<Thelen2003Muscle name="TRIlat">'))
    return text[:k] + "<range>1 3</range>" + text[k + len("<range>-1 -1</range>"):]


@pytest.fixture(scope="module")
def tsm():
    return load_osim(TSM, urdf_skeleton=False)


@pytest.fixture(scope="module")
def tsm_paths(tsm):
    return ModelPaths(tsm)


def _reference(key: str, paths: ModelPaths):
    r = REF["models"][key]
    assert tuple(r["coordinates"]) == paths.coordinate_names
    rows = [r["muscles"].index(n) for n in paths.muscle_names]
    q = np.array([p["q"] for p in r["poses"]])
    lengths = np.array([p["lengths"] for p in r["poses"]])[:, rows]
    arms = np.array([p["moment_arms"] for p in r["poses"]])[:, rows]
    return q, lengths, arms


def _opensim_arms(paths: ModelPaths, q: np.ndarray) -> np.ndarray:
    """coupled_moment_arms about every coordinate: (n, muscles, coordinates)."""
    force = paths.force_moment_arms(q)
    return np.stack([coupled_moment_arms(paths, q, c, force) for c in paths.coordinate_names], axis=2)


def _check_model(key: str, paths: ModelPaths, skip: set[str] = frozenset()) -> tuple[float, float]:
    """Every muscle's l_MT and OpenSim moment arms (all coordinates) within the acceptance;
    returns the worst (length, moment arm) error, m."""
    q, lengths, arms = _reference(key, paths)
    got_l = paths.lengths(q)
    got_r = _opensim_arms(paths, q)
    worst_l = worst_r = 0.0
    for j, name in enumerate(paths.muscle_names):
        if name in skip:
            continue
        e = got_l[:, j] - lengths[:, j]
        assert np.sqrt(np.mean(e ** 2)) <= LENGTH_RMS and np.abs(e).max() <= LENGTH_MAX, (key, name, e)
        er = got_r[:, j] - arms[:, j]
        assert np.sqrt(np.mean(er ** 2)) <= ARM_RMS and np.abs(er).max() <= ARM_MAX, (key, name, er)
        worst_l, worst_r = max(worst_l, np.abs(e).max()), max(worst_r, np.abs(er).max())
    return worst_l, worst_r


# ------------------------------------------------------------------ against OpenSim

def test_tsm_lengths_and_moment_arms_match_opensim(tsm_paths):
    assert len(tsm_paths.muscle_names) == 33
    worst_l, worst_r = _check_model("tsm", tsm_paths)
    assert worst_l < 0.5e-3 and worst_r < 0.5e-3      # measured 0.25 mm, 0.25 mm
    # OpenSim's moment arms about the scapula's Euler angles are per unit angular speed: taken
    # per unit angle rate (speed_matrix left out) they are centimetres off
    q, _, arms = _reference("tsm", tsm_paths)
    assert np.abs(tsm_paths.force_moment_arms(q) - arms).max() > 0.01


def test_tsm_heldout_poses_match_opensim_but_the_known_divergences(tsm_paths):
    q, lengths, arms = _reference("tsm_heldout", tsm_paths)
    index = REF["models"]["tsm_heldout"]["pose_indices"]
    assert index[:TSM_RANDOM] == list(range(TSM_RANDOM)) and len(q) == len(index)
    e_l = tsm_paths.lengths(q) - lengths
    e_r = _opensim_arms(tsm_paths, q) - arms
    # every muscle within the acceptance at the random poses
    rand = slice(0, TSM_RANDOM)
    assert np.sqrt(np.mean(e_l[rand] ** 2, axis=0)).max() <= LENGTH_RMS
    assert np.abs(e_l[rand]).max() <= LENGTH_MAX
    assert np.sqrt(np.mean(e_r[rand] ** 2, axis=(0, 2))).max() <= ARM_RMS
    assert np.abs(e_r[rand]).max() <= ARM_MAX
    # at the bulk check's worst poses: out of the acceptance exactly where it was measured
    out = (np.abs(e_l) > LENGTH_MAX) | (np.abs(e_r).max(axis=2) > ARM_MAX)
    got = {name: {index[k] for k in np.flatnonzero(out[:, j])}
           for j, name in enumerate(tsm_paths.muscle_names) if out[:, j].any()}
    assert got == TSM_DIVERGENT


def test_a_fan_sample_on_the_surface_adds_nothing_as_in_opensim(tsm_paths, monkeypatch):
    """At a pose of the TSM import's split scan one of DeltoideusClavicle_A's hybrid fan
    samples is its own closest point: OpenSim's Mtx::Normalize leaves that blade zero and the
    path finite. Every muscle within the acceptance there; DeltoideusClavicle_A 0.1 mm (the
    path's own sensitivity to the blade's rounding); a plain unit vector there is NaN."""
    q, lengths, arms = _reference("tsm_fan_surface", tsm_paths)
    got_l, got_r = tsm_paths.lengths(q), _opensim_arms(tsm_paths, q)
    assert np.all(np.isfinite(got_l)) and np.all(np.isfinite(got_r))
    assert np.abs(got_l - lengths).max() <= LENGTH_MAX and np.abs(got_r - arms).max() <= ARM_MAX
    j = tsm_paths.muscle_names.index("DeltoideusClavicle_A")
    assert abs(got_l[0, j] - lengths[0, j]) < 1e-4
    import muscle_model.path_wrap as pw
    monkeypatch.setattr(pw, "_unit_or_zero", pw._unit)
    with np.errstate(invalid="ignore"):
        assert np.isnan(ModelPaths(tsm_paths.model, ["DeltoideusClavicle_A"]).lengths(q)[0, 0])


def test_unwrapped_paths_are_exact_and_their_two_moment_arms_agree(tsm, tsm_paths):
    q, lengths, arms = _reference("tsm", tsm_paths)
    plain = [j for j, n in enumerate(tsm_paths.muscle_names)
             if not next(m for m in tsm.muscles if m.name == n).path_wraps]
    assert len(plain) == 3
    np.testing.assert_allclose(tsm_paths.lengths(q)[:, plain], lengths[:, plain], rtol=0, atol=EXACT)
    grad = tsm_paths.moment_arms(q)
    force = tsm_paths.force_moment_arms(q)
    np.testing.assert_allclose(force[:, plain], grad[:, plain], rtol=0, atol=1e-9)
    # OpenSim's moment arm about an Euler angle of the scapula's ellipsoid mobilizer is per
    # unit angular speed: q̇ = N u
    n = speed_matrix(tsm, q)
    opensim = np.einsum("nmc,nck->nmk", grad[:, plain], n)
    np.testing.assert_allclose(opensim, arms[:, plain], rtol=0, atol=EXACT)


def test_spanned_coordinates_are_those_opensim_sees(tsm, tsm_paths):
    q, _, arms = _reference("tsm", tsm_paths)
    for j, name in enumerate(tsm_paths.muscle_names):
        spanned = tsm_paths.spanned(name)
        assert spanned and tsm_paths.conditions(name) == ()
        if next(m for m in tsm.muscles if m.name == name).path_wraps:
            continue          # a wrap object's body counts even where it never wraps
        for k, c in enumerate(tsm_paths.coordinate_names):
            if c in spanned:
                assert np.abs(arms[:, j, k]).max() > 1e-4, (name, c)
            else:
                assert np.abs(arms[:, j, k]).max() < 1e-9, (name, c)
    grad = tsm_paths.moment_arms(q)
    names = tsm_paths.coordinate_names
    for j, name in enumerate(tsm_paths.muscle_names):
        off = [k for k, c in enumerate(names) if c not in tsm_paths.spanned(name)]
        assert np.all(grad[:, j, off] == 0.0)
    # the thorax moves every body: no muscle spans its six coordinates
    assert not any(c.startswith("ground_thorax") for n in tsm_paths.muscle_names for c in tsm_paths.spanned(n))


def test_the_midpoint_method_is_read_and_used(tsm):
    q, lengths, _ = _reference("tsm", ModelPaths(tsm))
    j = REF["models"]["tsm"]["muscles"].index("SerratusAnterior_I")
    mu = next(m for m in tsm.muscles if m.name == "SerratusAnterior_I")
    assert [pw.method for pw in mu.path_wraps] == ["midpoint"]
    as_hybrid = replace(tsm, muscles=tuple(
        replace(m, path_wraps=tuple(replace(pw, method="hybrid") for pw in m.path_wraps)) if m is mu else m
        for m in tsm.muscles))
    err = np.abs(ModelPaths(tsm, [mu.name]).lengths(q)[:, 0] - lengths[:, j]).max()
    err_hybrid = np.abs(ModelPaths(as_hybrid, [mu.name]).lengths(q)[:, 0] - lengths[:, j]).max()
    assert err < 0.05e-3 < 0.1e-3 < err_hybrid      # measured 0.036 mm against 0.17 mm


def test_limblab_matches_opensim_but_the_known_divergent_path(monkeypatch):
    model = load_osim(LIMBLAB, urdf_skeleton=False)
    paths = ModelPaths(model)
    _check_model("limblab", paths, LIMBLAB_DIVERGENT)
    # tori (the triceps' ELBOW_ULNA) and axial ellipsoids are among the paths checked
    checked = [m for m in model.muscles if m.name not in LIMBLAB_DIVERGENT]
    kinds = {(model.wrap_object(pw.wrap_object).kind, pw.method) for m in checked for pw in m.path_wraps}
    assert {("WrapTorus", "hybrid"), ("WrapEllipsoid", "axial"), ("WrapCylinder", "hybrid")} <= kinds
    # the tangent points where OpenSim's iteration ends (osim_paths.ITERATED_TANGENTS): with the
    # roots nearest c1 instead (path_wrap's default) the RADIUS_SUP paths are up to 78 mm off
    import muscle_model.osim_paths as op
    q, lengths, _ = _reference("limblab", paths)
    monkeypatch.setattr(op, "ITERATED_TANGENTS", False)
    nearest = ModelPaths(model, RADIUS_SUP_MUSCLES).lengths(q)
    for j, name in enumerate(RADIUS_SUP_MUSCLES):
        assert np.abs(nearest[:, j] - lengths[:, paths.muscle_names.index(name)]).max() > LENGTH_MAX
    (name,) = [m.name for m in model.muscles if any(p.kind == "ConditionalPathPoint" for p in m.path_points)]
    (cond,) = paths.conditions(name)
    assert cond[0] in paths.spanned(name)


def test_arm26_with_a_range_and_an_inactive_wrap_matches_opensim():
    model = parse_osim(arm26_variant(ARM26.read_text(encoding="utf-8")), "arm26_variant.osim", urdf_skeleton=False)
    bic = next(m for m in model.muscles if m.name == "BIClong")
    assert [(pw.wrap_object, pw.range) for pw in bic.path_wraps] == [("BIClonghh", (2, 3))]
    assert not model.wrap_object("TRIlongglen").active
    _check_model("arm26_variant", ModelPaths(model))
    # both matter: ignoring the ranges, or the inactive flag, puts TRIlat (2.8 mm) or TRIlong
    # (7.2 mm) outside the acceptance
    q, lengths, _ = _reference("arm26_variant", ModelPaths(model))
    no_range = replace(model, muscles=tuple(replace(m, path_wraps=tuple(replace(pw, range=(-1, -1))
                                                                        for pw in m.path_wraps))
                                            for m in model.muscles))
    all_active = replace(model, wrap_objects=tuple(replace(w, active=True) for w in model.wrap_objects))
    names = ModelPaths(model).muscle_names
    for changed, muscle in ((no_range, "TRIlat"), (all_active, "TRIlong")):
        j = names.index(muscle)
        assert np.abs(ModelPaths(changed).lengths(q)[:, j] - lengths[:, j]).max() > LENGTH_MAX


def test_arm26_matches_opensim_with_its_constrained_ellipsoids():
    model = load_osim(ARM26, urdf_skeleton=False)
    assert (model.wrap_object("TRIlonghh").quadrant, model.wrap_object("BIClonghh").quadrant) == ("+z", "-y")
    paths = ModelPaths(model)
    worst_l, _ = _check_model("arm26", paths)
    assert worst_l < 0.1e-3                                   # measured 0.055 mm (TRIlong)
    # the quadrant matters: TRIlonghh taken as unconstrained puts TRIlong 7.5 mm off
    q, lengths, _ = _reference("arm26", paths)
    loose = replace(model, wrap_objects=tuple(replace(w, quadrant="all") if w.name == "TRIlonghh" else w
                                              for w in model.wrap_objects))
    j = paths.muscle_names.index("TRIlong")
    assert np.abs(ModelPaths(loose).lengths(q)[:, j] - lengths[:, j]).max() > LENGTH_MAX


#: the arm26_flipped pose where OpenSim's BIClong length is NaN (a far-side polyline ray that
#: misses the ellipsoid; this one is NaN too)
FLIPPED_BICLONG_OPEN = {5}


def test_far_side_wraps_of_constrained_ellipsoids_match_opensim(monkeypatch):
    model = parse_osim(arm26_flipped(ARM26.read_text(encoding="utf-8")), "arm26_flipped.osim", urdf_skeleton=False)
    paths = ModelPaths(model)
    q, lengths, arms = _reference("arm26_flipped", paths)
    got = paths.lengths(q)
    r = _opensim_arms(paths, q)
    j = paths.muscle_names.index("BIClong")
    assert np.isnan(lengths[5, j]) and np.isnan(got[5, j])
    keep = [i for i in range(len(q)) if i not in FLIPPED_BICLONG_OPEN]
    for k, name in enumerate(paths.muscle_names):
        rows = keep if name == "BIClong" else list(range(len(q)))
        e, er = got[rows, k] - lengths[rows, k], r[rows, k] - arms[rows, k]
        assert np.sqrt(np.mean(e ** 2)) <= LENGTH_RMS and np.abs(e).max() <= LENGTH_MAX, (name, e)
        assert np.sqrt(np.mean(er ** 2)) <= ARM_RMS and np.abs(er).max() <= ARM_MAX, (name, er)
    # without OpenSim's wrong-way rule (the far side) BIClong is 11-31 mm off at many poses;
    # with the exact tangent point nearest its start rather than where OpenSim's iteration
    # ends, 14.5 and 20.5 mm at poses 2 and 10
    import muscle_model.path_wrap as pw
    monkeypatch.setattr(pw, "_far_side", lambda p1, *rest: np.zeros(len(p1), bool))
    near = ModelPaths(model, ["BIClong"]).lengths(q)[keep, 0]
    assert np.sum(np.abs(near - lengths[keep, j]) > LENGTH_MAX) >= 5
    monkeypatch.undo()
    monkeypatch.setattr(pw, "_iterated_tangent_point", lambda p, start, *rest: start)
    nearest = ModelPaths(model, ["BIClong"]).lengths(q)[:, 0]
    assert np.sum(np.abs(nearest[keep] - lengths[keep, j]) > 10e-3) == 2


def test_an_unsupported_cylinder_quadrant_is_refused():
    text = ARM26.read_text(encoding="utf-8").replace("<quadrant>x</quadrant>", "<quadrant>-z</quadrant>")
    model = parse_osim(text, "arm26.osim", urdf_skeleton=False)
    with pytest.raises(OsimError, match=r"arm26\.osim: Thelen2003Muscle 'TRIlong'/GeometryPath/PathWrapSet/"
                                        r"PathWrap 'TRIlong-wrap-cylinder2': wrap object 'TRIlongglen' is a "
                                        r"WrapCylinder with quadrant -z: supported all, \+x, -x, \+y, -y"):
        ModelPaths(model)


# ------------------------------------------------------------------ batched kinematics

def test_batched_kinematics_and_points_equal_the_per_pose_ones(tsm):
    rng = np.random.default_rng(3)
    lo, hi = np.array([c.range for c in tsm.coordinates]).T
    q = rng.uniform(lo, hi, (4, len(lo)))
    q[0, tsm.coordinate_names.index("shoulder_elv")] = hi[tsm.coordinate_names.index("shoulder_elv")] + 0.3
    many = osim.body_transforms_many(tsm, q)
    moving = [p for m in tsm.muscles for p in m.path_points if p.kind == "MovingPathPoint"]
    for i, row in enumerate(q):
        values = dict(zip(tsm.coordinate_names, row))
        one = osim.body_transforms(tsm, values)
        for b, x in one.items():
            np.testing.assert_allclose(many[b][i], x, rtol=0, atol=1e-14)
        for p in moving:
            np.testing.assert_allclose(osim.path_point_locations(tsm, p, q)[i], osim.path_point_location(tsm, p, values),
                                       rtol=0, atol=1e-15)


def test_bad_poses_and_names_are_refused(tsm_paths):
    with pytest.raises(ValueError, match=r"q must be \(n_poses, 17\)"):
        tsm_paths.lengths(np.zeros((2, 3)))
    with pytest.raises(OsimError, match=r"no muscle 'nope'"):
        tsm_paths.spanned("nope")
    with pytest.raises(OsimError, match=r"no muscle 'nope'"):
        ModelPaths(tsm_paths.model, ["nope"])


# ------------------------------------------------------------------ the reader

def test_the_general_reader_reads_every_wrap_class():
    arm = load_osim(ARM26, urdf_skeleton=False)
    glen = arm.wrap_object("TRIlongglen")
    assert (glen.kind, glen.body, glen.quadrant, glen.active) == ("WrapCylinder", "base", "+x", True)
    assert glen.dimensions == {"radius": 0.003, "length": 0.03}
    np.testing.assert_array_equal(glen.translation, [-0.043905, -0.0039, 0.1478])
    np.testing.assert_array_equal(glen.rotation, [1.37532, -0.294612, 2.43596])
    np.testing.assert_allclose(glen.transform()[:3, :3], osim.rotation_xyz_body_fixed(glen.rotation))
    hh = arm.wrap_object("TRIlonghh")
    assert hh.kind == "WrapEllipsoid" and hh.quadrant == "+z"
    np.testing.assert_array_equal(hh.dimensions["radii"], [0.035, 0.02, 0.02])
    tri = next(m for m in arm.muscles if m.name == "TRIlong")
    assert tri.wrap_objects == ("TRI", "TRIlonghh", "TRIlongglen")
    assert [(pw.name, pw.wrap_object, pw.method, pw.range) for pw in tri.path_wraps] == [
        ("TRIlong-wrap-cylinder1", "TRI", "hybrid", (-1, -1)), ("TRIlong-wrap-ellipsoid", "TRIlonghh", "hybrid", (-1, -1)),
        ("TRIlong-wrap-cylinder2", "TRIlongglen", "hybrid", (-1, -1))]
    assert not any("WrapObjectSet" in k for k, _ in arm.skipped)
    torus = load_osim(LIMBLAB, urdf_skeleton=False).wrap_object("ELBOW_ULNA")
    assert (torus.kind, torus.body, torus.dimensions) == ("WrapTorus", "ulna", {"inner_radius": 0.005,
                                                                               "outer_radius": 0.015})
    # the default reader as before: wrap geometry skipped, paths keep the names only
    default = load_osim(ARM26)
    assert default.wrap_objects == () and all(m.path_wraps == () for m in default.muscles)
    assert sum("WrapObjectSet" in k for k, _ in default.skipped) == 4


def test_absent_wrap_properties_take_opensims_defaults():
    text = TSM.read_text(encoding="utf-8")
    block = re.search(r'<WrapSphere name="hhead">.*?</WrapSphere>', text, re.S).group(0)
    bare = re.sub(r"\s*<(radius|quadrant|active|translation|xyz_body_rotation)>[^<]*</\1>", "", block)
    m = parse_osim(text.replace(block, bare), "t.osim", urdf_skeleton=False)
    w = m.wrap_object("hhead")
    assert (w.dimensions, w.quadrant, w.active) == ({"radius": 0.05}, "all", True)
    np.testing.assert_array_equal(w.translation, np.zeros(3))
    m = parse_osim(text.replace(block, block.replace("<quadrant>all</quadrant>", "<quadrant>-Z</quadrant>")),
                   "t.osim", urdf_skeleton=False)
    assert m.wrap_object("hhead").quadrant == "-z"


def test_the_reader_refuses_what_it_cannot_compute():
    text = TSM.read_text(encoding="utf-8")
    odd = text.replace('<WrapSphere name="hhead">', '<WrapDoubleCylinderObst name="hhead">', 1)
    odd = odd.replace("</WrapSphere>", "</WrapDoubleCylinderObst>", 1)
    with pytest.raises(OsimError, match=r"^t\.osim: Body 'humerus'/WrapObjectSet/WrapDoubleCylinderObst 'hhead': "
                                        r"unsupported wrap object class WrapDoubleCylinderObst \(supported: "):
        parse_osim(odd, "t.osim", urdf_skeleton=False)
    block = re.search(r'<WrapSphere name="hhead">.*?</WrapSphere>', text, re.S).group(0)
    for old, new, message in [
            ("<quadrant>all</quadrant>", "<quadrant>up</quadrant>", r"WrapSphere 'hhead'/quadrant: 'up' is not a quadrant"),
            ("<radius>", "<radius>-", r"WrapSphere 'hhead'/radius: must be positive and finite")]:
        with pytest.raises(OsimError, match=message):
            parse_osim(text.replace(block, block.replace(old, new)), "t.osim", urdf_skeleton=False)
    with pytest.raises(OsimError, match=r"Subscapularis_S'/GeometryPath/PathWrapSet/PathWrap 'pathwrap_0'/wrap_object: 'nowhere' is not a wrap object of the model"):
        parse_osim(text.replace("<wrap_object>hhead</wrap_object>", "<wrap_object>nowhere</wrap_object>", 1),
                   "t.osim", urdf_skeleton=False)
    with pytest.raises(OsimError, match=r"PathWrap 'pathwrap'/method: 'spiral': supported hybrid, midpoint, axial"):
        parse_osim(text.replace("<method>midpoint</method>", "<method>spiral</method>"), "t.osim",
                   urdf_skeleton=False)
    # the default reader reads past an unknown wrap class, as before
    arm = ARM26.read_text(encoding="utf-8").replace('<WrapCylinder name="TRI">', '<WrapDoubleCylinderObst name="TRI">')
    arm = re.sub(r'(<WrapDoubleCylinderObst name="TRI">.*?)</WrapCylinder>', r"\1</WrapDoubleCylinderObst>", arm,
                 count=1, flags=re.S)
    assert "Body 'r_humerus'/WrapObjectSet/WrapDoubleCylinderObst 'TRI'" in dict(parse_osim(arm, "a.osim").skipped)


def test_large_batches_are_cut_into_chunks_with_the_same_numbers(tsm_paths, monkeypatch):
    import muscle_model.osim_paths as op
    q, _, _ = _reference("tsm", tsm_paths)
    whole_l, whole_r = tsm_paths.lengths(q), tsm_paths.moment_arms(q[:4])
    monkeypatch.setattr(op, "CHUNK", 3)
    np.testing.assert_array_equal(tsm_paths.lengths(q), whole_l)
    np.testing.assert_array_equal(tsm_paths.moment_arms(q[:4]), whole_r)


def test_moment_arms_through_couplers_match_opensims_compute_moment_arm():
    """The coupler model of ``tools/opensim/coupler_reference.py`` (a chain of couplers, one
    of two independent coordinates, a disabled one; two muscles without wraps): OpenSim's
    computeMomentArm moves the dependent coordinates with the free one asked for. Its
    ``poses_tight`` are assembled to 1e-13, so the coordinates are the coupling's; 1 µm."""
    data_dir = ROOT / "ros2_ws/src/arm_dynamics/test/data"
    ref = json.loads((data_dir / "couplers_reference.json").read_text(encoding="utf-8"))
    model = load_osim(data_dir / "couplers.osim", urdf_skeleton=False)
    paths = ModelPaths(model)
    q = np.array([[p["values"][c] for c in paths.coordinate_names] for p in ref["poses_tight"]])
    lengths = paths.lengths(q)
    for j, name in enumerate(paths.muscle_names):
        np.testing.assert_allclose(lengths[:, j], [p["muscles"][name]["length"] for p in ref["poses_tight"]],
                                   rtol=0, atol=EXACT)
    for c in ref["poses_tight"][0]["muscles"]["m"]["moment_arm"]:
        got = coupled_moment_arms(paths, q, c)
        for j, name in enumerate(paths.muscle_names):
            want = [p["muscles"][name]["moment_arm"][c] for p in ref["poses_tight"]]
            np.testing.assert_allclose(got[:, j], want, rtol=0, atol=EXACT)
    # about a, treated independent, the moment arm misses the coupled coordinates' share
    a = paths.coordinate_names.index("a")
    j = paths.muscle_names.index("m")
    want = np.array([p["muscles"]["m"]["moment_arm"]["a"] for p in ref["poses_tight"]])
    assert np.abs(paths.moment_arms(q)[:, j, a] - want).max() > 1e-3
