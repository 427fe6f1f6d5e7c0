"""De Groote–Fregly 2016 curves against OpenSim 4.6's ``DeGrooteFregly2016Muscle`` (issue 17).

Reference values: ``test/data/opensim_degroote_reference.json``, written by
``tools/opensim/degroote_reference.py`` with OpenSim 4.6 (not needed here): the muscle's
public curve functions for four property sets (the defaults and non-default ones), on grids
inside and beyond the normal ranges.

Tolerance 1e-12 relative (plus 1e-15 absolute for the zeros of the passive curve and of the
active slope). Measured: values of all six curves are bit-identical to OpenSim's; the
f_L slope differs by ≤ 5.3e-16 relative (numpy's and the C library's exp); dl̃_T/df_T by
≤ 6.2e-15 relative (here 1/(k_T (f + c3)), OpenSim 1/f_T'(l̃_T(f)), equal in exact
arithmetic). OpenSim has no public f-v slope: ours is checked against central differences
of OpenSim's values (h = 1e-6: measured ≤ 3.3e-8 relative, bound 1e-7) and, exactly, by
f_V'(ṽ(f)) · ṽ'(f) = 1 (≤ 1e-14).
"""
import json
from pathlib import Path

import numpy as np
import pytest

from muscle_model import degroote2016_curves as dgf
from muscle_model import hill_mtu
from muscle_model.curve_sets import CURVE_SETS, curve_set, degroote2016_curve_set

REF = json.loads((Path(__file__).parent / "data" / "opensim_degroote_reference.json").read_text())
RTOL, ATOL = 1e-12, 1e-15
PROPERTIES = ("active_force_width_scale", "passive_fiber_strain_at_one_norm_force",
              "tendon_strain_at_one_norm_force", "fiber_damping", "ignore_passive_fiber_force")

CURVES = {   # reference key → (its argument's key, our function of (x, params))
    "active_force_length": ("norm_fiber_length", dgf.active_force_length),
    "active_force_length_derivative": ("norm_fiber_length", dgf.active_force_length_derivative),
    "passive_force_length": ("norm_fiber_length", dgf.passive_force_length),
    "passive_force_length_derivative": ("norm_fiber_length", dgf.passive_force_length_derivative),
    "force_velocity": ("norm_fiber_velocity", lambda v, p: dgf.force_velocity(v)),
    "force_velocity_inverse": ("force_velocity_multiplier",
                               lambda f, p: dgf.force_velocity_inverse(f)),
    "tendon_force_length": ("norm_tendon_length", dgf.tendon_force_length),
    "tendon_force_length_derivative": ("norm_tendon_length", dgf.tendon_force_length_derivative),
    "tendon_force_length_inverse": ("norm_tendon_force", dgf.tendon_force_length_inverse),
    "tendon_force_length_inverse_derivative": ("norm_tendon_force",
                                               dgf.tendon_force_length_inverse_derivative),
}


def _params(ref_set) -> dgf.DeGrooteFregly2016Parameters:
    return dgf.DeGrooteFregly2016Parameters(**{k: ref_set["properties"][k] for k in PROPERTIES})


@pytest.mark.parametrize("set_name", sorted(REF["property_sets"]))
@pytest.mark.parametrize("curve", sorted(CURVES))
def test_curves_match_opensim(set_name, curve):
    ref = REF["property_sets"][set_name]
    arg, fn = CURVES[curve]
    np.testing.assert_allclose(fn(np.array(ref[arg]), _params(ref)), ref[curve],
                               rtol=RTOL, atol=ATOL)


