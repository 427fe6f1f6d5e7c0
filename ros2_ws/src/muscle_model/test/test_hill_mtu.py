"""Hill-type MTUs (P 2.5-2.11) against OpenSim 4.6's Thelen2003Muscle and Millard2012EquilibriumMuscle."""
import json
from pathlib import Path

import numpy as np
import pytest

from muscle_model import pennation
from muscle_model.hill_mtu import (MTUParameters, elastic_tendon_state, equilibrium_fibre_length,
                                   equilibrium_residual, equilibrium_state, fibre_force,
                                   fibre_velocity, max_isometric_force, rigid_tendon_fibre_length,
                                   rigid_tendon_state, tendon_force, tendon_is_rigid,
                                   tendon_length)

REF = json.loads((Path(__file__).parent / "data" / "opensim_mtu_reference.json").read_text())
NAMES = list(REF["muscles"])


def params_of(names, curve_set, **kw):
    m = [REF["muscles"][n] for n in names]
    return MTUParameters([x["max_isometric_force"] for x in m], [x["optimal_fibre_length"] for x in m],
                         [x["tendon_slack_length"] for x in m], [x["pennation_at_optimal"] for x in m],
                         curve_set=curve_set, names=tuple(names), **kw)


@pytest.mark.parametrize("model", ["thelen2003", "millard2012"])
def test_static_equilibrium_matches_opensim(model):
    rows = REF["equilibria"][model]
    assert len(rows) == 36 and not any("error" in r for r in rows)
    p = params_of([r["muscle"] for r in rows], model)          # all 36 points as one set
    s = equilibrium_state(np.array([r["l_mt"] for r in rows]),
                          np.array([r["activation"] for r in rows]), p)
    # OpenSim stops at 1e-8 F_max (Thelen) / its Newton tolerance (Millard); we bisect to
    # 1e-12 l_opt: the 0.5 % bound of the brief is far above both (measured ≤ 4e-5)
    assert s.tendon_force == pytest.approx([r["tendon_force"] for r in rows], rel=5e-3)
    assert s.fibre_length == pytest.approx([r["fibre_length"] for r in rows], rel=1e-3)
    assert s.pennation_angle == pytest.approx([r["pennation_angle"] for r in rows], abs=1e-3)


def test_equilibrium_is_vectorized_over_muscles():
    p = params_of(NAMES, "millard2012")
    l_mt = np.array([r["l_mt"] for r in REF["equilibria"]["millard2012"]
                     if r["activation"] == 0.5][1::3])           # stretch 1.0 of each muscle
    together = equilibrium_fibre_length(l_mt, 0.5, p)
    alone = [equilibrium_fibre_length(l_mt[i], 0.5, params_of([n], "millard2012"))[0]
             for i, n in enumerate(NAMES)]
    assert together.shape == (4,)
    assert together == pytest.approx(alone, rel=1e-12)
    assert np.max(np.abs(equilibrium_residual(l_mt, together, 0.5, p))) < 1e-6


@pytest.mark.parametrize("model", ["thelen2003", "millard2012"])
def test_elastic_fibre_velocity_vanishes_at_the_static_equilibrium(model):
    p = params_of(NAMES, model)
    l_mt = (p.optimal_fibre_length * np.cos(p.pennation_at_optimal) + p.tendon_slack_length) * 1.05
    l_m = equilibrium_fibre_length(l_mt, 0.7, p)
    s = elastic_tendon_state(l_mt, l_m, 0.7, p)
    # residual ≤ tendon stiffness · 1e-12 l_opt → |ṽ| ≲ 1e-8 through dṽ/df ≈ 0.2-10
    assert np.max(np.abs(s.norm_fibre_velocity)) < 1e-6
    assert s.fibre_force * np.cos(s.pennation_angle) == pytest.approx(s.tendon_force, rel=1e-6)


