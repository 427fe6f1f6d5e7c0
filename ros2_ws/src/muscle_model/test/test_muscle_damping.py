"""Damped muscle models and the maximum pennation angle against OpenSim 4.6 (issue 17 item 2:
a muscle's properties when the file sets them).

Reference values: ``test/data/opensim_muscle_damping_reference.json``, written by
``tools/opensim/muscle_damping_reference.py`` with OpenSim 4.6 (not needed here).

* Millard2012EquilibriumMuscle with ``fiber_damping`` β ≥ 0.001 uses its damped model, whose
  curves OpenSim changes (``extendFinalizeFromProperties``): f_L's ``minimum_value`` and the
  f-v slopes at ±v_max capped at 0. The curves in use and their values; fibre force
  F_max (a f_L f_V + f_PE + β ṽ) and tendon force at OpenSim's states, whose fibre velocity
  is its Newton solve of the damped equilibrium (tolerance 1e-10 F_max), so the project's
  force balance there is ≤ 1e-10 F_max and one backward-Euler step (the project's simulation
  law, :func:`muscle_model.hill_muscles.backward_euler_fibre_length`) from
  l_M − Δt v_OpenSim lands on OpenSim's l_M to its own stopping rule; static equilibria; the
  rigid tendon, whose damped fibre force OpenSim saturates at 0 rather than let it push.
* DeGrooteFregly2016Muscle with β > 0: its explicit tendon dynamics invert f_V without the
  damping term (so the project's elastic DeGroote groups carry β = 0), its fibre force has it.
* ``maximum_pennation_angle`` (Thelen2003Muscle, Millard2012EquilibriumMuscle): the fibre's
  lower bound h/sin α_max and equilibria that reach it.
* Thelen2003Muscle's FmaxMuscleStrain, KshapePassive, FmaxTendonStrain non-default.

Tolerances, each with the measured error (OpenSim 4.6, this machine) in the test's docstring.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from muscle_model import hill_mtu, pennation
from muscle_model import millard2012_curves as millard
from muscle_model.curve_sets import (DEGROOTE2016, MILLARD2012, THELEN2003,
                                     curve_set_with_properties)
from muscle_model.hill_muscles import (HILL_MTU, RESIDUAL_TOL, HillMuscles,
                                       backward_euler_fibre_length, backward_euler_residual,
                                       backward_euler_residual_and_slope, mtu_damping)
from neuromuscular_common.body import BodyError, load_body
from neuromuscular_common.parameters import resolve

REF = json.loads((Path(__file__).parent / "data"
                  / "opensim_muscle_damping_reference.json").read_text())
MILLARD = REF["millard2012"]
DAMPED = ("default_damped", "curves_damped")
DT = 1e-3
OPENSIM_DAMPED_TOL = 1e-10      # calcDampedNormFiberVelocity's Newton tolerance, / F_max
OPENSIM_EQUILIBRIUM_TOL = 1e-8  # Millard's and Thelen's equilibrateMuscles tolerance, / F_max


def _curves(set_name: str):
    s = MILLARD[set_name]
    return curve_set_with_properties("millard2012", s["curve_properties"],
                                     fiber_damping=s["fiber_damping_given"])


def _params(entry: dict, curves, **kw) -> hill_mtu.MTUParameters:
    return hill_mtu.MTUParameters(entry["max_isometric_force"], entry["optimal_fibre_length"],
                                  entry["tendon_slack_length"], entry["pennation_at_optimal"],
                                  curve_set=curves, **kw)


def _one(x) -> np.ndarray:
    return np.array([x], dtype=float)


@pytest.mark.parametrize("set_name", sorted(MILLARD))
def test_millard_damped_model_curve_properties_are_opensims(set_name):
    """The curve properties OpenSim's muscle uses after extendFinalizeFromProperties: for the
    damped model (and, in OpenSim, the rigid tendon) :func:`damped_model_properties`; below
    β = 0.001 the damping is 0 and the undamped model keeps f_L's floor (exactly)."""
    s = MILLARD[set_name]
    for e in s["muscles"].values():
        in_use = e["curves_in_use"]
        damped = millard.uses_fiber_damping(s["fiber_damping_given"])
        assert damped == e["use_fiber_damping"]
        assert (s["fiber_damping_given"] if damped else 0.0) == e["fiber_damping"]
        if damped or s["ignore_tendon_compliance"]:
            props = {**millard.PROPERTY_DEFAULTS,
                     **millard.damped_model_properties(s["curve_properties"])}
            for k, v in in_use.items():
                assert props[k] == v, k
        else:          # the undamped elastic model: f_L's floor 0.1 kept
            assert in_use["ActiveForceLengthCurve/minimum_value"] == 0.1


