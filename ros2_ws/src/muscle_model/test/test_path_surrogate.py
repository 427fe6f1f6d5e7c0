"""Polynomial muscle-path surrogates against held-out OpenSim 4.6 samples (numpy only).

The held-out sets (``test/data/paths/<model>_heldout.npz``, written by
``tools/opensim/path_samples.py``) are uniform Latin-hypercube poses over the .osim ranges of
all coordinates, with a seed the fit never saw; OpenSim's l_MT (``getLength``) and moment
arms (``computeMomentArm``) for every muscle and coordinate.

Targets, per muscle over its spanning coordinates (P ch. 2; the brief of issue 7): length
RMS ≤ 0.5 mm and max ≤ 2 mm, moment-arm RMS ≤ 1 mm and max ≤ 3 mm (m/rad), on the held-out
poses where OpenSim is consistent with itself (``consistent``: its computeMomentArm equals
the central difference of its own getLength within 1 mm; where not, OpenSim's two numbers
contradict r = −∂l/∂q and no surrogate can match both: INCONSISTENT lists how many poses
that leaves out per muscle, and test_errors_on_all_poses bounds the errors there too).
The surrogate is a polynomial plus the exact lengths of each muscle's straight joint-crossing
segments (muscle_model.path_kinematics), or, for the muscles wrapping SHOULDER_HUMERUS (after
a constant THORAX wrap for the pectorales), the whole path with OpenSim's WrapEllipsoid
reimplemented (muscle_model.path_wrap): macaque-arm's deltoid_ant, deltoid_med and
pectoralis_sup and limblab's eight shoulder exceptions (fitted with THORAX too), whose paths
flip sides of those ellipsoids, meet the targets that way; and limblab's bicep_lh and
bicep_sh with all three of their wrap objects, two WrapCylinders and SHOULDER_HUMERUS
(muscle_model.path_multiwrap, OpenSim's multi-object wrapping). Muscles that do not meet the targets have their own
bound in EXCEPTIONS with the reason (wrap-side flips and contact switches on surfaces in the
shoulder space); each bound is the achieved error × 1.1 rounded up to 0.1 mm, so a worse fit
fails.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from muscle_model.path_surrogate import (DATA_DIR, PathSurrogate, available_models,
                                         chebyshev_terms, load_path_surrogate,
                                         total_degree_exponents)

HELDOUT = Path(__file__).resolve().parent / "data" / "paths"
# macaque-arm-pyomeca: macaque-arm scaled to the human subject of data/vicon-pyomeca (nmloop
# scale, docs/subjects.md), fitted on its own OpenSim samples like the others
MODELS = ("limblab-monkey-arm", "opensim-arm26", "macaque-arm", "macaque-arm-pyomeca")
# (length RMS, length max, moment-arm RMS, moment-arm max), m
TARGET = (0.5e-3, 2e-3, 1e-3, 3e-3)
S_BOUND = 10.0  # m, bound on Σ_t |a_t| of every piece (test_moment_arms_are_minus_...)
_SHOULDER = ("wrapping switches on the shoulder's wrap ellipsoids (SHOULDER_HUMERUS, THORAX: the "
             "path flips to their other side, or starts/stops touching them) along surfaces in "
             "the 3-D shoulder space, not at one coordinate's value: no split; OpenSim's moment "
             "arm jumps there (tools/opensim/path_switches.py measures it) and the smooth "
             "polynomial of the path less its exact straight segments misses it by up to about "
             "half the jump next to the surface")
_ELBOW_AND_SHOULDER = _SHOULDER + " (4-5 spanning coordinates, degree capped at 8 by terms)"
# (model, muscle): ((length RMS, length max, moment-arm RMS, moment-arm max) m, reason);
# comment: achieved on the self-consistent held-out poses, mm
# (limblab bicep_lh, bicep_sh were here, 3.3 / 3.4 mm moment-arm max, until their paths over
# ELBOW_EXTENSOR, BICEPS_SUP and SHOULDER_HUMERUS were computed with all three objects,
# muscle_model.path_multiwrap: now 0.089 0.241 0.097 1.013 and 0.072 0.357 0.082 1.039 mm)
_SUBJECT = ("the subject-scaled arm is 2.94× the macaque's at the shoulder: the same wrapping "
            "switches (" + _SHOULDER.split(" (")[0] + ") give moment-arm jumps 2.94× as large; "
            "achieved ≤ the targets × 2.94")
EXCEPTIONS: dict[tuple[str, str], tuple[tuple[float, float, float, float], str]] = {
    # achieved 0.243 1.424 0.431 3.761, 0.183 1.019 0.287 3.084, 0.168 1.245 0.328 7.151 mm
    ("macaque-arm-pyomeca", "bicep_lh"): ((0.5e-3, 2e-3, 1e-3, 4.2e-3), _SUBJECT),
    ("macaque-arm-pyomeca", "bicep_sh"): ((0.5e-3, 2e-3, 1e-3, 3.4e-3), _SUBJECT),
    ("macaque-arm-pyomeca", "lat_dorsi_inf"): ((0.5e-3, 2e-3, 1e-3, 7.9e-3), _SUBJECT),
}
# Held-out poses where OpenSim's computeMomentArm is not the central difference of its own
# getLength (> 1 mm): wrap-surface solutions whose force direction is not the length's
# gradient (tricep_sho, tricep_lat above elbow 2.02 rad; flex_digit_profundus, palmaris_longus,
# arm26 TRIlong), and tricep_lat's wrapping failure below elbow_flexion 0.4706 rad.
INCONSISTENT = {
    ("limblab-monkey-arm", "bicep_lh"): 21,
    ("limblab-monkey-arm", "bicep_sh"): 15,
    ("limblab-monkey-arm", "deltoid_ant"): 2,
    ("limblab-monkey-arm", "deltoid_med"): 19,
    ("limblab-monkey-arm", "ext_carpi_ulnaris"): 3,
    ("limblab-monkey-arm", "flex_digit_profundus"): 119,
    ("limblab-monkey-arm", "lat_dorsi_inf"): 1,
    ("limblab-monkey-arm", "palmaris_longus"): 135,
    ("limblab-monkey-arm", "supraspinatus"): 17,
    ("limblab-monkey-arm", "teres_minor"): 48,
    ("limblab-monkey-arm", "tricep_lat"): 208,
    ("limblab-monkey-arm", "tricep_lon"): 173,
    ("limblab-monkey-arm", "tricep_sho"): 162,
    ("macaque-arm", "bicep_lh"): 5,
    ("macaque-arm", "bicep_sh"): 8,
    ("macaque-arm", "deltoid_med"): 9,
    ("macaque-arm", "ext_carpi_ulnaris"): 1,
    ("macaque-arm", "flex_digit_profundus"): 99,
    ("macaque-arm", "palmaris_longus"): 106,
    ("macaque-arm", "supraspinatus"): 13,
    ("macaque-arm", "tricep_lat"): 262,
    ("macaque-arm", "tricep_lon"): 202,
    ("macaque-arm", "tricep_sho"): 183,
    ("macaque-arm-pyomeca", "bicep_lh"): 22,
    ("macaque-arm-pyomeca", "bicep_sh"): 24,
    ("macaque-arm-pyomeca", "deltoid_ant"): 7,
    ("macaque-arm-pyomeca", "deltoid_med"): 28,
    ("macaque-arm-pyomeca", "ext_carpi_ulnaris"): 1,
    ("macaque-arm-pyomeca", "flex_carpi_radialis"): 1,
    ("macaque-arm-pyomeca", "flex_carpi_ulnaris"): 9,
    ("macaque-arm-pyomeca", "flex_digit_profundus"): 168,
    ("macaque-arm-pyomeca", "flex_digit_superficialis"): 13,
    ("macaque-arm-pyomeca", "palmaris_longus"): 231,
    ("macaque-arm-pyomeca", "supraspinatus"): 38,
    ("macaque-arm-pyomeca", "teres_minor"): 15,
    ("macaque-arm-pyomeca", "tricep_lat"): 323,
    ("macaque-arm-pyomeca", "tricep_lon"): 402,
    ("macaque-arm-pyomeca", "tricep_sho"): 179,
    ("opensim-arm26", "TRIlong"): 147,
    ("opensim-arm26", "BIClong"): 5}
# Length (RMS, max) bounds on *all* held-out poses, where above the targets (m), comment
# achieved in mm; tricep_lat is compared above elbow_flexion 0.4706 rad only (below it,
# OpenSim's l_MT is 0.7-1.16 m: TRICEP_LAT_WRAP_FAILURE).
LENGTH_ALL_POSES = {
    ("limblab-monkey-arm", "lat_dorsi_inf"): (0.0005, 0.0121),  # 0.387 10.943 mm (one pose; 0.049 max on the self-consistent ones)
    # the subject-scaled arm (2.94× the macaque's at the shoulder, 1.8-2.8× distally)
    ("macaque-arm-pyomeca", "bicep_lh"): (0.0005, 0.0044),         # 0.328 3.959 mm
    ("macaque-arm-pyomeca", "bicep_sh"): (0.0005, 0.0045),         # 0.266 4.089 mm
    ("macaque-arm-pyomeca", "palmaris_longus"): (0.0006, 0.0033),  # 0.524 2.984 mm
    ("macaque-arm-pyomeca", "tricep_lon"): (0.0006, 0.0024),       # 0.489 2.149 mm
}
# elbow_flexion (rad) below which OpenSim wraps tricep_lat the wrong way (path_samples scan);
# macaque-arm is the limblab arm scaled (models/macaque-arm), the failure moves with the scale
# (the subject-scaled arm: anconeus too, its ulna point inside the humerus' ELBOW_ANC cylinder
# below elbow 0.736 rad, l_MT 0.099-… m against 0.048 m)
WRAP_FAILURES = {("macaque-arm", "tricep_lat"): 83, ("macaque-arm", "tricep_lon"): 10,
                 ("macaque-arm-pyomeca", "anconeus"): 148,
                 ("macaque-arm-pyomeca", "tricep_lat"): 145,
                 ("macaque-arm-pyomeca", "tricep_lon"): 56}
# OpenSim's computeMomentArm on coordinates that do not move the path, nonzero at
# self-consistent poses (test_non_spanning_moment_arms_are_zero), and the bound on all poses (m)
NONZERO_NON_SPANNING = {("macaque-arm-pyomeca", "tricep_lat"): "ELBOW_ULNA torus",
                        ("macaque-arm-pyomeca", "tricep_sho"): "ELBOW_ULNA torus"}
NON_SPANNING_MAX = {"macaque-arm-pyomeca": 2.9e-3}
# the surrogate's l_MT where OpenSim fails stays below this (m): on the physical branch
PHYSICAL_MAX_LENGTH = {"macaque-arm": 0.16, "macaque-arm-pyomeca": 0.43}
TRICEP_LAT_WRAP_FAILURE = {"limblab-monkey-arm": 0.4706087506517873,
                           "macaque-arm": 0.5657714229371946,
                           "macaque-arm-pyomeca": 0.7279232905906654}


def _heldout(model):
    """The held-out set, with ``failed`` (poses, muscles): OpenSim wrapping failures by the
    fit's own rule (``fit.length_limits_m`` of the coefficients: l_MT above max_length_ratio ×
    the muscle's median training l_MT; none for models fitted without it)."""
    with np.load(HELDOUT / f"{model}_heldout.npz", allow_pickle=False) as d:
        data = {k: d[k] for k in d.files}
    limits = json.loads((DATA_DIR / f"{model}.json").read_text())["fit"].get("length_limits_m")
    lengths = data["lengths"]
    data["failed"] = np.zeros(lengths.shape, bool)
    if limits:
        data["failed"] = lengths > np.array([limits[str(m)] for m in data["muscles"]])
    return data


