"""Torso muscle geometry (Table 5.4, K 5.1-5.2, 5.7), Table 5.1 and the plane commands."""
import numpy as np
import pytest

from arm_dynamics.euler import inverse_rate_matrix
from muscle_model.torso_geometry import (MUSCLE_NAMES, RESTING_LENGTHS, TORSO_MOMENT_ARM,
                                         angular_stretch, length_jacobian, muscle_length_rates,
                                         muscle_lengths, muscle_moments)
from muscle_model.linear_hill import LinearHillParameters
from muscle_model.torso_muscles import TABLE_5_1, TorsoMuscleParameters, reciprocal_commands

X = TORSO_MOMENT_ARM


def test_names_and_order():
    assert MUSCLE_NAMES == ("rectus_abdominis", "sacrospinalis", "right_lateral_flexor",
                            "left_lateral_flexor", "right_transverse", "left_transverse")


def test_upright_lengths_are_table_5_4():
    lengths = muscle_lengths(np.zeros(3))
    np.testing.assert_allclose(lengths[:4], RESTING_LENGTHS[:4], atol=1e-15)
    # Table 5.4 prints 0.28 for the transverse pair; the attachments are 0.14·√2 apart.
    np.testing.assert_allclose(lengths[4:], 0.14 * np.sqrt(2.0), atol=1e-15)
    np.testing.assert_allclose(RESTING_LENGTHS[4:], 0.28)


def test_rectus_shortens_to_about_0_30_in_flexion_by_hand():
    c, s = np.cos(0.2), np.sin(0.2)
    insertion = np.array([0.0, 0.33 * c - 0.14 * s, 0.33 * s + 0.14 * c])
    expected = np.linalg.norm(insertion - [0.0, 0.0, 0.14])
    lengths = muscle_lengths(np.array([0.2, 0.0, 0.0]))
    assert lengths[0] == pytest.approx(expected, rel=1e-12)
    assert lengths[0] == pytest.approx(0.30, abs=0.005)           # K Fig. 5.28: 0.33 → ≈0.30
    assert lengths[1] > 0.46                                         # sacrospinalis stretched


def test_case_2_target_lengths():
    """θ = [0.2, 0, 0.2] (K 5.5 case 2): the left lateral flexor and the sacrospinalis are the
    stretched muscles; the transverse lengths stay in the 0.194-0.202 m of K Fig. 5.29."""
    lengths = muscle_lengths(np.array([0.2, 0.0, 0.2]))
    assert lengths[3] > 0.20 > lengths[2]
    assert lengths[1] > 0.46 and lengths[0] < 0.33
    assert np.all((lengths[4:] > 0.194) & (lengths[4:] < 0.202))


def test_k_5_7_moments_agree_with_the_geometry_at_upright():
    """−∂L/∂θ is each muscle's moment arm: x for the agonists (rectus, right flexor), −x for
    the antagonists — K 5.7's signs; x/√2 for the transverse pair (K uses x)."""
    jac = length_jacobian(np.zeros(3))
    np.testing.assert_allclose(jac[:4, [0, 0, 2, 2]].diagonal(), [-X, X, -X, X], atol=1e-9)
    np.testing.assert_allclose(jac[4:, 1], [-X / np.sqrt(2), X / np.sqrt(2)], atol=1e-9)
    forces = np.array([30.0, 10.0, 25.0, 5.0, 8.0, 2.0])
    geometric = -forces @ jac
    k57 = muscle_moments(np.zeros(3), forces)
    np.testing.assert_allclose(k57[[0, 2]], geometric[[0, 2]], atol=1e-8)
    assert np.sign(k57[1]) == np.sign(geometric[1])


def test_moments_by_hand_and_batched():
    theta = np.array([0.1, -0.2, 0.3])
    forces = np.array([100.0, 40.0, 7.0, 9.0, 20.0, 5.0])
    expected = X * np.cos(theta) * np.array([100 - 40, 20 - 5, 7 - 9])
    np.testing.assert_allclose(muscle_moments(theta, forces), expected)
    batch = muscle_moments(np.stack([theta, 2 * theta]), np.stack([forces, forces]))
    assert batch.shape == (2, 3)
    np.testing.assert_allclose(batch[0], expected)


def test_length_rates_match_finite_differences():
    rng = np.random.default_rng(5)
    theta, theta_dot = rng.uniform(-0.4, 0.4, 3), rng.normal(size=3)
    w = inverse_rate_matrix(theta) @ theta_dot
    h = 1e-6
    numeric = (muscle_lengths(theta + h * theta_dot) - muscle_lengths(theta - h * theta_dot)) / (2 * h)
    np.testing.assert_allclose(muscle_length_rates(theta, w), numeric, atol=1e-8)
    batched = muscle_length_rates(np.stack([theta, theta]), np.stack([w, w]))
    assert batched.shape == (2, 6)
    assert muscle_lengths(np.zeros((4, 3))).shape == (4, 6)


def test_angular_stretch_signs():
    s, s_dot = angular_stretch(np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0, 3.0]))
    np.testing.assert_allclose(s, [-0.1, 0.1, -0.3, 0.3, -0.2, 0.2])
    np.testing.assert_allclose(s_dot, [-1.0, 1.0, -3.0, 3.0, -2.0, 2.0])


def test_table_5_1_and_its_force_law_parameters():
    assert (TABLE_5_1.recruitment_gain, TABLE_5_1.stiffness, TABLE_5_1.viscosity,
            TABLE_5_1.spindle_position_gain, TABLE_5_1.spindle_velocity_gain) == (
        8000.0, 38.26, 80.0, 0.1546, 0.01)
    assert TABLE_5_1 == TorsoMuscleParameters()
    assert TABLE_5_1.hill == LinearHillParameters(8000.0, 80.0, True)
    assert TorsoMuscleParameters(clip_negative_force=False).hill.clip_negative_force is False


def test_reciprocal_commands():
    u = reciprocal_commands(np.array([0.3, -0.2, 0.1]))
    np.testing.assert_allclose(u, [0.3, 0.0, 0.1, 0.0, 0.0, 0.2])
    assert reciprocal_commands(np.zeros((7, 3))).shape == (7, 6)