@pytest.mark.parametrize("set_name", DAMPED + ("below_threshold",))
def test_millard_damped_model_curves_match_opensim(set_name):
    """f_L and f_V of the curve set of a damped muscle's properties vs OpenSim's curves in use
    (``calcValue``): bound 1e-12; measured ≤ 6.3e-15 (the Bézier inversion's rounding). The
    damped model's f_L falls to 0 (not 0.1) at the ends of its active range. Below β = 0.001
    (OpenSim's undamped model) f_L is the default one (measured 1.1e-14); that model's
    forward f_V differs beyond ±v_max (OpenSim raises its end slopes to 0.125/0.075, the
    project's undamped MTU inverts f_V instead: not compared)."""
    cs = _curves(set_name)
    c = MILLARD[set_name]["muscles"]["bicep_long"]["curve_samples"]
    x, v = np.array(c["norm_fiber_length"]), np.array(c["norm_fiber_velocity"])
    assert np.max(np.abs(cs.active_force_length(x) - c["active_force_length"])) < 1e-12
    if set_name == "below_threshold":
        assert cs is MILLARD2012
        return
    assert np.max(np.abs(cs.force_velocity(v) - c["force_velocity"])) < 1e-12
    assert min(c["active_force_length"]) == 0.0
    assert np.max(np.abs(MILLARD2012.active_force_length(x) - c["active_force_length"])) > 0.05


def test_damped_curve_sets_are_shared():
    """The default damped muscle's set is one shared instance; properties the damped model
    would cap anyway (the TSM's minimum_value 0) give the undamped model's instance; β below
    the threshold is OpenSim's undamped model: the default set itself."""
    damped = curve_set_with_properties("millard2012", None, fiber_damping=0.1)
    assert damped is curve_set_with_properties("millard2012", {}, fiber_damping=0.3)
    assert damped is not MILLARD2012
    assert damped.active_force_length(0.3) == 0.0 and MILLARD2012.active_force_length(0.3) == 0.1
    tsm = {"ActiveForceLengthCurve/minimum_value": 0.0}
    assert curve_set_with_properties("millard2012", tsm, fiber_damping=0.1) is \
        curve_set_with_properties("millard2012", tsm)
    assert curve_set_with_properties("millard2012", None, fiber_damping=0.0009) is MILLARD2012
    assert curve_set_with_properties("degroote2016", None, fiber_damping=0.1) is DEGROOTE2016
    assert curve_set_with_properties("thelen2003", None, fiber_damping=0.1) is THELEN2003


def _damped_rows():
    for set_name in DAMPED:
        cs = _curves(set_name)
        for name, e in MILLARD[set_name]["muscles"].items():
            p = _params(e, cs, fibre_damping=e["fiber_damping"])
            for r in e["states"]:
                assert "error" not in r, r
                yield set_name, name, p, r


