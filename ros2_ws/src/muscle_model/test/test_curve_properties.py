"""Muscle curves of a muscle's own .osim properties against OpenSim 4.6 (P ch. 2, P 2.5-2.9).

Reference: ``test/data/opensim_curve_properties_reference.json``, written by
``tools/opensim/curve_properties_reference.py`` with OpenSim 4.6 (not needed here).

Tolerances. Millard (Bézier) curves: 1e-9 absolute on normalized values and slopes — both
sides evaluate the same quintic Bézier segments built from the same corners in double
precision and invert x(u) to ~100 eps (SmoothSegmentedFunction's UTOL), so values agree to
~1e-13; 1e-9 leaves room for the steeper slopes (up to 40 here) without hiding a wrong corner
(a changed property moves values by > 1e-3). Thelen closed forms: values and exact tendon
slope 1e-9; f_L and f_PE slopes are OpenSim central differences (h = 1e-6: truncation ~1e-12,
round-off ~1e-10), 1e-7; Thelen's (fv, ṽ) pairs come from OpenSim's own Newton/bisection to
~1e-12, 1e-9. TSM equilibria: OpenSim's ``computeInitialFiberEquilibrium`` stops at a force
error of 1e-9·F_max (its default tolerance), the bisection here at 1e-12 l_opt; a force error
δ moves the fibre by δ/(stiffness) ≲ 1e-8 l_opt, so fibre lengths to 1e-7 l_opt and tendon
forces to 1e-6 F_max (measured: Bézier values 6e-14, slopes 2e-11; Thelen values 7e-15, f_PE
slope 3e-9; equilibria 6e-10 l_opt, 7e-9 F_max).
"""
import json
from pathlib import Path

import numpy as np
import pytest

from muscle_model import millard2012_curves as millard
from muscle_model import thelen2003_curves as thelen
from muscle_model.curve_sets import (MILLARD2012, THELEN2003, curve_set_with_properties,
                                     thelen2003_curve_set)
from muscle_model.hill_mtu import MTUParameters, equilibrium_state

REF = json.loads((Path(__file__).parent / "data"
                  / "opensim_curve_properties_reference.json").read_text())
BEZIER_TOL = 1e-9


@pytest.mark.parametrize("name", sorted(REF["millard"]))
@pytest.mark.parametrize("curve,key", [
    ("active_force_length", "active_force_length"),
    ("fiber_force_length", "fiber_force_length"),
    ("tendon_force_length", "tendon_force_length"),
    ("force_velocity", "force_velocity"),
    ("muscle_force_velocity_inverse", "muscle_force_velocity_inverse")])
def test_millard_curves_of_non_default_properties_match_opensim(name, curve, key):
    ref = REF["millard"][name]
    c = millard.curves(ref["properties"])[curve]
    x = np.array(ref[key]["x"])
    assert np.max(np.abs(c.value(x) - ref[key]["value"])) < BEZIER_TOL
    assert np.max(np.abs(c.derivative(x) - ref[key]["derivative"])) < BEZIER_TOL


@pytest.mark.parametrize("name", sorted(REF["millard"]))
def test_the_millard_curve_set_of_the_properties_differs_from_the_default_one(name):
    """The curve set a muscle of these properties gets is these curves (and not the default)."""
    ref = REF["millard"][name]
    cs = curve_set_with_properties("millard2012", ref["properties"])
    assert cs is not MILLARD2012
    assert cs is curve_set_with_properties("millard2012", dict(ref["properties"]))   # shared
    x = np.array(ref["active_force_length"]["x"])
    assert np.max(np.abs(cs.active_force_length(x) - ref["active_force_length"]["value"])) \
        < BEZIER_TOL
    v = np.array(ref["force_velocity"]["x"])
    assert np.max(np.abs(cs.force_velocity(v, None) - ref["force_velocity"]["value"])) \
        < BEZIER_TOL
    lt = np.array(ref["tendon_force_length"]["x"])
    f_l, _, _, _, f_v, _, f_t, df_t = cs.mtu_curves_with_derivatives(
        np.ones_like(lt), np.zeros_like(lt), None, lt)
    assert np.max(np.abs(f_t - ref["tendon_force_length"]["value"])) < BEZIER_TOL
    assert np.max(np.abs(df_t - ref["tendon_force_length"]["derivative"])) < BEZIER_TOL
    differs = [abs(MILLARD2012.active_force_length(x) - cs.active_force_length(x)).max(),
               abs(MILLARD2012.tendon_force_length(lt) - cs.tendon_force_length(lt)).max()]
    assert max(differs) > 1e-3


