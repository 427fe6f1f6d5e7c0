"""The tendon slack fit that centres l̃M's operating range (muscle_model.operating_range).

Tolerances: the bisection stops at tol·l_opt (1e-10 here), so the centred range's midpoint
is within 1e-10 × the largest slope |∂l̃M/∂l_s| ≤ 1/(l_opt cos α) · l_opt ≤ 1.1 of the band's
centre: 1e-8 is asserted.
"""
import numpy as np
import pytest

from muscle_model.hill_mtu import MTUParameters, equilibrium_fibre_length, rigid_tendon_fibre_length
from muscle_model.operating_range import (MIN_TENDON_SLACK, fit_tendon_slack, length_levels,
                                          normalized_fibre_length_range, rigid_normalized_range,
                                          workspace_poses)


def _params(l_opt, alpha, l_s=0.05):
    n = len(l_opt)
    return MTUParameters(max_isometric_force=np.full(n, 100.0), optimal_fibre_length=np.array(l_opt),
                         tendon_slack_length=np.full(n, l_s), pennation_at_optimal=np.array(alpha))


def test_fitted_slack_centres_the_rigid_range_on_one():
    l_mt = np.linspace(0.10, 0.13, 50)[:, None] * np.ones(3)     # 3 cm excursion
    l_mt[:, 2] += 0.02
    p = _params([0.05, 0.06, 0.04], [0.0, 0.3, 0.2])
    l_s = fit_tendon_slack(l_mt, p, tol=1e-10)
    for m in range(3):
        lo, hi = rigid_normalized_range(l_mt[:, m], p.optimal_fibre_length[m], p.height[m], l_s[m])
        assert 0.5 * (lo + hi) == pytest.approx(1.0, abs=1e-8)
        assert 0.6 <= lo and hi <= 1.4
    # no pennation: l_M = l_MT − l_s, so the centring is closed form (mean of the extremes − l_opt)
    assert l_s[0] == pytest.approx(0.115 - 0.05, abs=1e-9)


def test_an_excursion_wider_than_the_band_cannot_fit_and_is_visible():
    """A 6 cm excursion on l_opt 5 cm spans 1.2 optimal lengths > 0.8: still centred, but the
    range exceeds the band, which the caller reports."""
    l_mt = np.linspace(0.10, 0.16, 50)[:, None]
    p = _params([0.05], [0.0])
    l_s = fit_tendon_slack(l_mt, p, tol=1e-10)
    lo, hi = rigid_normalized_range(l_mt[:, 0], 0.05, 0.0, l_s[0])
    assert hi - lo == pytest.approx(1.2, abs=1e-9) and lo < 0.6 and hi > 1.4


def test_a_path_too_short_for_its_fibre_gets_the_minimum_tendon():
    l_mt = np.linspace(0.02, 0.03, 20)[:, None]      # shorter than l_opt 5 cm everywhere
    assert fit_tendon_slack(l_mt, _params([0.05], [0.0]))[0] == MIN_TENDON_SLACK


def test_range_includes_rigid_and_elastic_equilibria():
    l_mt = np.linspace(0.10, 0.13, 30)[:, None] * np.ones(2)
    p = _params([0.05, 0.06], [0.0, 0.3], l_s=0.06)
    lo, hi = normalized_fibre_length_range(l_mt, p, (0.01, 1.0))
    rigid = rigid_tendon_fibre_length(l_mt, p) / p.optimal_fibre_length
    strong = equilibrium_fibre_length(l_mt, np.ones(2), p) / p.optimal_fibre_length
    weak = equilibrium_fibre_length(l_mt, np.full(2, 0.01), p) / p.optimal_fibre_length
    # the extremes over all 30 poses (bisection to 1e-12 l_opt there, 1e-10 in the range)
    np.testing.assert_allclose(lo, np.minimum.reduce([rigid.min(0), weak.min(0), strong.min(0)]), rtol=0, atol=1e-9)
    np.testing.assert_allclose(hi, np.maximum.reduce([rigid.max(0), weak.max(0), strong.max(0)]), rtol=0, atol=1e-9)
    assert np.all(strong.min(0) < rigid.min(0))       # under F_max the tendon stretches


def test_workspace_poses_are_deterministic_and_inside():
    a = workspace_poses(np.array([-1.0, 0.0]), np.array([1.0, 2.0]), 100, 3)
    b = workspace_poses(np.array([-1.0, 0.0]), np.array([1.0, 2.0]), 100, 3)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (104, 2) and a.min(0).tolist() == [-1.0, 0.0] and a.max(0).tolist() == [1.0, 2.0]
    # one pose per stratum of each coordinate
    assert sorted(np.floor((a[:100, 0] + 1.0) / 2.0 * 100).astype(int).tolist()) == list(range(100))


def test_elastic_fit_centres_the_combined_range_and_fibres_grow_with_the_mtu():
    """With activations the fit centres the range over rigid and elastic equilibria; the
    fibre length is nondecreasing in l_MT on 9 levels (what lets the range use the two
    extremes only)."""
    l_mt = np.linspace(0.10, 0.13, 40)[:, None] * np.ones(2)
    p = _params([0.05, 0.06], [0.0, 0.3])
    acts = (0.01, 1.0)
    l_s = fit_tendon_slack(l_mt, p, activations=acts, tol=1e-10)
    q = p.replace(tendon_slack_length=l_s)
    lo, hi = normalized_fibre_length_range(l_mt, q, acts)
    np.testing.assert_allclose(0.5 * (lo + hi), 1.0, atol=1e-8)
    assert np.all(l_s < fit_tendon_slack(l_mt, p, tol=1e-10))   # force shortens the fibre
    levels = length_levels(l_mt, 9)
    for a in acts:
        l_m = equilibrium_fibre_length(levels, np.full(2, a), q)
        assert np.all(np.diff(l_m, axis=0) >= 0.0)
    lo9, hi9 = normalized_fibre_length_range(l_mt, q, acts, n_levels=9)
    np.testing.assert_allclose([lo9, hi9], [lo, hi], rtol=0, atol=1e-9)