@pytest.mark.parametrize("model", ["thelen2003", "millard2012"])
def test_fibre_velocity_is_the_inverse_force_velocity_of_the_force_balance(model):
    p = params_of(["bicep_long", "tricep_long"], model)
    l_mt = np.array([0.13, 0.105])
    l_m = np.array([0.046, 0.035])
    a = np.array([0.4, 0.8])
    s = elastic_tendon_state(l_mt, l_m, a, p)
    # P 2.8 holds at the velocity P 2.9 returns (f_L above its 0.1 floor here)
    assert np.all(s.active_force_length > 0.1)
    assert s.fibre_force * np.cos(s.pennation_angle) == pytest.approx(s.tendon_force, rel=1e-9)
    assert tendon_length(l_mt, l_m, p) == pytest.approx(s.tendon_length)
    assert s.fibre_velocity == pytest.approx(fibre_velocity(l_mt, l_m, a, p))


@pytest.mark.parametrize("model", ["thelen2003", "millard2012"])
def test_fibre_velocity_matches_opensim_away_from_equilibrium(model):
    # Thelen2003Muscle (defaults) and Millard2012EquilibriumMuscle with fiber_damping = 0:
    # the same closed forms / Bézier curves, no iteration beyond X(u) = x → ~1e-12 relative
    rows = REF["fibre_velocities"][model]
    assert len(rows) == 24
    for r in rows:
        p = params_of([r["muscle"]], model)
        s = elastic_tendon_state(r["l_mt"], r["fibre_length"], r["activation"], p)
        assert s.fibre_velocity[0] == pytest.approx(r["fibre_velocity"], rel=1e-9, abs=1e-12), r
        assert s.force_velocity[0] == pytest.approx(r["force_velocity_multiplier"], rel=1e-9,
                                                    abs=1e-12), r
        assert s.tendon_force[0] == pytest.approx(r["tendon_force"], rel=1e-12, abs=1e-12), r


def test_fibre_at_minimum_length_does_not_shorten_further():
    p = params_of(["brachialis"], "millard2012")
    l_min = p.minimum_fibre_length
    assert l_min == pytest.approx(0.5 * p.optimal_fibre_length)            # l_min of P 2.10
    slack = p.tendon_slack_length + 0.9 * l_min                            # tendon slack: fibre
    s = elastic_tendon_state(slack, 0.9 * l_min, 0.5, p)                   # would shorten
    assert s.fibre_length == pytest.approx(l_min)                          # state undershoot
    assert s.fibre_velocity[0] == 0.0 and s.force_velocity[0] == 1.0       # P 2.10
    unclamped = elastic_tendon_state(slack, 0.9 * l_min, 0.5,
                                     p.replace(min_norm_fibre_length=0.3))
    assert unclamped.fibre_velocity[0] < 0.0
    taut = elastic_tendon_state(p.tendon_slack_length * 1.03 + l_min, l_min, 1.0, p)
    assert taut.fibre_velocity[0] > 0.0        # the tendon pulls it longer: not clamped


def test_integrating_the_elastic_mtu_reaches_the_static_equilibrium():
    p = params_of(["bicep_long", "tricep_long"], "thelen2003")
    l_mt = np.array([0.125, 0.10])
    a = np.array([0.6, 0.3])
    l_m = p.optimal_fibre_length.copy()
    dt = 2e-4
    for _ in range(1000):                               # 0.2 s, explicit Euler on l_M (P 2.9)
        l_m = l_m + dt * fibre_velocity(l_mt, l_m, a, p)
    assert l_m == pytest.approx(equilibrium_fibre_length(l_mt, a, p), rel=1e-6)


def test_rigid_tendon_agrees_with_elastic_for_a_stiff_short_tendon():
    for model in ("thelen2003", "millard2012"):
        p = params_of(["deltoid_anterior"], model)                          # l_s/l_opt = 0.02
        assert tendon_is_rigid(p)[0]
        for r in REF["equilibria"][model]:
            if r["muscle"] != "deltoid_anterior":
                continue
            rigid = rigid_tendon_state(r["l_mt"], 0.0, r["activation"], p)
            assert rigid.tendon_force[0] == pytest.approx(r["tendon_force"], rel=0.02), r
            elastic = equilibrium_state(r["l_mt"], r["activation"], p)
            assert rigid.tendon_force[0] == pytest.approx(elastic.tendon_force[0], rel=0.02)