def test_millard_damped_fibre_and_tendon_forces_match_opensim():
    """At OpenSim's states (its l_M and damped fibre velocity): f_L, f_PE, f_V ≤ 1e-12
    (measured 2.7e-14), pennation angle ≤ 1e-15 rad (measured 0), fibre force
    F_max (a f_L f_V + f_PE + β ṽ) and tendon force ≤ 1e-12 F_max (measured 1.2e-14,
    4.3e-15), and so the force balance F_T − F_MT cos α ≤ OpenSim's Newton tolerance
    1e-10 F_max (+1e-13 rounding; measured 9.8e-11)."""
    n = 0
    for set_name, name, p, r in _damped_rows():
        l_m, v, a, l_mt = (_one(r[k]) for k in ("fibre_length", "fibre_velocity", "activation",
                                                 "l_mt"))
        f_max = p.max_isometric_force[0]
        l_n = l_m / p.optimal_fibre_length
        c = p.curves
        assert abs(c.active_force_length(l_n)[0] - r["active_force_length_multiplier"]) < 1e-12
        assert abs(c.passive_force_length(l_n)[0] - r["passive_force_multiplier"]) < 1e-12
        assert abs(c.force_velocity(v / p.max_velocity)[0]
                   - r["force_velocity_multiplier"]) < 1e-12
        assert abs(pennation.pennation_angle(l_m, p.height)[0] - r["pennation_angle"]) < 1e-15
        assert abs(hill_mtu.fibre_force(a, l_m, v, p)[0] - r["fibre_force"]) < 1e-12 * f_max
        assert abs(p.fibre_damping[0] * r["norm_fibre_velocity"] * f_max
                   - r["damping_force"]) < 1e-12 * f_max
        assert abs(hill_mtu.tendon_force(l_mt, l_m, p)[0] - r["tendon_force"]) < 1e-12 * f_max
        residual = backward_euler_residual(l_mt, l_m, l_m - DT * v, a, DT, p)[0]
        assert abs(residual) < OPENSIM_DAMPED_TOL + 1e-13, (set_name, name, r)
        n += 1
    assert n == 2 * 3 * 63


def test_backward_euler_step_reproduces_opensims_damped_fibre_velocity():
    """One backward-Euler step from l_prev = l_M − Δt v_OpenSim (Δt = 1 ms) at OpenSim's l_MT
    and a returns OpenSim's l_M: it stops at |R| ≤ RESIDUAL_TOL = 1e-9 F_max and OpenSim's
    l_M has |R| ≤ 1e-10 F_max, so |l − l_M| ≤ 1.2e-9/|dR/dl| (R, dR/dl per F_max; measured
    ≤ 0.98e-9/|dR/dl|) — the step's fibre velocity is OpenSim's to that over Δt."""
    worst = 0.0
    for set_name, name, p, r in _damped_rows():
        l_m, v, a, l_mt = (_one(r[k]) for k in ("fibre_length", "fibre_velocity", "activation",
                                                 "l_mt"))
        l_prev = l_m - DT * v
        l = backward_euler_fibre_length(l_mt, l_prev, a, DT, p)
        _, slope = backward_euler_residual_and_slope(l_mt, l_m, l_prev, a, DT, p)
        scaled = abs(l[0] - l_m[0]) * abs(slope[0])
        assert scaled < (RESIDUAL_TOL + OPENSIM_DAMPED_TOL) * 1.1, (set_name, name, r)
        worst = max(worst, scaled)
    assert worst > 0.0


def test_millard_damped_rigid_tendon_matches_opensim():
    """``ignore_tendon_compliance``, β = 0.1 (the damped model's curves), set (l_MT, v_MT)
    with fast shortening: fibre length and velocity ≤ 1e-15 relative (measured 1.5e-16, 0),
    fibre and tendon force ≤ 1e-12 F_max (measured 8.7e-15) — where a f_L f_V + f_PE + β ṽ < 0
    OpenSim saturates the fibre force at 0 and so does hill_mtu (Millard's tensile rigid
    fibre; 17 of the 60 states here); the kind's damping coefficient c = ∂F_T/∂v_MT is 0
    there."""
    cs = _curves("rigid_damped")
    saturated = 0
    for e in MILLARD["rigid_damped"]["muscles"].values():
        p = _params(e, cs, fibre_damping=e["fiber_damping"])
        f_max = p.max_isometric_force[0]
        for r in e["states"]:
            l_mt, v_mt, a = _one(r["l_mt"]), _one(r["v_mt"]), _one(r["activation"])
            s = hill_mtu.rigid_tendon_state(l_mt, v_mt, a, p)
            np.testing.assert_allclose(s.fibre_length, r["fibre_length"], rtol=1e-15)
            np.testing.assert_allclose(s.fibre_velocity, r["fibre_velocity"], rtol=1e-15,
                                       atol=0)
            assert abs(s.fibre_force[0] - r["fibre_force"]) < 1e-12 * f_max, r
            assert abs(s.tendon_force[0] - r["tendon_force"]) < 1e-12 * f_max, r
            if r["fibre_force"] == 0.0:
                saturated += 1
                assert s.tendon_force[0] == 0.0
                assert mtu_damping(l_mt, v_mt, s.fibre_length, s.fibre_velocity, a, DT, p,
                                   False)[0] == 0.0
    assert saturated == 17


