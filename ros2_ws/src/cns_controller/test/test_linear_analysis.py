"""Linearization and pole placement: the Lyapunov loop (K 3.80-3.81) and the muscle-driven
torso of K ch. 5 (Tables 5.2, 5.3, the gains of K 5.5)."""
import numpy as np
import pytest

from arm_dynamics.euler import rate_matrix
from arm_dynamics.torso import TorsoParameters, eliminated_acceleration
from cns_controller.linear_analysis import (closed_loop_matrix, eigenstructure, linearize,
                                            pole_placement_gains)
from cns_controller.lyapunov import lyapunov_feedback
# the model `nmloop analyze torso` linearizes: the same functions the torso nodes call
from cns_controller.torso_muscle_model import muscle_driven_torso


def assert_eigenvalues_match(computed, expected, rel):
    """Each expected eigenvalue is matched (one to one) by a computed one within ``rel``."""
    remaining = list(np.asarray(computed, dtype=complex))
    assert len(remaining) == len(expected)
    for e in expected:
        errors = [abs(c - e) / abs(e) for c in remaining]
        k = int(np.argmin(errors))
        assert errors[k] < rel, f"{e} not matched (closest {remaining[k]}, {errors[k]:.2%})"
        remaining.pop(k)


# -- the method ----------------------------------------------------------------------------------
def test_linearize_recovers_a_linear_model_and_a_known_jacobian():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(4, 4)), rng.normal(size=(4, 2))
    lm = linearize(lambda x, u: a @ x + b @ u, rng.normal(size=4), rng.normal(size=2))
    np.testing.assert_allclose(lm.A, a, atol=1e-9)
    np.testing.assert_allclose(lm.B, b, atol=1e-9)
    x0 = np.array([0.3, -1.2])
    lm = linearize(lambda x, u: np.array([np.sin(x[0]) * x[1], np.exp(x[1]) + u[0] ** 3]), x0, [2.0])
    np.testing.assert_allclose(lm.A, [[np.cos(0.3) * -1.2, np.sin(0.3)], [0.0, np.exp(-1.2)]],
                               atol=1e-9)
    np.testing.assert_allclose(lm.B, [[0.0], [12.0]], atol=1e-8)


def test_pole_placement_mimo_and_repeated_siso():
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(4, 4)), rng.normal(size=(4, 2))
    poles = [-1.0, -2.0, -3.0 + 1j, -3.0 - 1j]
    k = pole_placement_gains(a, b, poles)
    assert_eigenvalues_match(np.linalg.eigvals(closed_loop_matrix(a, b, k)), poles, 1e-8)
    a2 = np.array([[0.0, 1.0], [2.0, -1.0]])
    k2 = pole_placement_gains(a2, np.array([0.0, 3.0]), [-2.0, -2.0])       # double pole
    # s² + (1 + 3 k2) s + (−2 + 3 k1) = (s + 2)² → k = [2, 1].
    np.testing.assert_allclose(k2, [[2.0, 1.0]], atol=1e-10)


# -- (i) the Lyapunov loop -----------------------------------------------------------------------
def lyapunov_model(params, k1):
    def f(x, u):
        theta, w = x[:3], x[3:]
        n = lyapunov_feedback(theta, w, k1, params) + u
        return np.concatenate([rate_matrix(theta) @ w, eliminated_acceleration(theta, w, n, params)])
    return f


@pytest.mark.parametrize("k1", [100.0, 10.0])
def test_lyapunov_poles_table_3_1(k1):
    params = TorsoParameters()
    lm = linearize(lyapunov_model(params, k1), np.zeros(6), np.zeros(3))
    j0 = np.array([2.7 + 41 * 0.42**2, 0.4, 2.7 + 41 * 0.42**2])
    root = np.sqrt(k1 / j0 - 0.25)
    expected = np.concatenate([-0.5 + 1j * root, -0.5 - 1j * root])
    remaining = list(lm.eigenvalues)
    for e in expected:                                  # absolute, to 1e-6
        k = int(np.argmin([abs(c - e) for c in remaining]))
        assert abs(remaining.pop(k) - e) < 1e-6


@pytest.mark.parametrize("k1,printed", [(100.0, [18.28, 3.576, 3.576]), (10.0, [5.765, 1.026, 1.026])])
def test_lyapunov_poles_printed_in_the_seed(k1, printed):
    lm = linearize(lyapunov_model(TorsoParameters.seed_slug_ft2(), k1), np.zeros(6), np.zeros(3))
    expected = [-0.5 + s * 1j * w for w in printed for s in (1, -1)]
    assert_eigenvalues_match(lm.eigenvalues, expected, 1e-3)


