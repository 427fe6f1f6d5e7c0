"""Spindles (K 4.4 forearm, K 5.9 torso), delayed pathway, reciprocal reflex arc (K 4.7-4.8)."""
import numpy as np
import pytest

from pathlib import Path

from neuromuscular_common.body import BodyError, load_body, parse_body
from neuromuscular_common.parameters import ParameterError, resolve
from spindle_reflex.reflex_arc import ReciprocalReflexArc
from spindle_reflex.sensors import SENSOR_PARAMETERS, SpinalSensors
from spindle_reflex.spindle import (SPINDLE_LAWS, SpindlePathway, spindle_output,
                                   spindle_output_stretched_side)

KSP, BSP = 0.1546, 0.01          # Table 5.1 torso spindle gains, 1/rad and s/rad


def test_spindle_is_k_4_4_and_silent_unless_stretched():
    out = spindle_output(np.array([0.01, 0.0, -0.01]), np.array([0.02, 0.5, 0.5]), 0.22, 1.1)
    assert out[0] == pytest.approx(0.22 * 0.01 + 1.1 * 0.02)
    assert out[1] == 0.0 and out[2] == 0.0


def test_torso_spindle_is_k_5_9_stretched_side_only_by_hand():
    s = np.array([0.1, -0.1, 0.0, 0.0, 0.05, -0.05])
    s_dot = np.array([0.5, -0.5, 0.3, -0.3, -0.2, 0.2])
    ms = spindle_output_stretched_side(s, s_dot, KSP, BSP)
    expected = [0.1546 * 0.1 + 0.01 * 0.5, 0.0, 0.01 * 0.3, 0.0, 0.1546 * 0.05 - 0.01 * 0.2, 0.0]
    np.testing.assert_allclose(ms, expected)
    # The two laws differ only at the resting length while being stretched.
    np.testing.assert_allclose(spindle_output(s, s_dot, KSP, BSP), [*expected[:2], 0.0, *expected[3:]])


def test_torso_spindle_gains_and_broadcasting():
    s = np.full((4, 6), 0.2)
    ms = spindle_output_stretched_side(s, np.zeros((4, 6)), np.linspace(0.1, 0.6, 6), 0.1)
    assert ms.shape == (4, 6)
    assert ms[2, 5] == pytest.approx(0.6 * 0.2)


def test_torso_antagonist_pair_is_odd():
    """For a pair (s, −s) the difference of the two outputs is Ksp s + Bsp ṡ on both sides of
    rest — what makes the linearization at upright see both gains once."""
    for s, s_dot in [(0.01, 0.1), (-0.01, -0.1), (0.0, 0.2), (0.0, -0.2)]:
        pair = spindle_output_stretched_side(np.array([s, -s]), np.array([s_dot, -s_dot]), KSP, BSP)
        assert pair[0] - pair[1] == pytest.approx(0.1546 * s + 0.01 * s_dot)


def test_spindle_laws_by_name():
    assert SPINDLE_LAWS == {"heaviside": spindle_output, "stretched_side": spindle_output_stretched_side}


def test_reciprocal_innervation_excites_own_and_inhibits_antagonist():
    arc = ReciprocalReflexArc(["biceps", "triceps"], {"biceps": ["triceps"]})
    np.testing.assert_allclose(arc.drive(np.array([0.003, 0.0])), [0.003, -0.003])
    with pytest.raises(ValueError, match="unknown muscle 'deltoid'"):
        ReciprocalReflexArc(["biceps"], {"biceps": ["deltoid"]})


def test_pathway_delay_is_exact_and_amplification_multiplies_the_delayed_signal():
    path = SpindlePathway(delay_steps=50)
    outs = []
    for k in range(120):
        x = np.array([1e-4 * k])
        outs.append(path.step(x, np.zeros(1), 1.0, 0.0, 2.0))
    assert outs[100].spindle_output[0] == pytest.approx(1e-2)
    assert outs[100].delayed_output[0] == pytest.approx(outs[50].spindle_output[0])
    assert outs[100].amplified_output[0] == pytest.approx(2 * outs[50].spindle_output[0])


def test_sensor_parameters_name_the_bad_value():
    body = load_body("forearm")
    with pytest.raises(ParameterError, match="conduction_delay"):
        SpinalSensors(body, resolve(SENSOR_PARAMETERS, {"body": "forearm", "conduction_delay": 0.0505}))
    with pytest.raises(ParameterError, match="parameter 'body' is required"):
        resolve(SENSOR_PARAMETERS)


def test_a_body_pair_of_unknown_muscles_and_an_unknown_spindle_law_are_named():
    data = {"joints": [{"name": "j"}], "plant": {"kind": "pendulum"},
            "muscles": {"kind": "linear_hill", "list": [{"name": "a", "joint": "j"},
                                                        {"name": "b", "joint": "j",
                                                         "spindle_law": "cubic"}]}}
    with pytest.raises(BodyError, match=r"b.yaml: antagonist_pairs\[0\]"):
        parse_body({**data, "antagonist_pairs": [["a", "c"]]}, Path("b.yaml"))
    body = parse_body({**data, "antagonist_pairs": [["a", "b"]]}, Path("b.yaml"))
    with pytest.raises(ParameterError, match="unknown spindle law.*cubic"):
        SpinalSensors(body, resolve(SENSOR_PARAMETERS, {"body": "forearm"}))


def test_each_muscle_follows_its_own_spindle_law():
    path = SpindlePathway(0, ["heaviside", "stretched_side"])
    out = path.spindle_output(np.zeros(2), np.array([0.5, 0.5]), np.array([1.0, 1.0]),
                              np.array([2.0, 2.0]))
    assert out.tolist() == [0.0, 1.0]   # at x = 0 while stretched: K 4.4 silent, K 5.9 fires
