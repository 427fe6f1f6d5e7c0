"""Inverse kinematics (P 2.14) on markers generated from known angles.

Tolerances: without noise the solver stops at a step of X_TOL = 1e-10 rad on a problem whose
residual is 0 at the generating angles, so they are recovered to far better than 1e-6 rad (the
bound used). With marker noise the angles move by ≈ noise / lever arm: on the macaque arm, 0.5 mm of
noise (σ per axis, every marker, every frame, no filtering) gives 0.14-0.30° RMS at the shoulder
and elbow (bound 1°) but 1.5-2.1° at the radial pronation and the wrist, whose markers are
1-2 cm from their axes (bound 3°); the error grows linearly with σ (1 mm: 0.3-0.6° and 2.9-4.1°).
"""
from __future__ import annotations

import numpy as np
import pytest

from arm_dynamics import rigid_body as rbm
from arm_dynamics.inverse_kinematics import coordinate_limits, solve_ik
from arm_dynamics.osim import load_osim
from arm_dynamics.skeleton import find_model_file


@pytest.fixture(scope="module")
def arm26():
    return rbm.from_osim(load_osim(find_model_file("opensim-arm26/arm26.osim")))


@pytest.fixture(scope="module")
def macaque():
    return rbm.from_osim(load_osim(find_model_file("macaque-arm/macaque-arm.osim")))


def _trajectory(rb, n, seed=0):
    """Smooth angles inside the limits (5 %–95 % of each range), (n, n_coordinates)."""
    lo, hi = coordinate_limits(rb)
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, len(lo))
    s = np.linspace(0.0, 1.0, n)[:, None]
    return lo + (hi - lo) * (0.5 + 0.45 * np.sin(2 * np.pi * s + phase))


def _markers(rb, q):
    return np.array([rbm.marker_positions(rb, qk) for qk in q])


@pytest.mark.parametrize("body", ["arm26", "macaque"])
def test_ik_recovers_the_generating_angles_without_noise(body, request):
    rb = request.getfixturevalue(body)
    q = _trajectory(rb, 25)
    result = solve_ik(rb, rb.markers, _markers(rb, q))
    assert result.success.all()
    assert np.max(np.abs(result.position - q)) < 1e-6
    assert np.max(result.rms_error) < 1e-8


def test_ik_with_half_a_millimetre_of_noise_on_the_macaque(macaque):
    q = _trajectory(macaque, 60, seed=1)
    rng = np.random.default_rng(2)
    noisy = _markers(macaque, q) + rng.normal(0.0, 0.0005, (60, len(macaque.markers), 3))
    result = solve_ik(macaque, macaque.markers, noisy)
    rms = np.rad2deg(np.sqrt(np.mean((result.position - q) ** 2, axis=0)))
    assert np.all(rms[:4] < 1.0) and np.all(rms[4:] < 3.0), rms


def test_a_missing_marker_has_no_weight_and_weights_are_per_marker(arm26):
    q = _trajectory(arm26, 5)
    x = _markers(arm26, q)
    x[2, 0] = np.nan                     # r_acromion missing in frame 2: 2 markers, 2 dof
    result = solve_ik(arm26, arm26.markers, x, weights=[1.0, 2.0, 0.5])
    assert np.max(np.abs(result.position - q)) < 1e-6
    assert np.isnan(result.marker_error[2, 0]) and np.isfinite(result.marker_error[2, 1:]).all()


def test_angles_stay_within_the_joint_limits(arm26):
    lo, hi = coordinate_limits(arm26)
    beyond = np.array([[0.3, hi[1] + 0.4]])          # elbow 0.4 rad past its upper limit
    result = solve_ik(arm26, arm26.markers, _markers(arm26, beyond))
    assert result.position[0, 1] == pytest.approx(hi[1], abs=1e-9)
    assert np.all(result.position >= lo) and np.all(result.position <= hi)


def test_unknown_markers_and_bad_shapes_are_errors(arm26):
    with pytest.raises(KeyError, match="nope"):
        solve_ik(arm26, ["nope"], np.zeros((1, 1, 3)))
    with pytest.raises(ValueError, match="expected"):
        solve_ik(arm26, arm26.markers, np.zeros((4, 2, 3)))