def _compared(data, m):
    """Poses where muscle m is compared with the targets: OpenSim self-consistent, not failed."""
    return data["consistent"][:, m] & ~data["failed"][:, m]


@pytest.fixture(scope="module", params=MODELS)
def fitted(request):
    model = request.param
    surrogate = load_path_surrogate(model)
    data = _heldout(model)
    lengths, arms = surrogate.lengths_and_moment_arms(data["poses"])
    return model, surrogate, data, lengths, arms


def _errors(surrogate, data, lengths, arms, m, poses=slice(None)):
    """(length RMS, length max, moment-arm RMS, moment-arm max) of muscle m, m."""
    cols = [surrogate.coordinates.index(c) for c in surrogate.paths[m].coordinates]
    dl = (lengths[:, m] - data["lengths"][:, m])[poses]
    dr = (arms[:, m][:, cols] - data["moment_arms"][:, m][:, cols])[poses]
    return (np.sqrt(np.mean(dl ** 2)), np.abs(dl).max(),
            np.sqrt(np.mean(dr ** 2)), np.abs(dr).max())


def test_packaged_models():
    assert set(MODELS) <= set(available_models())
    for model in MODELS:
        assert (DATA_DIR / f"{model}.json").is_file()


def test_same_muscles_and_coordinates_as_opensim(fitted):
    model, surrogate, data, _, _ = fitted
    assert surrogate.muscles == tuple(data["muscles"])
    assert surrogate.coordinates == tuple(data["coordinates"])