def _static_slope(l_mt, l_m, a, p):
    """d/dl of the static residual (per F_max, 1/m), central difference (h = 1e-7 l_opt)."""
    h = 1e-7 * p.optimal_fibre_length
    return (hill_mtu.equilibrium_residual(l_mt, l_m + h, a, p)
            - hill_mtu.equilibrium_residual(l_mt, l_m - h, a, p)) / (2 * h)


@pytest.mark.parametrize("set_name", DAMPED)
def test_millard_damped_equilibria_match_opensim(set_name):
    """``equilibrateMuscles`` (v = 0, so β ṽ = 0, but on the damped model's curves) vs the
    static equilibrium with those curves and OpenSim's l_min (the f_L curve's left end):
    OpenSim stops at |F_M cos α − F_T| ≤ 1e-8 F_max, so tendon force ≤ 1e-8 F_max (measured
    8.5e-9) and fibre length ≤ 1.1e-8/|dR/dl| (measured ≤ 0.94e-8/|dR/dl|); OpenSim's
    fibre velocity there ≤ 1.1e-8/β (measured 0.88e-8/β). With the undamped
    curves (f_L ≥ 0.1) the default damped muscle's short-fibre equilibria differ by up to
    9.4e-3 l_opt: the damped model's curves matter."""
    cs = _curves(set_name)
    differs = 0.0
    for e in MILLARD[set_name]["muscles"].values():
        p = _params(e, cs, min_norm_fibre_length=cs.min_active_norm_fibre_length)
        for r in e["equilibria"]:
            assert "error" not in r, r
            l_mt, a = _one(r["l_mt"]), _one(r["activation"])
            s = hill_mtu.equilibrium_state(l_mt, a, p)
            f_max = p.max_isometric_force[0]
            assert abs(s.tendon_force[0] - r["tendon_force"]) < OPENSIM_EQUILIBRIUM_TOL * f_max
            bound = 1.1 * OPENSIM_EQUILIBRIUM_TOL / abs(_static_slope(l_mt, s.fibre_length, a,
                                                                      p)[0])
            assert abs(s.fibre_length[0] - r["fibre_length"]) < bound, r
            # OpenSim's damped fibre velocity there: its static residual over (β + a f_L f_V')
            assert abs(r["fibre_velocity"]) / p.max_velocity[0] \
                < 1.1 * OPENSIM_EQUILIBRIUM_TOL / e["fiber_damping"]
            if set_name == "default_damped":
                undamped = hill_mtu.equilibrium_state(l_mt, a, p.replace(curve_set=MILLARD2012))
                differs = max(differs, abs(undamped.fibre_length[0] - r["fibre_length"])
                              / p.optimal_fibre_length[0])
    if set_name == "default_damped":
        assert differs > 1e-3


# --- the muscle kind: which muscles are damped, with which curves --------------------------

BODY = load_body("arm26")


def _kind(own: dict) -> HillMuscles:
    muscles = tuple(dataclasses.replace(m, parameters={**m.parameters, **own.get(i, {})})
                    for i, m in enumerate(BODY.muscles))
    body = dataclasses.replace(BODY, muscles=muscles)
    return HillMuscles(body, resolve(HILL_MTU.parameters, dict(body.muscle_model.parameters)))


def _group_of(kind: HillMuscles, i: int):
    return next(g for g in kind._groups if i in g.index)


def test_hill_mtu_kind_uses_the_damped_model_where_opensim_does():
    """Per muscle: Millard β ≥ 0.001 → the damped model's curves with β; β < 0.001 → β = 0 and
    the default curves (OpenSim's undamped model); DeGroote β kept on a rigid tendon, 0 on an
    elastic one (explicit dynamics: f_V inverted without β); arm26's own Thelen muscles
    untouched."""
    mil = {"curve_set": "millard2012"}
    kind = _kind({0: {**mil, "fiber_damping": 0.1, "tendon": "elastic"},
                  1: {**mil, "fiber_damping": 0.0005},
                  2: {"curve_set": "degroote2016", "fiber_damping": 0.1, "tendon": "elastic"},
                  3: {"curve_set": "degroote2016", "fiber_damping": 0.1}})
    np.testing.assert_array_equal(kind.params.fibre_damping, [0.1, 0.0, 0.1, 0.1, 0.0, 0.0])
    g0 = _group_of(kind, 0)
    assert g0.elastic and g0.params.curves is curve_set_with_properties("millard2012", None, 0.1)
    assert g0.params.fibre_damping[0] == 0.1
    assert _group_of(kind, 1).params.curves is MILLARD2012
    g2, g3 = _group_of(kind, 2), _group_of(kind, 3)
    assert g2.elastic and not g3.elastic
    assert g2.params.fibre_damping[list(g2.index).index(2)] == 0.0
    assert g3.params.fibre_damping[list(g3.index).index(3)] == 0.1
    assert _group_of(kind, 5).params.curves is THELEN2003