def test_millard_fitted_optional_properties_are_opensims():
    for name, ref in REF["millard"].items():
        p = {**millard.PROPERTY_DEFAULTS, **ref["properties"]}
        e0 = p["FiberForceLengthCurve/strain_at_zero_force"]
        e1 = p["FiberForceLengthCurve/strain_at_one_norm_force"]
        et = p["TendonForceLengthCurve/strain_at_one_norm_force"]
        fitted = {"FiberForceLengthCurve/stiffness_at_one_norm_force": 2.0 / (e1 - e0),
                  "FiberForceLengthCurve/stiffness_at_low_force": 0.2,
                  "FiberForceLengthCurve/curviness": 0.75,
                  "TendonForceLengthCurve/stiffness_at_one_norm_force": 1.375 / et,
                  "TendonForceLengthCurve/norm_force_at_toe_end": 2.0 / 3.0,
                  "TendonForceLengthCurve/curviness": 0.5}
        for k, v in ref["in_use"].items():
            expected = fitted[k] if p[k] is None else p[k]
            assert v == pytest.approx(expected, rel=1e-12), (name, k)


def test_unknown_millard_property_is_refused():
    with pytest.raises(ValueError, match="unknown Millard curve properties"):
        millard.curves({"ForceVelocityCurve/isometric_slop": 5.0})


THELEN = REF["thelen"]
THELEN_P = thelen.ThelenCurveParameters(**THELEN["properties"])


def test_thelen_curves_of_non_default_properties_match_opensim():
    cs = curve_set_with_properties("thelen2003", THELEN["properties"])
    assert cs is thelen2003_curve_set(THELEN_P) or cs.name == thelen2003_curve_set(THELEN_P).name
    fl = THELEN["force_length"]
    x = np.array(fl["x"])
    assert np.max(np.abs(cs.active_force_length(x) - fl["active"])) < 1e-9
    assert np.max(np.abs(cs.passive_force_length(x) - fl["passive"])) < 1e-9
    assert np.max(np.abs(cs.active_force_length_derivative(x) - fl["active_derivative"])) < 1e-7
    assert np.max(np.abs(cs.passive_force_length_derivative(x) - fl["passive_derivative"])) < 1e-7
    t = THELEN["tendon_force_length"]
    lt = np.array(t["x"])
    assert np.max(np.abs(cs.tendon_force_length(lt) - t["value"])) < 1e-9
    assert np.max(np.abs(cs.tendon_force_length_derivative(lt) - t["derivative"])) < 1e-9
    fv = THELEN["force_velocity"]
    a, f, v = (np.array(fv[k]) for k in ("activation", "fv", "velocity"))
    assert np.max(np.abs(cs.force_velocity_inverse(f, a) - v)) < 1e-9
    assert np.max(np.abs(cs.force_velocity(v, a) - f)) < 1e-9
    # and they are not the default curves
    assert np.max(np.abs(THELEN2003.force_velocity_inverse(f, a) - v)) > 1e-2
    assert np.max(np.abs(THELEN2003.tendon_force_length(lt) - t["value"])) > 1e-2


@pytest.mark.parametrize("muscle", sorted(REF["tsm_equilibria"]))
def test_tsm_muscle_equilibria_match_opensims_initial_fibre_equilibrium(muscle):
    """A TSM muscle (its .osim F_max, l_opt, l_s, α0 and curve properties) at rest: the static
    equilibrium (P 2.8, ṽ = 0) vs OpenSim's computeInitialFiberEquilibrium."""
    from arm_dynamics.osim import load_osim
    model = load_osim(Path(__file__).resolve().parents[4] / "models" / "tsm-shoulder"
                      / "TSM_subject_noWeight.osim", urdf_skeleton=False)
    m = next(mu for mu in model.muscles if mu.name == muscle)
    ref = REF["tsm_equilibria"][muscle]
    assert (m.max_isometric_force, m.optimal_fiber_length, m.tendon_slack_length,
            m.pennation_angle_at_optimal) == (ref["max_isometric_force"],
                                             ref["optimal_fibre_length"],
                                             ref["tendon_slack_length"],
                                             ref["pennation_at_optimal"])
    props = m.properties
    assert not props.ignore_tendon_compliance
    curves = curve_set_with_properties(props.curve_set, props.curve_properties())
    # OpenSim's minimum fibre length: max(l_min of f_L · l_opt, pennation cap)
    params = MTUParameters(m.max_isometric_force, m.optimal_fiber_length, m.tendon_slack_length,
                           m.pennation_angle_at_optimal, props.max_contraction_velocity,
                           curve_set=curves,
                           min_norm_fibre_length=curves.min_active_norm_fibre_length)
    assert params.minimum_fibre_length[0] == pytest.approx(ref["minimum_fibre_length"],
                                                           rel=1e-12)
    rows = ref["equilibria"]
    l_opt, f_max = m.optimal_fiber_length, m.max_isometric_force
    for r in rows:
        s = equilibrium_state(np.array([r["l_mt"]]), np.array([r["activation"]]), params)
        assert abs(s.fibre_length[0] - r["fibre_length"]) < 1e-7 * l_opt, r
        assert abs(s.tendon_force[0] - r["tendon_force"]) < 1e-6 * f_max, r
        assert abs(s.pennation_angle[0] - r["pennation_angle"]) < 1e-6, r