def test_errors_against_heldout_opensim(fitted):
    """Per muscle, on the poses where OpenSim is self-consistent: the targets, or the
    documented bound of EXCEPTIONS."""
    model, surrogate, data, lengths, arms = fitted
    failures = []
    for m, name in enumerate(surrogate.muscles):
        bound, _why = EXCEPTIONS.get((model, name), (TARGET, ""))
        err = _errors(surrogate, data, lengths, arms, m, _compared(data, m))
        if any(e > b for e, b in zip(err, bound)):
            failures.append(f"{name}: " + " ".join(f"{e * 1e3:.3f}" for e in err)
                            + " mm > " + " ".join(f"{b * 1e3:.3f}" for b in bound))
    assert not failures, "\n".join(failures)


def test_exceptions_are_needed(fitted):
    """An exception whose muscle now meets the targets is stale: remove it."""
    model, surrogate, data, lengths, arms = fitted
    for (mdl, name), _ in EXCEPTIONS.items():
        if mdl == model:
            m = surrogate.muscles.index(name)
            err = _errors(surrogate, data, lengths, arms, m, _compared(data, m))
            assert any(e > t for e, t in zip(err, TARGET)), name


def test_wrapping_failures_are_the_documented_ones(fitted):
    """Held-out poses left out as OpenSim wrapping failures (l_MT > max_length_ratio × median):
    macaque-arm's tricep_lat below elbow_flexion 0.5658 (the limblab failure, scaled) and
    tricep_lon at poses of the seed's wider shoulder adduction (l_MT 0.2-1.3 m against
    0.07-0.15 m); the surrogate there stays on the physical branch (≤ 0.16 m; the
    subject-scaled arm: ≤ 0.43 m, against OpenSim's 0.57-… m there and its median 0.36 m)."""
    model, surrogate, data, lengths, _ = fitted
    counts = {(model, n): int(data["failed"][:, m].sum()) for m, n in enumerate(surrogate.muscles)
              if data["failed"][:, m].any()}
    assert counts == {k: v for k, v in WRAP_FAILURES.items() if k[0] == model}
    for (_, name) in counts:
        m = surrogate.muscles.index(name)
        assert np.all(lengths[data["failed"][:, m], m] < PHYSICAL_MAX_LENGTH[model])