# -- (ii) the muscle-driven torso (K 5.10) ---------------------------------------------------------


CH5 = TorsoParameters.chapter5_tables()          # J0 = 10, 0.4, 10 and G = 176.1 N m


def test_open_loop_table_5_3a():
    lm = linearize(muscle_driven_torso(CH5, 0.0, 0.0), np.zeros(6), np.zeros(3))
    # A-matrix rows 17.082 / −1.12 (sagittal, coronal), −13.385 / −28 (transversal); B 112, 2800.
    assert lm.A[3, 0] == pytest.approx(17.082, rel=0.02) and lm.A[5, 2] == pytest.approx(17.082, rel=0.02)
    assert lm.A[3, 3] == pytest.approx(-1.12, rel=1e-6)
    assert lm.A[4, 1] == pytest.approx(-13.385, rel=0.02) and lm.A[4, 4] == pytest.approx(-28.0, rel=1e-6)
    np.testing.assert_allclose(np.diag(lm.B[3:]), [112.0, 2800.0, 112.0], rtol=1e-6)
    for block in (lm.A[3:, :3], lm.A[3:, 3:], lm.B[3:]):              # the planes decouple
        assert np.abs(block - np.diag(np.diag(block))).max() < 1e-6
    assert_eigenvalues_match(lm.eigenvalues, [3.6102, 3.6102, -4.7302, -4.7302, -0.4867, -27.513], 0.02)


@pytest.mark.parametrize("bsp,printed", [
    (0.1, [-306.54, -1.456, -12.30, -12.30, -0.0193, -0.0193]),
    (0.01, [-46.37, -9.62, -2.1282, -2.1282, -0.1118, -0.1118]),
    (0.005, [-21 + 2.30j, -21 - 2.30j, -1.524, -1.524, -0.156, -0.156]),
])
def test_closed_spindle_loop_table_5_2(bsp, printed):
    lm = linearize(muscle_driven_torso(CH5, 0.1546, bsp), np.zeros(6), np.zeros(3))
    assert_eigenvalues_match(lm.eigenvalues, printed, 0.02)


def test_printed_feedback_gains_place_the_double_pole():
    """k1 = k3 = 0.0383, k2 = k4 = 0.018 through B = 112 (K 5.5): θ1, θ3 poles ≈ −2.128."""
    lm = linearize(muscle_driven_torso(CH5, 0.1546, 0.01), np.zeros(6), np.zeros(3))
    gains = np.zeros((3, 6))
    gains[0, 0] = gains[2, 2] = 0.0383
    gains[0, 3] = gains[2, 5] = 0.018
    values, vectors = eigenstructure(closed_loop_matrix(lm.A, lm.B, gains))
    transversal = np.abs(vectors[[0, 2, 3, 5]]).max(axis=0) < 1e-9      # θ2 modes only
    assert transversal.sum() == 2
    for v in values[~transversal]:                                      # θ1 and θ3 modes
        assert abs(v - (-2.128)) / 2.128 < 0.03
    assert_eigenvalues_match(values[transversal], [-46.37, -9.62], 0.02)
    # And pole placement on the sagittal plane gives the printed gains back.
    k = pole_placement_gains(lm.A[np.ix_([0, 3], [0, 3])], lm.B[[0, 3], 0], [-2.128, -2.128])
    np.testing.assert_allclose(k, [[0.0383, 0.018]], rtol=0.01)


def test_gravity_stiffness_of_table_3_1_shifts_the_open_loop_pole():
    """With the physical m g ℓ = 168.9 N m instead of 176.1 the unstable pole is lower — the
    tables need the 176.1 of K ch. 5."""
    physical = TorsoParameters.from_base_inertia((10.0, 0.4, 10.0))
    lm = linearize(muscle_driven_torso(physical, 0.0, 0.0), np.zeros(6), np.zeros(3))
    unstable = max(lm.eigenvalues.real)
    a = (physical.gravity_moment - 38.26 * 0.14) / 10.0
    assert unstable == pytest.approx((-1.12 + np.sqrt(1.12**2 + 4 * a)) / 2, rel=1e-6)
    assert unstable < 3.6102 * 0.99