DGF = REF["degroote2016"]


def test_degroote_damped_explicit_dynamics_match_opensim():
    """DeGrooteFregly2016Muscle, β = 0.1, explicit tendon dynamics, normalized tendon force
    set: its fibre velocity is the undamped explicit one, hill_mtu.elastic_tendon_state with
    β = 0, to ≤ 1e-12 relative (measured 4.1e-14; velocities up to 5.9e4 m/s where the tendon
    force asks for f_V ≫ 1.8), tendon force ≤ 1e-13 F_max (measured 2.4e-15); its fibre force
    includes β ṽ: hill_mtu.fibre_force with β ≤ 1e-12 relative (measured 2.0e-15); and the
    elastic group's backward-Euler step (β = 0) reproduces OpenSim's l_M to its stopping rule
    (|l − l_M| |dR/dl| ≤ 1.1e-9, measured 0.59e-9). These two
    where |ṽ| ≤ 1.5: beyond, f_V(ṽ) = d1 ln(t + √(t² + 1)) + d4 cancels (t ≈ −5e5 at
    ṽ = 5.9e4) and OpenSim's fibre force uses the demanded f_V, not f_V(ṽ)."""
    p = hill_mtu.MTUParameters(DGF["max_isometric_force"], DGF["optimal_fibre_length"],
                               DGF["tendon_slack_length"], DGF["pennation_at_optimal"],
                               curve_set="degroote2016")
    damped = p.replace(fibre_damping=DGF["fiber_damping"])
    f_max, stepped = p.max_isometric_force[0], 0
    for r in DGF["states"]:
        l_m, v, a, l_mt = (_one(r[k]) for k in ("fibre_length", "fibre_velocity", "activation",
                                                 "l_mt"))
        s = hill_mtu.elastic_tendon_state(l_mt, l_m, a, p)
        np.testing.assert_allclose(s.fibre_velocity, v, rtol=1e-12, atol=0)
        assert abs(s.tendon_force[0] - r["tendon_force"]) < 1e-13 * f_max
        if abs(v[0]) <= 1.5 * p.max_velocity[0]:
            np.testing.assert_allclose(hill_mtu.fibre_force(a, l_m, v, damped),
                                       r["fibre_force"], rtol=1e-12, atol=1e-15 * f_max)
            l_prev = l_m - DT * v
            l = backward_euler_fibre_length(l_mt, l_prev, a, DT, p)
            _, slope = backward_euler_residual_and_slope(l_mt, l_m, l_prev, a, DT, p)
            assert abs(l[0] - l_m[0]) * abs(slope[0]) < 1.1 * RESIDUAL_TOL
            stepped += 1
    assert stepped >= 9


# --- maximum_pennation_angle -----------------------------------------------------------------

MP = REF["maximum_pennation"]