def test_opensim_inconsistent_poses_are_the_documented_ones(fitted):
    model, surrogate, data, _, _ = fitted
    counts = {(model, name): int((~data["consistent"][:, m]).sum())
              for m, name in enumerate(surrogate.muscles) if not data["consistent"][:, m].all()}
    assert counts == {k: v for k, v in INCONSISTENT.items() if k[0] == model}


def test_lengths_on_all_heldout_poses(fitted):
    """Lengths also where OpenSim's moment arms contradict its lengths: targets, or
    LENGTH_ALL_POSES; tricep_lat only above its wrapping failure."""
    model, surrogate, data, lengths, arms = fitted
    failures = []
    for m, name in enumerate(surrogate.muscles):
        poses = ~data["failed"][:, m]
        if name == "tricep_lat" and model in TRICEP_LAT_WRAP_FAILURE:
            poses &= data["poses"][:, surrogate.coordinates.index("elbow_flexion")] \
                > TRICEP_LAT_WRAP_FAILURE[model]
        err = _errors(surrogate, data, lengths, arms, m, poses)[:2]
        bound = LENGTH_ALL_POSES.get((model, name), TARGET[:2])
        if any(e > b for e, b in zip(err, bound)):
            failures.append(f"{name}: {err[0] * 1e3:.3f} {err[1] * 1e3:.3f} mm")
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize("model, physical", [("limblab-monkey-arm", (0.110, 0.120)),
                                             ("macaque-arm", (0.092, 0.100)),
                                             ("macaque-arm-pyomeca", (0.285, 0.300))])
