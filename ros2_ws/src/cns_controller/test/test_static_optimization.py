"""Static optimization (P 2.17-2.18), activation inverse (P 2.3-2.4) and OpenSim's filter.

Tolerances: the torque equality is met to EQUALITY_TOL (1e-6 N m) by construction (checked);
closed-form optima are compared to 1e-6 (SLSQP's ftol 1e-12 on a cost of order 0.01-1 gives
the activations to ~1e-6); the activation inverse is exact up to rounding (1e-12).
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter

from cns_controller.computed_muscle_control import (activation_step, excitation_for_activation,
                                                    pd_target_acceleration, reachable_activation)
from cns_controller.inverse_dynamics import (butterworth3, filtered_kinematics,
                                             opensim_lowpass, pad_reflect)
from cns_controller.static_optimization import EQUALITY_TOL, solve_static_optimization


def test_two_muscles_on_one_joint_share_the_torque_in_proportion_to_their_capacity():
    # min a1² + a2² s.t. c1 a1 + c2 a2 = τ → a_i = c_i τ / (c1² + c2²)
    r = np.array([[0.02], [0.04]])
    f_act = np.array([500.0, 300.0])
    c = r[:, 0] * f_act
    s = solve_static_optimization(r, f_act, np.zeros(2), np.array([3.0]))
    assert s.success
    np.testing.assert_allclose(s.activation, c * 3.0 / np.sum(c * c), atol=1e-6)
    assert abs(s.residual[0]) <= EQUALITY_TOL


def test_an_antagonist_stays_at_its_lower_bound_and_passive_force_is_counted():
    r = np.array([[0.03], [-0.03]])
    f_act, f_pass = np.array([400.0, 400.0]), np.array([0.0, 10.0])
    s = solve_static_optimization(r, f_act, f_pass, np.array([2.0]), lower=0.01)
    assert s.activation[1] == pytest.approx(0.01, abs=1e-9)
    # agonist makes 2 N m + what the antagonist's 0.01·400 + 10 N pull costs
    assert s.activation[0] == pytest.approx((2.0 + 0.03 * (4.0 + 10.0)) / 12.0, abs=1e-6)


def test_reserves_take_what_the_muscles_cannot_and_are_reported():
    r = np.array([[0.02]])
    s = solve_static_optimization(r, np.array([100.0]), np.zeros(1), np.array([5.0]),
                                  reserve_optimal_torque=np.array([1.0]))
    assert s.activation[0] == pytest.approx(1.0) and s.reserve_torque[0] == pytest.approx(3.0,
                                                                                         abs=1e-6)
    with_none = solve_static_optimization(r, np.array([100.0]), np.zeros(1), np.array([5.0]))
    assert not with_none.success


def test_the_acceleration_term_trades_activation_for_tracking():
    # c0 → ∞ approaches the equality; c0 small lets the acceleration error grow
    r, f_act, m = np.array([[0.02]]), np.array([500.0]), np.array([[0.1]])
    exact = solve_static_optimization(r, f_act, np.zeros(1), np.array([4.0]))
    loose = solve_static_optimization(r, f_act, np.zeros(1), np.array([4.0]),
                                      acceleration_weight=1e-4, mass_matrix=m)
    tight = solve_static_optimization(r, f_act, np.zeros(1), np.array([4.0]),
                                      acceleration_weight=1e4, mass_matrix=m)
    # closed form: a = c0 k b / (1 + c0 k²), k = c/M
    k, b = 0.02 * 500.0 / 0.1, 4.0 / 0.1
    assert loose.activation[0] == pytest.approx(1e-4 * k * b / (1 + 1e-4 * k * k), rel=1e-9)
    assert loose.activation[0] < tight.activation[0] < exact.activation[0] + 1e-9
    assert tight.activation[0] == pytest.approx(exact.activation[0], rel=1e-3)


@pytest.mark.parametrize("a", [0.01, 0.05, 0.3, 0.9])
def test_the_excitation_inverse_lands_on_every_reachable_activation(a):
    a = np.full(5, a)
    lo, hi = reachable_activation(a, 0.001)
    targets = lo + (hi - lo) * np.linspace(0.0, 1.0, 5)
    u = excitation_for_activation(targets, a, 0.001)
    assert np.all((u >= 0.0) & (u <= 1.0))
    np.testing.assert_allclose(activation_step(u, a, 0.001), targets, atol=1e-12)


def test_pd_target_is_p_2_16():
    qdd = pd_target_acceleration([1.0], [0.5], [2.0], np.array([0.9]), np.array([0.4]))
    assert qdd[0] == pytest.approx(2.0 + 20 * 0.1 + 100 * 0.1)


def test_opensim_filter_coefficients_padding_and_zero_phase_gain():
    dt, fc = 1 / 120, 6.0
    b, a = butterworth3(dt, fc)
    bs, as_ = butter(3, fc / (0.5 / dt))
    np.testing.assert_allclose(b, bs, rtol=1e-12)
    np.testing.assert_allclose(a, as_, rtol=1e-12, atol=1e-15)
    x = np.arange(6.0) ** 2
    np.testing.assert_allclose(pad_reflect(x, 2), [-4, -1, 0, 1, 4, 9, 16, 25, 34, 41])
    t = np.arange(600) * dt
    y, pad = opensim_lowpass(np.sin(2 * np.pi * fc * t), dt, fc)
    mid = y[pad + 200:pad + 400]
    # forward-backward: |H|² = 1/2 at the cutoff, no phase shift
    np.testing.assert_allclose(mid, 0.5 * np.sin(2 * np.pi * fc * t[200:400]), atol=5e-3)


def test_filtered_kinematics_differentiates_a_slow_motion():
    t = np.arange(241) / 120
    q = np.column_stack([np.sin(np.pi * t), 0.5 * t ** 2])
    qf, qd, qdd = filtered_kinematics(t, q)
    # OpenSim's padding keeps value and slope at the ends, not the curvature: q̈ of the
    # parabola is off by 2 % next to the ends, so compare 0.5 s inside them
    inner = slice(60, 181)
    np.testing.assert_allclose(qd[inner, 0], np.pi * np.cos(np.pi * t[inner]), atol=2e-3)
    np.testing.assert_allclose(qdd[inner, 1], 1.0, atol=2e-3)
