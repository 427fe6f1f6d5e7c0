"""The scaled path surrogate (nmloop scale without --paths; muscle_model.path_scaling) against
OpenSim 4.6's own lengths and moment arms of the scaled model.

Reference: ``muscle_model/test/data/paths/macaque-arm-pyomeca_heldout.npz``, OpenSim's
``getLength`` and ``computeMomentArm`` on the shipped ``macaque-arm-pyomeca.osim`` (macaque-arm
scaled to the pyomeca subject) at the 800 held-out poses of macaque-arm
(``tools/opensim/path_samples.py --model macaque-arm-pyomeca --sets heldout``), compared where
OpenSim is self-consistent and not past its length limit (1.5 × the median, its wrapping
failures), as ``muscle_model/test/test_path_surrogate.py`` does.

Bounds, per muscle (length RMS, length max, moment-arm RMS, moment-arm max):
- a muscle whose path the scaling maps exactly (no wrap object left to the polynomial on a
  segment scaled differently from its path points): the fitted surrogates' targets (0.5, 2,
  1, 3 mm) × the largest factor of its segments — the unscaled fit's own error, scaled;
- the others that exceed those (of the muscles ``approximate_paths`` flags; brachialis and
  ext_carpi_rad_longus, flagged, stay within them): what was measured × 1.1, rounded up to
  0.1 mm, with the reason. Their wrap surfaces (on the humerus, × 2.94) and the points that wrap over
  them (on the forearm, × 1.78-2.36) are scaled differently, so OpenSim's wrapped path is
  not a scaled copy of the unscaled one; the polynomial's ratio cannot follow. The shipped
  body therefore uses a fit on the scaled model (``--paths macaque-arm-pyomeca``, tested
  against the same samples by test_path_surrogate.py).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from arm_dynamics.osim import load_osim
from arm_dynamics.skeleton import find_model_file
from muscle_model.path_surrogate import PathSurrogate
from neuromuscular_bringup import subject
from neuromuscular_bringup.replay import load_marker_bag

REPO = Path(__file__).resolve().parents[4]
HELDOUT = REPO / "ros2_ws/src/muscle_model/test/data/paths/macaque-arm-pyomeca_heldout.npz"
TARGET = np.array([0.5e-3, 2e-3, 1e-3, 3e-3])
MAX_LENGTH_RATIO = 1.5
_ELBOW = "wraps the humerus' ELBOW_EXTENSOR cylinder (× 2.94) from points on the forearm"
# muscle: ((length RMS, length max, moment-arm RMS, moment-arm max) mm, reason)
APPROXIMATE = {
    "anconeus": ((23.4, 43.2, 23.3, 36.2), "its ulna point (× 1.78) lies inside the humerus' "
                 "ELBOW_ANC cylinder (× 2.94) below elbow 0.74 rad, where OpenSim's path jumps "
                 "51 mm (its l_MT is 48 mm)"),
    "bicep_lh": ((1.9, 9.0, 1.5, 11.2), _ELBOW + " and BICEPS_SUP"),
    "bicep_sh": ((1.9, 9.0, 1.4, 11.2), _ELBOW + " and BICEPS_SUP"),
    "dorsoepitrochlearis": ((2.0, 3.3, 0.8, 2.2), _ELBOW),
    "tricep_lat": ((7.4, 13.7, 4.0, 7.3), _ELBOW + " and the ulna's ELBOW_ULNA torus"),
    "tricep_lon": ((1.7, 3.2, 1.6, 4.0), _ELBOW + " and the ulna's ELBOW_ULNA torus"),
    "tricep_sho": ((6.4, 13.7, 3.6, 7.4), _ELBOW + " and the ulna's ELBOW_ULNA torus"),
}


@pytest.fixture(scope="module")
def scaled(tmp_path_factory):
    m = load_marker_bag(REPO / "bags/mocap/pyomeca-arm").markers
    markers = {n: m.values[:, i, :] for i, n in enumerate(m.entities)}
    out = subject.scale_body_to_subject(
        "macaque-arm", REPO / "data/vicon-pyomeca/scaleSettings.xml", markers, m.times_s,
        "scaled", tmp_path_factory.mktemp("subject"), source="bags/mocap/pyomeca-arm")
    with np.load(HELDOUT, allow_pickle=False) as d:
        data = {k: d[k] for k in d.files}
    return out, PathSurrogate.load(out.paths_file), data


def _largest_factor(summary: dict) -> dict[str, float]:
    model = load_osim(find_model_file("macaque-arm/macaque-arm.osim"))
    groups = subject.body_groups(model)
    return {m.name: max(summary["group_factors"][groups[p.body]] for p in m.path_points)
            for m in model.muscles}


def _errors(surrogate, data, lengths, arms, m):
    ok = data["consistent"][:, m] & (data["lengths"][:, m]
                                     <= MAX_LENGTH_RATIO * np.median(data["lengths"][:, m]))
    cols = [surrogate.coordinates.index(c) for c in surrogate.paths[m].coordinates]
    dl = (lengths[:, m] - data["lengths"][:, m])[ok]
    dr = (arms[:, m][:, cols] - data["moment_arms"][:, m][:, cols])[ok]
    return np.array([np.sqrt(np.mean(dl ** 2)), np.abs(dl).max(),
                     np.sqrt(np.mean(dr ** 2)), np.abs(dr).max()]), int(ok.sum())


def test_same_poses_muscles_and_coordinates_as_the_opensim_samples(scaled):
    _, surrogate, data = scaled
    assert surrogate.muscles == tuple(data["muscles"])
    assert surrogate.coordinates == tuple(data["coordinates"])


def test_scaled_paths_against_opensim_on_the_scaled_model(scaled):
    out, surrogate, data = scaled
    factor = _largest_factor(out.summary)
    lengths, arms = surrogate.lengths_and_moment_arms(data["poses"])
    failures = []
    for m, name in enumerate(surrogate.muscles):
        err, n = _errors(surrogate, data, lengths, arms, m)
        assert n >= 380, (name, n)     # most poses compared (tricep_lon: 388 of 800)
        bound = (np.array(APPROXIMATE[name][0]) * 1e-3 if name in APPROXIMATE
                 else TARGET * factor[name])
        if np.any(err > bound):
            failures.append(f"{name}: {np.round(err * 1e3, 3)} mm > {np.round(bound * 1e3, 3)}")
    assert not failures, "\n".join(failures)


def test_the_approximate_muscles_are_flagged_and_the_bounds_are_needed(scaled):
    """Every muscle with its own bound is one nmloop scale flags; each bound is needed."""
    out, surrogate, data = scaled
    assert set(APPROXIMATE) <= set(out.summary["approximate_paths"])
    factor = _largest_factor(out.summary)
    lengths, arms = surrogate.lengths_and_moment_arms(data["poses"])
    for name in APPROXIMATE:
        err, _ = _errors(surrogate, data, lengths, arms, surrogate.muscles.index(name))
        assert np.any(err > TARGET * factor[name]), name