def test_tricep_lat_wrapping_failure_is_not_reproduced(model, physical):
    """Below elbow_flexion 0.4706 rad (limblab; 0.5658 scaled) OpenSim 4.6 wraps tricep_lat
    the wrong way round its cylinder (l_MT 0.6-1.16 m against 0.117 m, 0.097 m scaled, just
    above); the surrogate continues the physical branch (limblab 0.114-0.117 m on these
    poses: the ≈ 18 mm moment arm over ≤ 0.12 rad; scaled ≈ 0.84 × that)."""
    surrogate = load_path_surrogate(model)
    data = _heldout(model)
    m = surrogate.muscles.index("tricep_lat")
    e = surrogate.coordinates.index("elbow_flexion")
    below = data["poses"][:, e] <= TRICEP_LAT_WRAP_FAILURE[model]
    assert below.sum() > 10 and np.all(data["lengths"][below, m] > 2 * physical[1])
    lengths = surrogate.lengths(data["poses"][below])[:, m]
    assert np.all((lengths > physical[0]) & (lengths < physical[1])), (lengths.min(), lengths.max())


def test_non_spanning_moment_arms_are_zero(fitted):
    """Structural spanning sets: OpenSim's moment arm on every other coordinate is 0 (to
    rounding) where it is self-consistent, and the surrogate's is exactly 0 (no term has that
    coordinate). Where not (monkey tricep_lat and tricep_sho above elbow_flexion 2.02 rad,
    whose paths lie on humerus and ulna only) OpenSim's computeMomentArm gives up to 0.3 mm
    on the shoulder coordinates. On the subject-scaled arm, OpenSim gives those two muscles
    shoulder moment arms of up to 2.9 mm above elbow_flexion 1.566 rad (where they wrap the
    ulna's ELBOW_ULNA torus) at poses where its spanning moment arms are self-consistent:
    NONZERO_NON_SPANNING, bounded but not zero."""
    model, surrogate, data, _, arms = fitted
    mask = np.zeros((len(surrogate.muscles), len(surrogate.coordinates)), bool)
    for m, p in enumerate(surrogate.paths):
        mask[m, [surrogate.coordinates.index(c) for c in p.coordinates]] = True
    off = np.abs(data["moment_arms"]) * ~mask[None]            # (poses, muscles, coords)
    consistent = data["consistent"][:, :, None].copy()
    for (mdl, name), _ in NONZERO_NON_SPANNING.items():
        if mdl == model:
            consistent[:, surrogate.muscles.index(name)] = False
    assert np.max(off * consistent) < 1e-12
    assert np.max(off) < NON_SPANNING_MAX.get(model, 0.35e-3)
    for (mdl, name) in NONZERO_NON_SPANNING:
        if mdl == model:
            assert np.max(off[:, surrogate.muscles.index(name)]) > 1e-12   # still needed
    assert np.all(arms[:, ~mask] == 0.0)


def _piece_bounds(surrogate):
    """(coordinate index, value) of every piece bound of every muscle."""
    for p in surrogate.paths:
        for piece in p.pieces:
            for c in piece.get("conditions", []):
                j = surrogate.coordinates.index(c["coordinate"])
                for b in c.get("range", c.get("interval")):
                    if b is not None:
                        yield j, b


def _away_from_piece_bounds(surrogate, poses, margin):
    """Poses farther than ``margin`` from every piece bound (where l_MT may jump)."""
    keep = np.ones(len(poses), bool)
    for j, b in _piece_bounds(surrogate):
        keep &= np.abs(poses[:, j] - b) > margin
    return keep