def test_grids_reach_beyond_the_normal_ranges():
    ref = REF["property_sets"]["default"]
    l = ref["norm_fiber_length"]
    assert min(l) < dgf.MIN_NORM_FIBER_LENGTH and max(l) > dgf.MAX_NORM_FIBER_LENGTH
    assert min(ref["norm_fiber_velocity"]) < -1 and max(ref["norm_fiber_velocity"]) > 1
    assert min(ref["force_velocity_multiplier"]) < 0 and max(ref["force_velocity_multiplier"]) > 1.8
    assert min(ref["norm_tendon_length"]) < 1 and min(ref["norm_tendon_force"]) < 0
    assert max(ref["norm_tendon_force"]) > 5              # OpenSim bounds the state to [0, 5]


@pytest.mark.parametrize("set_name", sorted(REF["property_sets"]))
def test_force_velocity_slopes(set_name):
    ref = REF["property_sets"][set_name]
    v = np.array(ref["norm_fiber_velocity"])
    f = np.array(ref["force_velocity_multiplier"])
    np.testing.assert_allclose(dgf.force_velocity_derivative(v),
                               ref["force_velocity_central_difference"], rtol=1e-7)
    np.testing.assert_allclose(dgf.force_velocity_inverse_derivative(f),
                               ref["force_velocity_inverse_central_difference"], rtol=1e-7)
    np.testing.assert_allclose(dgf.force_velocity_derivative(dgf.force_velocity_inverse(f))
                               * dgf.force_velocity_inverse_derivative(f), 1.0, rtol=1e-14)
    np.testing.assert_allclose(dgf.force_velocity(dgf.force_velocity_inverse(f)), f,
                               rtol=1e-13, atol=1e-15)


def test_defaults_are_opensims():
    p = REF["property_sets"]["default"]["properties"]
    for name in PROPERTIES:
        assert getattr(dgf.DEFAULT, name) == p[name], name
    assert dgf.MIN_NORM_FIBER_LENGTH == p["min_norm_fiber_length"]
    assert dgf.MAX_NORM_FIBER_LENGTH == p["max_norm_fiber_length"]
    assert p["max_contraction_velocity"] == 10.0          # hill_mtu's default v_max too
    assert hill_mtu.MTUParameters(1.0, 1.0, 1.0, 0.0).max_contraction_velocity[0] == 10.0


def test_key_points():
    p = dgf.DEFAULT
    assert dgf.active_force_length(1.0) == pytest.approx(1.0, abs=1e-15)
    assert dgf.passive_force_length(0.2) == pytest.approx(0.0, abs=1e-15)
    assert dgf.passive_force_length(1.6) == pytest.approx(1.0, abs=1e-14)
    assert dgf.force_velocity(-1.0) == pytest.approx(0.0, abs=1e-15)
    assert dgf.force_velocity(0.0) == pytest.approx(1.0, abs=1e-15)
    assert dgf.tendon_force_length(1.0) == 0.0
    assert dgf.tendon_force_length(1.049) == pytest.approx(1.0, abs=1e-15)
    assert p.tendon_stiffness_kT == pytest.approx(np.log(6.0) / 0.049, rel=1e-15)
    wide = dgf.DeGrooteFregly2016Parameters(active_force_width_scale=2.0)
    # the width scale s stretches f_L about its peak: f_L,s(1 + s d) = f_L(1 + d)
    d = np.linspace(-0.5, 0.5, 11)
    np.testing.assert_allclose(dgf.active_force_length(1.0 + 2.0 * d, wide),
                               dgf.active_force_length(1.0 + d), rtol=1e-15)
    # OpenSim's log(0), log(< 0)
    assert list(dgf.tendon_force_length_inverse([-0.2, -1.0]).astype(str)) == ["-inf", "nan"]
    assert list(dgf.tendon_force_length_inverse_derivative([-0.2, -1.0]).astype(str)) \
        == ["inf", "nan"]


@pytest.mark.parametrize("entry", REF["refused"], ids=lambda e: e["property"])
def test_refuses_what_opensim_refuses(entry):
    # OpenSim's finalizeFromProperties raised for each of these values (its message stored)
    assert "was not met" in entry["message"]
    with pytest.raises(ValueError, match=f"{entry['property']} must be"):
        dgf.DeGrooteFregly2016Parameters(**{entry["property"]: entry["value"]})


