"""Torso spindles (K 5.9): stretched side only."""
import numpy as np
import pytest

from spindle_reflex.torso_spindle import torso_spindle_output


def test_stretched_side_only_by_hand():
    s = np.array([0.1, -0.1, 0.0, 0.0, 0.05, -0.05])
    s_dot = np.array([0.5, -0.5, 0.3, -0.3, -0.2, 0.2])
    ms = torso_spindle_output(s, s_dot)
    expected = [0.1546 * 0.1 + 0.01 * 0.5, 0.0, 0.01 * 0.3, 0.0, 0.1546 * 0.05 - 0.01 * 0.2, 0.0]
    np.testing.assert_allclose(ms, expected)


def test_gains_and_broadcasting():
    s = np.full((4, 6), 0.2)
    ms = torso_spindle_output(s, np.zeros((4, 6)), position_gain=np.linspace(0.1, 0.6, 6),
                              velocity_gain=0.1)
    assert ms.shape == (4, 6)
    assert ms[2, 5] == pytest.approx(0.6 * 0.2)


def test_antagonist_pair_is_odd():
    """For a pair (s, −s) the difference of the two outputs is Ksp s + Bsp ṡ on both sides of
    rest — what makes the linearization at upright see both gains once."""
    for s, s_dot in [(0.01, 0.1), (-0.01, -0.1), (0.0, 0.2), (0.0, -0.2)]:
        pair = torso_spindle_output(np.array([s, -s]), np.array([s_dot, -s_dot]))
        assert pair[0] - pair[1] == pytest.approx(0.1546 * s + 0.01 * s_dot)