def test_moment_arms_are_minus_the_length_derivative(fitted):
    """r = −∂l/∂q against the central difference of ``lengths``, step h = 1e-5 rad.

    Error of the difference: truncation h²/6·|∂³l/∂q³| plus rounding ≲ 2ε·S/(2h), with S the
    largest Σ_t |a_t T_t(x)| of a muscle (|T_n| ≤ 1 on [−1, 1], so S ≤ Σ_t |a_t|). Measured on
    these poses: |∂³l/∂q³| ≤ 6 m/rad³ (difference of r at 1e-3 rad), so truncation ≤ 1e-10 m;
    S_BOUND bounds Σ|a_t| (checked below), so rounding ≤ 2.2e-16·S_BOUND/1e-5 ≤ 2.2e-10 m.
    Both well below 1e-8 m. Poses within 2h of a piece bound are left out (the difference
    would straddle a jump or kink)."""
    model, surrogate, data, _, arms = fitted
    sums = np.add.reduceat(np.abs(surrogate.coefficients), surrogate._starts)
    assert sums.max() < S_BOUND
    q = data["poses"][:200]
    keep = _away_from_piece_bounds(surrogate, q, 2e-5)
    q, r = q[keep], arms[:200][keep]
    h = 1e-5
    for j in range(q.shape[1]):
        step = np.zeros(q.shape[1])
        step[j] = h
        fd = -(surrogate.lengths(q + step) - surrogate.lengths(q - step)) / (2 * h)
        np.testing.assert_allclose(r[:, :, j], fd, rtol=0, atol=1e-8)


def test_batches_and_single_poses_agree(fitted):
    model, surrogate, data, lengths, arms = fitted
    q = data["poses"][:6]
    np.testing.assert_array_equal(surrogate.lengths(q[2]), lengths[2])
    np.testing.assert_array_equal(surrogate.moment_arms(q[2]), arms[2])
    grid = q.reshape(2, 3, -1)
    assert surrogate.lengths(grid).shape == (2, 3, len(surrogate.muscles))
    np.testing.assert_allclose(surrogate.moment_arms(grid).reshape(6, *arms.shape[1:]),
                               arms[:6], rtol=0, atol=1e-15)


def test_wrong_number_of_coordinates_is_refused():
    surrogate = load_path_surrogate("opensim-arm26")
    with pytest.raises(ValueError, match="r_shoulder_elev"):
        surrogate.lengths(np.zeros(3))
    with pytest.raises(FileNotFoundError, match="opensim-arm26"):
        load_path_surrogate("no-such-model")


def test_chebyshev_terms_and_their_gradient():
    """Degree table (all total degrees ≤ d, C(n+d, d) rows), T_n and the analytic gradient."""
    exps = total_degree_exponents(3, 4)
    assert len(exps) == 35 and exps.sum(axis=1).max() == 4
    assert len({tuple(e) for e in exps}) == 35
    x = np.array([[0.3, -0.7, 0.0], [-0.95, 0.5, 0.9]])
    value, grad = chebyshev_terms(x, exps, derivative=True)
    cheb = np.cos(exps[None] * np.arccos(x[:, None, :]))        # T_n(x) = cos(n arccos x)
    np.testing.assert_allclose(value, np.prod(cheb, axis=-1), atol=1e-14)
    for j in range(3):
        dx = np.zeros(3)
        dx[j] = 1e-6
        xp, xm = np.clip(x + dx, -1, 1), np.clip(x - dx, -1, 1)
        fd = (chebyshev_terms(xp, exps) - chebyshev_terms(xm, exps)) / (xp - xm)[:, j, None]
        np.testing.assert_allclose(grad[:, j], fd, atol=1e-6)