def test_refuses_bad_values_per_muscle_and_non_finite():
    with pytest.raises(ValueError, match=r"active_force_width_scale must be finite and >= 1 "
                                         r"\(OpenSim 4.6 refuses it otherwise\), got 0.5"):
        dgf.DeGrooteFregly2016Parameters(active_force_width_scale=[1.0, 0.5, 2.0])
    with pytest.raises(ValueError, match="tendon_strain_at_one_norm_force"):
        dgf.DeGrooteFregly2016Parameters(tendon_strain_at_one_norm_force=float("nan"))
    with pytest.raises(ValueError, match="ignore_passive_fiber_force"):
        dgf.DeGrooteFregly2016Parameters(ignore_passive_fiber_force="yes")
    # one value per muscle broadcasts against the muscles' lengths
    p = dgf.DeGrooteFregly2016Parameters(passive_fiber_strain_at_one_norm_force=[0.4, 0.6])
    np.testing.assert_allclose(dgf.passive_force_length(np.array([1.4, 1.6]), p), 1.0,
                               rtol=1e-14)


def test_registered_curve_set_and_builder():
    c = curve_set("degroote2016")
    assert c is CURVE_SETS["degroote2016"]
    assert c.min_active_norm_fibre_length == 0.2
    assert c.tendon_strain_at_one_norm_force == 0.049
    wide = dgf.DeGrooteFregly2016Parameters(active_force_width_scale=1.5,
                                           tendon_strain_at_one_norm_force=0.033)
    cw = degroote2016_curve_set(wide)
    assert cw.name == ("degroote2016(active_force_width_scale=1.5, "
                       "tendon_strain_at_one_norm_force=0.033)")
    assert cw.name not in CURVE_SETS
    x = np.linspace(0.5, 1.5, 7)
    np.testing.assert_array_equal(cw.active_force_length(x), dgf.active_force_length(x, wide))
    np.testing.assert_array_equal(cw.tendon_force_length(1.0 + x / 10),
                                  dgf.tendon_force_length(1.0 + x / 10, wide))
    assert cw.tendon_strain_at_one_norm_force == 0.033


def test_hill_mtu_uses_the_curve_set():
    """The MTU code takes the set by name: the static equilibrium balances fibre and tendon,
    and the elastic-tendon velocity at that fibre length is zero."""
    params = hill_mtu.MTUParameters([500.0, 300.0], [0.1, 0.08], [0.2, 0.05], [0.1, 0.0],
                                    curve_set="degroote2016")
    l_mt = np.array([0.31, 0.13])
    state = hill_mtu.equilibrium_state(l_mt, 0.6, params)
    np.testing.assert_allclose(state.fibre_force * np.cos(state.pennation_angle),
                               state.tendon_force, rtol=1e-9)
    v = hill_mtu.fibre_velocity(l_mt, state.fibre_length, 0.6, params)
    np.testing.assert_allclose(v, 0.0, atol=1e-8)


def _mtu_rows(equilibrium: bool):
    rows = [r for r in REF["mtu_states"] if r["equilibrium"] == equilibrium]
    assert rows
    for r in rows:
        params = hill_mtu.MTUParameters(r["max_isometric_force"], r["optimal_fiber_length"],
                                        r["tendon_slack_length"], r["pennation_angle_at_optimal"],
                                        curve_set="degroote2016")
        yield r, params, degroote2016_curve_set(_params(REF["property_sets"][r["property_set"]]))


