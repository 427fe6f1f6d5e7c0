"""Spindle (K 4.4), delayed pathway, reciprocal reflex arc (K 4.7-4.8)."""
import numpy as np
import pytest

from neuromuscular_common.parameters import ParameterError, resolve
from spindle_reflex.reflex_arc import ReciprocalReflexArc
from spindle_reflex.sensors import SENSOR_PARAMETERS, SpinalSensors
from spindle_reflex.spindle import SpindlePathway, spindle_output


def test_spindle_is_k_4_4_and_silent_unless_stretched():
    out = spindle_output(np.array([0.01, 0.0, -0.01]), np.array([0.02, 0.5, 0.5]), 0.22, 1.1)
    assert out[0] == pytest.approx(0.22 * 0.01 + 1.1 * 0.02)
    assert out[1] == 0.0 and out[2] == 0.0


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
    with pytest.raises(ParameterError, match="conduction_delay"):
        SpinalSensors(resolve(SENSOR_PARAMETERS, {"conduction_delay": 0.0505}))
    with pytest.raises(ParameterError, match="'biceps-triceps' is not 'a:b'"):
        SpinalSensors(resolve(SENSOR_PARAMETERS, {"antagonist_pairs": ["biceps-triceps"]}))