def test_conditional_point_piece_is_chosen_as_opensim_does():
    """flex_digit_profundus-P2 is active for radial_pronation in [−1.5708, 0.352382]
    (inclusive, as OpenSim's ConditionalPathPoint): the active piece is in force there."""
    surrogate = load_path_surrogate("limblab-monkey-arm")
    m = surrogate.muscles.index("flex_digit_profundus")
    pieces = surrogate.paths[m].pieces
    conds = [c for piece in pieces for c in piece.get("conditions", []) if "range" in c]
    assert {c["active"] for c in conds} == {True, False}
    assert all(c["coordinate"] == "radial_pronation" and c["range"] == [-1.5708, 0.352382]
               for c in conds)
    q = np.zeros((3, len(surrogate.coordinates)))
    q[:, surrogate.coordinates.index("elbow_flexion")] = 1.5
    q[:, surrogate.coordinates.index("radial_pronation")] = [0.352382, 0.352382 + 1e-9, -1.0]
    mask = surrogate._piece_mask(q)
    assert np.all(mask.sum(axis=-1)[None] >= 1)
    start = sum(len(p.pieces) for p in surrogate.paths[:m])
    active = [i for i, piece in enumerate(pieces)
              if any(c.get("active") is True for c in piece.get("conditions", []))]
    assert all(mask[0, start + i] == 1 and mask[2, start + i] == 1 for i in active)
    assert all(mask[1, start + i] == 0 for i in active)


def test_exactly_one_piece_per_muscle_is_in_force(fitted):
    """At the held-out poses and exactly at every piece bound (and just beyond it)."""
    model, surrogate, data, _, _ = fitted
    poses = [data["poses"]]
    for j, b in _piece_bounds(surrogate):
        for v in (b - 1e-9, b, b + 1e-9):
            q = data["poses"][:20].copy()
            q[:, j] = v
            poses.append(q)
    q = np.concatenate(poses)
    np.testing.assert_array_equal(surrogate._piece_mask(q) @ surrogate._membership, 1.0)


def test_segment_kinematics_of_a_hinge():
    """A body turning about z by q (joint at the ground origin): the segment from the ground
    point (1, 0, 0) to the body point (1, 0, 0) m has length 2 |sin(q/2)| m and gradient
    cos(q/2) sign(q) (exact to rounding, 1e-12); a second coordinate that moves nothing has
    gradient 0."""
    from muscle_model.path_kinematics import SegmentKinematics
    eye = np.eye(4).tolist()
    kin = SegmentKinematics({
        "bodies": [{"name": "link", "parent": -1, "before": eye, "after": eye,
                    "rotations": [{"axis": [0, 0, 1], "coordinate": 0, "slope": 1.0,
                                   "offset": 0.0}], "translation": [0, 0, 0]}],
        "segments": [[-1, [1.0, 0.0, 0.0], 0, [1.0, 0.0, 0.0]]]}, n_coords=2)
    q = np.array([[0.3, 5.0], [-1.2, 0.0], [2.5, -1.0]])
    length, grad = kin.lengths_and_gradients(q)
    np.testing.assert_allclose(length[:, 0], 2 * np.abs(np.sin(q[:, 0] / 2)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(grad[:, 0, 0], np.cos(q[:, 0] / 2) * np.sign(q[:, 0]),
                               rtol=0, atol=1e-12)
    assert np.all(grad[:, 0, 1] == 0.0)


def test_a_copy_without_straight_segments_leaves_the_surrogate_alone():
    """``without_straight_segments`` (cost_growth.py's comparison) drops exactly the segments'
    lengths, and the surrogate it was made from is unchanged."""
    from muscle_model.path_kinematics import SegmentKinematics
    surrogate = load_path_surrogate("macaque-arm")
    data = json.loads((DATA_DIR / "macaque-arm.json").read_text())
    q = _heldout("macaque-arm")["poses"][:20]
    before = surrogate.lengths(q)
    bare = surrogate.without_straight_segments()
    assert surrogate.n_straight_segments == len(data["kinematics"]["segments"]) > 0
    assert bare.n_straight_segments == 0
    np.testing.assert_array_equal(surrogate.lengths(q), before)
    seg, _ = SegmentKinematics(data["kinematics"], len(surrogate.coordinates)).lengths_and_gradients(q)
    per_muscle = np.stack([seg[:, m.get("segments", [])].sum(axis=1) for m in data["muscles"]], axis=1)
    np.testing.assert_allclose(before - bare.lengths(q), per_muscle, rtol=0, atol=1e-12)
