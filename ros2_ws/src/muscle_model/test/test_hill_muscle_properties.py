"""The muscle kind ``hill_mtu`` with per-muscle properties (a muscle's own .osim properties):
curve properties (muscles of identical ones share one CurveSet), tendon, activation constants,
minimum activation and v_max per muscle, each muscle computed as if alone with its own
parameters (to rounding: the same elementwise arithmetic, so 1e-12 relative)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from muscle_model import hill_mtu
from muscle_model.activation import activation_derivative, clamp_activation
from muscle_model.curve_sets import THELEN2003, curve_set_with_properties
from muscle_model.hill_muscles import HILL_MTU, HillMuscles
from neuromuscular_common.body import BodyError, load_body
from neuromuscular_common.parameters import resolve

#: arm26 with the curve set's defaults on the OpenSim-sampled surrogate (test/data)
BODY = load_body(str(Path(__file__).parent / "data" / "arm26-defaults.yaml"))
NM, NJ = len(BODY.muscle_names), len(BODY.joint_names)
ZERO = np.zeros(NM)
ARM26_THELEN = {"FmaxTendonStrain": 0.033, "KshapeActive": 0.5, "KshapePassive": 4.0,
                "Af": 0.3, "Flen": 1.8}
OWN = {0: {"curve_properties": ARM26_THELEN},
       1: {"curve_properties": dict(ARM26_THELEN), "max_contraction_velocity": 8.0},
       2: {"tendon": "elastic", "curve_properties": {"Af": 0.2}},
       3: {"activation_time_constant": 0.015, "deactivation_time_constant": 0.05,
           "min_activation": 0.02}}


def body_with(own: dict):
    muscles = tuple(dataclasses.replace(m, parameters={**m.parameters, **own.get(i, {})})
                    for i, m in enumerate(BODY.muscles))
    return dataclasses.replace(BODY, muscles=muscles)


def muscles(body) -> HillMuscles:
    return HillMuscles(body, resolve(HILL_MTU.parameters, dict(body.muscle_model.parameters)))


def pose(k, dt=1e-3):
    t, w = k * dt, 2 * np.pi * np.arange(1, NJ + 1)
    return 0.3 + 0.2 * np.sin(w * t), 0.2 * w * np.cos(w * t)


def drive(k, dt=1e-3):
    return 0.5 + 0.5 * np.sin(2 * np.pi * 3 * k * dt + np.arange(NM))


def test_muscles_of_identical_curve_properties_share_one_curve_set():
    m = muscles(body_with(OWN))
    by_muscle = {int(i): g.params.curves for g in m._groups for i in g.index}
    assert by_muscle[0] is by_muscle[1] is curve_set_with_properties("thelen2003", ARM26_THELEN)
    assert by_muscle[2] is not by_muscle[0] and by_muscle[2] is not THELEN2003
    assert all(by_muscle[i] is THELEN2003 for i in (3, 4, 5))
    assert list(m.elastic) == [False, False, True, False, False, False]
    np.testing.assert_array_equal(m.params.max_contraction_velocity, [10, 8, 10, 10, 10, 10])


def test_each_muscle_is_its_own_mtu_with_its_own_properties():
    m, default = muscles(body_with(OWN)), muscles(BODY)
    tau_act = np.array([0.01, 0.01, 0.01, 0.015, 0.01, 0.01])
    tau_deact = np.array([0.04, 0.04, 0.04, 0.05, 0.04, 0.04])
    a_min = np.array([0.01, 0.01, 0.01, 0.02, 0.01, 0.01])
    np.testing.assert_array_equal(m.activation, np.maximum(0.01, a_min))   # a(0) clamped
    a = m.activation.copy()
    p = m.params
    for k in range(40):
        kin = m.kinematics(*pose(k))
        out = m.forces(drive(k), ZERO, ZERO)
        default.kinematics(*pose(k))
        out_default = default.forces(drive(k), ZERO, ZERO)
        l_mt, v_mt = kin[:, 0], kin[:, 1]
        np.testing.assert_allclose(out.activation, a, rtol=1e-12, atol=0)
        for i in (0, 1, 3, 4, 5):                        # rigid tendons, own parameters
            c = curve_set_with_properties("thelen2003", OWN.get(i, {}).get("curve_properties"))
            one = hill_mtu.MTUParameters(p.max_isometric_force[i], p.optimal_fibre_length[i],
                                         p.tendon_slack_length[i], p.pennation_at_optimal[i],
                                         p.max_contraction_velocity[i], curve_set=c)
            s = hill_mtu.rigid_tendon_state(l_mt[i:i + 1], v_mt[i:i + 1], a[i:i + 1], one)
            np.testing.assert_allclose(out.force[i], s.tendon_force[0], rtol=1e-12, atol=1e-12)
        if k == 0:                                       # the elastic one starts at rest
            c2 = curve_set_with_properties("thelen2003", {"Af": 0.2})
            one = hill_mtu.MTUParameters(p.max_isometric_force[2], p.optimal_fibre_length[2],
                                         p.tendon_slack_length[2], p.pennation_at_optimal[2],
                                         curve_set=c2)
            l0 = hill_mtu.equilibrium_fibre_length(l_mt[2:3], a[2:3], one)
            np.testing.assert_allclose(out.fibre_length[2], l0[0], rtol=1e-12)
        if k > 5:                                        # the properties change the forces
            assert np.all(np.abs(out.force[:4] - out_default.force[:4])
                          > 1e-6 * p.max_isometric_force[:4])
            np.testing.assert_allclose(out.force[5], out_default.force[5], rtol=1e-12)
        u = np.clip(drive(k), 0.0, 1.0)
        a = clamp_activation(a + 1e-3 * activation_derivative(u, a, tau_act, tau_deact, a_min),
                             a_min)


def test_without_per_muscle_properties_nothing_changes():
    """No own keys: one group, the kind's floats, the registered curve set by name."""
    m = muscles(BODY)
    assert len(m._groups) == 1 and m.params.curve_set == "thelen2003"
    assert isinstance(m.tau_act, float) and isinstance(m.a_min, float)


