"""Torso feedback of K ch. 3: Lyapunov law and case 1 (K 3.73-3.81, K 3.8), soft law and the
hard stop (K 3.99, cases 2-3)."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from arm_dynamics.euler import inverse_rate_matrix
from arm_dynamics.torso import TorsoParameters, TorsoPlant
from cns_controller.lyapunov import (SoftConstraintGains, linearized_lyapunov_poles,
                                     lyapunov_derivative, lyapunov_feedback, lyapunov_function,
                                     saturation, soft_constraint_feedback, soft_constraint_moment)
from torso_stop_simulation import simulate_with_stop      # arm_dynamics/test (pytest.ini pythonpath)

P = TorsoParameters()
K1 = 100.0 * np.eye(3)
CASE_1 = np.array([-0.25, 0.0, 0.3, 0.0, 0.0, 0.0])       # θ(0) = [−0.25, 0, 0.3], θ̇(0) = 0


def lyapunov_loop(plant):
    def f(t, x):
        return plant.derivative(t, x, lyapunov_feedback(x[:3], x[3:], K1, P))
    return f


def test_lyapunov_law_by_hand():
    w = np.array([0.1, -0.2, 0.3])
    np.testing.assert_allclose(lyapunov_feedback(np.zeros(3), w, K1, P), -P.base_inertia * w)
    a = 0.2
    n = lyapunov_feedback(np.array([a, 0.0, 0.0]), np.zeros(3), K1, P)
    np.testing.assert_allclose(n, [-100 * a - P.gravity_moment * np.sin(a), 0.0, 0.0], atol=1e-12)
    assert lyapunov_function(np.array([a, 0, 0]), w, K1, P.base_inertia) == pytest.approx(
        0.5 * 100 * a**2 + 0.5 * np.sum(P.base_inertia * w**2))


def test_printed_poles_come_from_slug_ft2_inertias():
    slug = TorsoParameters.seed_slug_ft2().base_inertia
    for k1, printed in [(100.0, [18.28, 3.576]), (10.0, [5.765, 1.026])]:
        poles = linearized_lyapunov_poles(k1, slug)
        np.testing.assert_allclose(poles.real, -0.5)
        assert np.abs(poles[2].imag) == pytest.approx(printed[0], rel=1e-3)     # axis 2 (θ2)
        assert np.abs(poles[0].imag) == pytest.approx(printed[1], rel=1e-3)     # axes 1, 3
        assert np.abs(poles[4].imag) == pytest.approx(printed[1], rel=1e-3)


@pytest.fixture(scope="module")
def case_1_runs():
    """Case 1 with both formulations, tight tolerances, 5 s."""
    runs = {}
    for formulation in ("eliminated", "reactions"):
        plant = TorsoPlant(P, formulation=formulation)
        runs[formulation] = solve_ivp(lyapunov_loop(plant), (0.0, 5.0), CASE_1, method="DOP853",
                                      rtol=1e-11, atol=1e-12, dense_output=True)
    return runs


def test_case_1_formulations_agree(case_1_runs):
    t = np.linspace(0.0, 5.0, 1001)
    a = case_1_runs["reactions"].sol(t)[:3]
    b = case_1_runs["eliminated"].sol(t)[:3]
    assert np.abs(a - b).max() < 1e-6
    assert np.abs(b).max() == pytest.approx(0.3)                      # it did move
    assert np.abs(b[:, -1]).max() < 0.05                              # and is settling


def test_case_1_lyapunov_function_decreases(case_1_runs):
    sol = case_1_runs["eliminated"]
    t = np.linspace(0.0, 5.0, 2001)
    x = sol.sol(t)
    v = np.array([lyapunov_function(xi[:3], xi[3:], K1, P.base_inertia) for xi in x.T])
    v_dot = np.array([lyapunov_derivative(xi[3:], P) for xi in x.T])
    assert np.all(v > 0.0) and np.all(v_dot <= 0.0)
    # K 3.79 against the numerical derivative of V along the trajectory.
    v_dot_numeric = np.gradient(v, t)
    np.testing.assert_allclose(v_dot_numeric[5:-5], v_dot[5:-5], atol=2e-3 * np.abs(v_dot).max())
    assert v[-1] < 0.2 * v[0]


def test_case_1_reactions_settle_to_the_weight():
    """Vertical reaction → m g (within 1 %, and within 1 % of Table 3.1's 405 N), horizontal → 0."""
    plant = TorsoPlant(P)
    sol = solve_ivp(lyapunov_loop(plant), (0.0, 12.0), CASE_1, method="DOP853", rtol=1e-9,
                    atol=1e-11, dense_output=True)
    t = np.linspace(0.0, 12.0, 1201)
    r = np.array([plant.reaction(x, lyapunov_feedback(x[:3], x[3:], K1, P)) for x in sol.sol(t).T])
    late = t >= 5.0
    assert np.abs(r[late, 1] - P.weight).max() < 0.01 * P.weight
    assert np.abs(r[late, 1] - 405.0).max() < 0.01 * 405.0
    assert np.abs(r[t <= 1.0][:, [0, 2]]).max() > 20.0                 # large at first
    assert np.abs(r[t >= 10.0][:, [0, 2]]).max() < 1.0                  # and gone


def test_soft_law_by_hand():
    g = SoftConstraintGains()
    theta = np.array([0.1, -0.05, -0.2])
    theta_dot = np.array([0.5, 0.4, 0.3])        # θ1 moving away (sat = 1), θ3 returning (sat = 0)
    m = soft_constraint_moment(theta, theta_dot, g)
    assert m[0] == pytest.approx(-2.7 * 0.5 - (53.24 + 2 * 22.6 * 9.81 + 2 * 22.6 * 0.9) * 0.1)
    assert m[2] == pytest.approx(-2.7 * 0.3 - (13.3 + 2 * 22.6 * 9.81) * -0.2)
    assert m[1] == pytest.approx(-2.7 * 0.4 - (53.24 + 2 * 22.6 * 9.81) * -0.05)
    assert saturation(0.0) == 0.0 and saturation(1e-9) == 1.0 and saturation(-1.0) == 0.0
    w = inverse_rate_matrix(theta) @ theta_dot
    np.testing.assert_allclose(soft_constraint_feedback(theta, w, g),
                               inverse_rate_matrix(theta) @ m, atol=1e-12)
    custom = SoftConstraintGains(self_rotation_stiffness=10.0, self_rotation_damping=1.0)
    assert soft_constraint_moment(theta, theta_dot, custom)[1] == pytest.approx(-0.4 + 0.5)


def soft_feedback(t, x):
    return soft_constraint_feedback(x[:3], x[3:])


def test_case_2_soft_constraint_is_stable():
    plant = TorsoPlant(P)
    sol = solve_ivp(lambda t, x: plant.derivative(t, x, soft_feedback(t, x)), (0.0, 8.0), CASE_1,
                    rtol=1e-8, atol=1e-10, max_step=0.01)
    theta = sol.y[:3]
    assert np.abs(theta[1]).max() < 0.2                                # θ2 held, loosely
    assert np.abs(theta[:, sol.t > 7.0]).max() < 0.1


def test_case_3_hard_stop_with_the_soft_law():
    """K 3.8 case 3: pressed on the stop at t = 0 (τ ≈ 35), contact lost, made again several
    times; θ2 never below the stop; τ ≥ 0, and 0 out of contact."""
    plant = TorsoPlant(P, self_rotation_stop=True)
    atol = 1e-11
    sim = simulate_with_stop(plant, CASE_1, soft_feedback, 4.0, sample_dt=0.005, rtol=1e-9,
                             atol=atol)
    assert sim.in_contact[0] and sim.stop_torque[0] == pytest.approx(37.2, rel=0.02)
    assert sim.contact_intervals[0][0] == 0.0 and sim.contact_intervals[0][1] < 1.0
    assert len(sim.contact_intervals) >= 3
    assert sim.x[:, 1].min() > -1e-6
    assert np.all(sim.stop_torque >= 0.0)
    assert np.all(sim.stop_torque[~sim.in_contact] == 0.0)
    # Off the stop θ2 ≥ 0 up to the integrator's own error: solve_ivp keeps each step's local
    # error near atol (θ2 ≈ 0 here, so rtol adds nothing), and a release sample sits a few such
    # steps from the event. A bound of 1e-12, below atol, held on one CPU and not on another
    # (−4.8e-12 on an Intel Xeon): 100·atol is the solver's tolerance with room for that.
    assert np.all(sim.x[~sim.in_contact, 1] >= -100 * atol)
    in_contact = np.flatnonzero(sim.in_contact)
    unclipped = np.array([plant.stop_torque_unclipped(sim.x[i], soft_feedback(sim.t[i], sim.x[i]))
                          for i in in_contact])
    assert unclipped.min() > -1e-6
    assert np.abs(sim.x[in_contact, 1]).max() < 1e-9
    assert sim.x[:, 1].max() > 1e-3                                    # it does leave the stop