@pytest.mark.parametrize("cls", ("thelen2003", "millard2012"))
def test_maximum_pennation_angle_sets_the_fibre_bound_as_opensim(cls):
    """α_max = 0.7 rad, α0 = 0.5: l_min = h/sin α_max = OpenSim's getMinimumFiberLength
    (≤ 1e-15 relative, measured 0; 0.744 l_opt, above 0.5 l_opt and Millard's 0.4441 l_opt);
    equilibria at that bound exactly (α = α_max), the others: tendon force ≤ 1e-8 F_max
    (measured 5.7e-9), fibre length ≤ 1.1e-8/|dR/dl| (measured ≤ 0.58e-8/|dR/dl|). The default
    cap acos(0.1) would give other equilibria (the bound 0.48 l_opt)."""
    p = hill_mtu.MTUParameters(MP["max_isometric_force"], MP["optimal_fibre_length"],
                               MP["tendon_slack_length"], MP["pennation_at_optimal"],
                               curve_set=cls, maximum_pennation_angle=MP["maximum_pennation_angle"])
    ref = MP[cls]
    np.testing.assert_allclose(p.minimum_fibre_length, ref["minimum_fibre_length"], rtol=1e-15)
    default = p.replace(maximum_pennation_angle=pennation.MAX_PENNATION)
    at_bound = 0
    for r in ref["equilibria"]:
        l_mt, a = _one(r["l_mt"]), _one(r["activation"])
        s = hill_mtu.equilibrium_state(l_mt, a, p)
        f_max = p.max_isometric_force[0]
        if r["fibre_length"] == ref["minimum_fibre_length"]:
            assert s.fibre_length[0] == r["fibre_length"]
            assert r["pennation_angle"] == MP["maximum_pennation_angle"]
            assert abs(s.pennation_angle[0] - r["pennation_angle"]) < 1e-15
            assert abs(hill_mtu.equilibrium_state(l_mt, a, default).fibre_length[0]
                       - r["fibre_length"]) > 1e-3 * p.optimal_fibre_length[0]
            at_bound += 1
            continue
        assert abs(s.tendon_force[0] - r["tendon_force"]) < OPENSIM_EQUILIBRIUM_TOL * f_max
        bound = 1.1 * OPENSIM_EQUILIBRIUM_TOL / abs(_static_slope(l_mt, s.fibre_length, a, p)[0])
        assert abs(s.fibre_length[0] - r["fibre_length"]) < bound, r
    assert at_bound == 4


def test_maximum_pennation_angle_per_muscle_and_its_checks():
    """The kind reads ``maximum_pennation_angle`` per muscle; without it nothing changes (the
    default cap, a float: the same arithmetic); out of (0, π/2) or not above α0: a BodyError
    naming the body."""
    kind = _kind({0: {"maximum_pennation_angle": 0.7}})
    np.testing.assert_array_equal(kind.params.maximum_pennation_angle,
                                  [0.7] + [pennation.MAX_PENNATION] * 5)
    assert _kind({}).params.pennation_cap is pennation.MAX_PENNATION
    name = BODY.muscle_names[0]
    for bad in (1.6, 0.0, -0.1):
        with pytest.raises(BodyError, match=f"arm26.*{name}.*maximum_pennation_angle"):
            _kind({0: {"maximum_pennation_angle": bad}})
    with pytest.raises(BodyError, match="pennation_at_optimal"):
        _kind({0: {"pennation_at_optimal": 0.3, "maximum_pennation_angle": 0.3}})
    with pytest.raises(ValueError, match="maximum pennation"):
        hill_mtu.MTUParameters(1.0, 0.1, 0.1, 0.2, maximum_pennation_angle=0.1)


# --- Thelen2003Muscle's FmaxMuscleStrain, KshapePassive, FmaxTendonStrain -------------------

def test_thelen_passive_and_tendon_properties_match_opensim():
    """Non-default FmaxMuscleStrain 0.45, KshapePassive 3, FmaxTendonStrain 0.05 (the file's
    curve properties, curve_set_with_properties): f_PE at set fibre lengths and f_T at set
    tendon strains vs Thelen2003Muscle's: bound 1e-12 (closed forms; measured ≤ 9.8e-15 and
    ≤ 8.0e-15), and they differ from the default curves by > 0.05."""
    t = REF["thelen2003"]
    cs = curve_set_with_properties("thelen2003", t["properties"])
    x, lt = np.array(t["norm_fiber_length"]), np.array(t["norm_tendon_length"])
    assert np.max(np.abs(cs.passive_force_length(x) - t["passive_force_length"])) < 1e-12
    assert np.max(np.abs(cs.tendon_force_length(lt) - t["tendon_force_length"])) < 1e-12
    assert np.max(np.abs(THELEN2003.passive_force_length(x) - t["passive_force_length"])) > 0.05
    assert np.max(np.abs(THELEN2003.tendon_force_length(lt) - t["tendon_force_length"])) > 0.05