def test_rigid_tendon_matches_opensims_ignore_tendon_compliance():
    rows = REF["equilibria"]["millard2012_rigid_tendon"]
    assert len(rows) == 18
    for r in rows:
        p = params_of([r["muscle"]], "millard2012")
        s = rigid_tendon_state(r["l_mt"], 0.0, r["activation"], p)
        # closed form on both sides (no iteration): double-precision agreement
        assert s.fibre_length[0] == pytest.approx(r["fibre_length"], rel=1e-12), r
        assert s.tendon_force[0] == pytest.approx(r["tendon_force"], rel=1e-12), r


def test_rigid_tendon_kinematics_and_slack():
    p = params_of(["tricep_long"], "millard2012")
    h = p.height[0]
    l_mt = np.array([0.1])
    l_m = rigid_tendon_fibre_length(l_mt, p)
    assert l_m[0] == pytest.approx(np.hypot(0.1 - p.tendon_slack_length[0], h))
    s = rigid_tendon_state(l_mt, 0.05, 0.5, p)
    assert s.tendon_length == pytest.approx(p.tendon_slack_length)
    assert s.fibre_velocity[0] == pytest.approx(0.05 * np.cos(s.pennation_angle[0]))
    assert s.tendon_force == pytest.approx(s.fibre_force * np.cos(s.pennation_angle))
    slack = rigid_tendon_state(p.tendon_slack_length + 0.1 * p.optimal_fibre_length, 0.0, 1.0, p)
    assert slack.tendon_force[0] == 0.0


def test_rigid_rule_uses_tendon_strain_over_fibre_length():
    p = params_of(NAMES, "millard2012")            # l_s/l_opt: 1.72, 1.69, 0.48, 0.02
    assert list(tendon_is_rigid(p)) == [False, False, False, True]
    assert list(tendon_is_rigid(p, max_fibre_shift=0.049)) == [False, False, True, True]


def test_pennation_keeps_the_thickness_constant():
    p = params_of(["tricep_long"], "thelen2003")
    for l_m in (0.03, 0.039, 0.05):
        alpha = pennation.pennation_angle(l_m, p.height)
        assert l_m * np.sin(alpha) == pytest.approx(p.height)
    assert pennation.pennation_angle(p.optimal_fibre_length, p.height) == pytest.approx(
        p.pennation_at_optimal)
    assert REF["equilibria"]["thelen2003"][9]["minimum_fibre_length"] == pytest.approx(
        pennation.minimum_fibre_length(p.height)[0])                      # OpenSim's h/sin α_max


def test_max_isometric_force_from_pcsa_and_parameter_checks():
    assert max_isometric_force(430.0) == pytest.approx(129.0)             # σ = 0.3 N/mm²
    with pytest.raises(KeyError):
        MTUParameters(1.0, 0.1, 0.1, 0.0, curve_set="nope")
    with pytest.raises(ValueError):
        MTUParameters([1.0, 2.0], 0.1, 0.1, 0.0, names=("one",))
    with pytest.raises(ValueError):
        MTUParameters(1.0, 0.1, 0.1, 1.6)


@pytest.mark.parametrize("model", ["thelen2003", "millard2012"])
def test_p_2_5_and_2_6_force_elements(model):
    p = params_of(NAMES, model)
    a = np.array([0.2, 0.5, 0.8, 1.0])
    # at l_opt, ṽ = 0: f_L = 1, f_V = 1, f_PE = 0 → F_MT = a F_max (P 2.5)
    assert fibre_force(a, p.optimal_fibre_length, 0.0, p) == pytest.approx(
        a * p.max_isometric_force, rel=1e-12)
    # tendon at slack: no force; at the curve's strain for F_max: F_max (P 2.6)
    l_m = p.optimal_fibre_length
    along = l_m * np.cos(p.pennation_at_optimal)
    assert tendon_force(along + p.tendon_slack_length, l_m, p) == pytest.approx(np.zeros(4))
    e_iso = p.curves.tendon_strain_at_one_norm_force
    f = tendon_force(along + (1 + e_iso) * p.tendon_slack_length, l_m, p)
    # Millard: f_T(1 + ε_iso) = 1 by construction; Thelen: 0.33 + k_lin(ε0 − ε_toe) = 1
    assert f == pytest.approx(p.max_isometric_force, rel=1e-9)