def _settled_activation(activation_model: str, u: float = 0.2, steps: int = 2000) -> np.ndarray:
    values = resolve(HILL_MTU.parameters, {**BODY.muscle_model.parameters,
                                           "activation_model": activation_model})
    m = HillMuscles(BODY, values)
    q, qd = pose(0)
    for _ in range(steps):                 # 2 s ≫ τ_act = 10 ms, τ_deact = 40 ms
        m.kinematics(q, np.zeros_like(qd))
        m.forces(np.full(NM, u), ZERO, ZERO)
        m.advance()
    return m.activation


def test_opensims_activation_model_settles_at_the_excitation_the_seeds_above_it():
    """OpenSim's first-order model compares u with a (a → u); P 2.3 as printed with
    â = (a − a_min)/(1 − a_min) (a → a_min + (1 − a_min) u): 0.2 and 0.208 at a_min 0.01."""
    np.testing.assert_allclose(_settled_activation("opensim"), 0.2, atol=1e-9)
    np.testing.assert_allclose(_settled_activation("seed"), 0.01 + 0.99 * 0.2, atol=1e-9)


def test_a_rigid_tendon_may_have_no_length_an_elastic_one_may_not():
    """OpenSim allows tendon_slack_length 0 with ignore_tendon_compliance (the TSM's
    SerratusAnterior_I): l_T = 0, the fibre is the MTU; an elastic tendon is normalized by l_s."""
    none = {"tendon_slack_length": 0.0}
    m = muscles(body_with({5: none}))
    q, qd = pose(3)
    k = m.kinematics(q, qd)
    assert k[5, 0] > 0 and np.isfinite(k).all()
    with pytest.raises(BodyError, match=r"\['BRA'\]: an elastic tendon needs a tendon slack length"):
        muscles(body_with({5: {**none, "tendon": "elastic"}}))