def test_hill_mtu_equilibrium_matches_opensims_muscle():
    """OpenSim's equilibrateMuscles (bisection on the normalized tendon force, tolerance 1e-10)
    and hill_mtu's (bisection on l_M, 1e-12 l_opt): measured ≤ 1.0e-11 l_opt in fibre length,
    ≤ 7.6e-11 F_max in tendon force."""
    for r, params, curves in _mtu_rows(True):
        s = hill_mtu.equilibrium_state(r["l_mt"], r["activation"], params, curves)
        assert abs(s.fibre_length[0] - r["fibre_length"]) < 1e-10 * r["optimal_fiber_length"]
        assert abs(s.tendon_force[0] - r["tendon_force"]) < 1e-9 * r["max_isometric_force"]
        assert abs(s.pennation_angle[0] - r["pennation_angle"]) < 1e-9


def test_hill_mtu_fibre_velocity_matches_opensims_explicit_muscle():
    """Off equilibrium (OpenSim's normalized tendon force set, its fibre length given to
    hill_mtu): the explicit fibre velocity f_V⁻¹((f_T/cos α − f_PE)/(a f_L)) is OpenSim's to
    ≤ 4.6e-13 relative where OpenSim's velocity is below 10⁴ m/s, ≤ 9.6e-13 where a = 0.05
    asks for f_V ≈ 18 and the sinh inverse returns up to 10²⁶ m/s (OpenSim does not clamp it either; sinh multiplies the
    rounding of its argument, ≈ 55 there); bound 2e-12. Tendon force ≤ 1.2e-14 F_max."""
    for r, params, curves in _mtu_rows(False):
        s = hill_mtu.elastic_tendon_state(r["l_mt"], r["fibre_length"], r["activation"],
                                          params, curves)
        np.testing.assert_allclose(s.fibre_velocity[0], r["fibre_velocity"], rtol=2e-12,
                                   atol=1e-13)
        np.testing.assert_allclose(s.force_velocity[0], r["force_velocity_multiplier"],
                                   rtol=1e-12)
        assert abs(s.tendon_force[0] - r["tendon_force"]) < 1e-13 * r["max_isometric_force"]
        assert abs(s.pennation_angle[0] - r["pennation_angle"]) < 1e-15


def test_hill_mtu_rigid_tendon_matches_opensim_with_its_fibre_damping():
    """OpenSim's muscle with ignore_tendon_compliance at set (l_MT, v_MT): hill_mtu's rigid
    tendon gives its fibre length and velocity exactly and its tendon force, the fibre
    damping β ṽ F_max included (MTUParameters.fibre_damping = the muscle's fiber_damping), to
    ≤ 1e-15 F_max; without β the difference is that term along the tendon."""
    rows = REF["rigid_tendon_states"]
    assert {r["property_set"] for r in rows} == {"default", "wide_stiff"}
    for r in rows:
        params = hill_mtu.MTUParameters(r["max_isometric_force"], r["optimal_fiber_length"],
                                        r["tendon_slack_length"], r["pennation_angle_at_optimal"],
                                        curve_set="degroote2016")
        p = _params(REF["property_sets"][r["property_set"]])
        s = hill_mtu.rigid_tendon_state(r["l_mt"], r["v_mt"], r["activation"],
                                        params.replace(fibre_damping=p.fiber_damping),
                                        degroote2016_curve_set(p))
        assert s.fibre_length[0] == r["fibre_length"]
        assert s.fibre_velocity[0] == r["fibre_velocity"]
        assert abs(s.tendon_force[0] - r["tendon_force"]) < 1e-15 * r["max_isometric_force"]
        undamped = hill_mtu.rigid_tendon_state(r["l_mt"], r["v_mt"], r["activation"], params,
                                               degroote2016_curve_set(p))
        damping = (p.fiber_damping * s.norm_fibre_velocity[0] * r["max_isometric_force"]
                   * np.cos(s.pennation_angle[0]))
        assert abs(undamped.tendon_force[0] + damping - r["tendon_force"]) \
            < 1e-15 * r["max_isometric_force"]
    assert any(r["v_mt"] != 0 for r in rows if r["property_set"] == "wide_stiff")
