"""Euler-angle kinematics (K 3.3-3.4, App. B) checked against numerical derivatives of A(θ)."""
import numpy as np
import pytest

from arm_dynamics.euler import (body_angular_velocity, body_to_inertial, cross, euler_angle_rates,
                                inverse_rate_matrix, rate_matrix, rate_matrix_derivative, skew,
                                unskew)

RNG = np.random.default_rng(1983)
ANGLES = [RNG.uniform(-1.0, 1.0, 3) for _ in range(8)]
RATES = [RNG.normal(size=3) for _ in range(8)]


def test_skew_is_the_cross_product():
    a, b = RNG.normal(size=3), RNG.normal(size=3)
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), atol=1e-15)
    np.testing.assert_allclose(cross(a, b), np.cross(a, b), atol=1e-15)
    np.testing.assert_allclose(unskew(skew(a)), a)
    assert np.allclose(skew(a), -skew(a).T)


def test_single_axis_rotations_by_hand():
    c, s = np.cos(0.3), np.sin(0.3)
    # +θ1 tips the body's long axis (Y) toward +Z (forward), +θ3 toward −X (the right side).
    np.testing.assert_allclose(body_to_inertial([0.3, 0, 0]) @ [0, 1, 0], [0, c, s], atol=1e-15)
    np.testing.assert_allclose(body_to_inertial([0, 0, 0.3]) @ [0, 1, 0], [-s, c, 0], atol=1e-15)
    np.testing.assert_allclose(body_to_inertial([0, 0.3, 0]) @ [1, 0, 0], [c, 0, -s], atol=1e-15)


@pytest.mark.parametrize("theta", ANGLES)
def test_rotation_is_proper_orthogonal(theta):
    A = body_to_inertial(theta)
    np.testing.assert_allclose(A.T @ A, np.eye(3), atol=1e-14)
    assert np.linalg.det(A) == pytest.approx(1.0)


@pytest.mark.parametrize("theta,theta_dot", list(zip(ANGLES, RATES)))
def test_body_rates_match_numerical_derivative_of_A(theta, theta_dot):
    """skew(W) = Aᵀ Ȧ (K 3.44) with Ȧ from a central difference along θ̇."""
    h = 1e-6
    a_dot = (body_to_inertial(theta + h * theta_dot) - body_to_inertial(theta - h * theta_dot)) / (2 * h)
    omega = body_to_inertial(theta).T @ a_dot
    np.testing.assert_allclose(omega, -omega.T, atol=1e-8)
    np.testing.assert_allclose(unskew(omega), body_angular_velocity(theta, theta_dot), atol=1e-8)


@pytest.mark.parametrize("theta,theta_dot", list(zip(ANGLES, RATES)))
def test_rate_matrix_and_its_derivative(theta, theta_dot):
    np.testing.assert_allclose(rate_matrix(theta) @ inverse_rate_matrix(theta), np.eye(3), atol=1e-13)
    np.testing.assert_allclose(euler_angle_rates(theta, body_angular_velocity(theta, theta_dot)),
                               theta_dot, atol=1e-13)
    h = 1e-6
    numeric = (rate_matrix(theta + h * theta_dot) - rate_matrix(theta - h * theta_dot)) / (2 * h)
    np.testing.assert_allclose(rate_matrix_derivative(theta, theta_dot), numeric, atol=1e-7)


def seed_printed_inverse_rate_matrix(theta):
    """K 3.4 exactly as printed."""
    _, t2, t3 = theta
    return np.array([[np.cos(t2) * np.cos(t3), -np.sin(t3), 0.0],
                     [np.cos(t2) * np.sin(t3), np.cos(t3), 0.0],
                     [np.sin(t2), 0.0, -1.0]])


@pytest.mark.parametrize("theta,theta_dot", list(zip(ANGLES, RATES)))
def test_printed_matrix_is_the_mirror_sense_of_theta3(theta, theta_dot):
    """K 3.4 as printed is exact for A3 = Rz(−θ3), i.e. our kinematics with θ3 → −θ3."""
    h = 1e-6
    mirrored = lambda t: body_to_inertial([t[0], t[1], -t[2]])  # noqa: E731
    a_dot = (mirrored(theta + h * theta_dot) - mirrored(theta - h * theta_dot)) / (2 * h)
    w = unskew(mirrored(theta).T @ a_dot)
    np.testing.assert_allclose(w, seed_printed_inverse_rate_matrix(theta) @ theta_dot, atol=1e-8)
    # ... and it is not the kinematics of the right-handed A3 = Rz(+θ3) used here.
    assert not np.allclose(seed_printed_inverse_rate_matrix(theta), inverse_rate_matrix(theta))
