"""The torso of K ch. 3: both formulations, reactions, the hard stop θ2 ≥ 0, K 3.96 / 3.98."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from arm_dynamics.euler import body_to_inertial, rate_matrix, skew
from arm_dynamics.torso import (SLUG_FT2, TorsoParameters, TorsoPlant,
                                body_torque_from_moment, eliminated_acceleration,
                                gravity_moment_about_base, reduced_coronal_acceleration,
                                reduced_sagittal_acceleration, solve_with_reactions,
                                stop_impulse, stop_torque_required)
from torso_stop_simulation import simulate_with_stop

P = TorsoParameters()
RNG = np.random.default_rng(3)
STATES = [np.concatenate([RNG.uniform(-0.6, 0.6, 3), RNG.normal(size=3)]) for _ in range(6)]
TORQUES = [RNG.normal(scale=30.0, size=3) for _ in range(6)]


# -- parameters --------------------------------------------------------------------------------
def test_table_3_1_parameters():
    assert P.base_inertia == pytest.approx([2.7 + 41 * 0.42**2, 0.4, 2.7 + 41 * 0.42**2])
    assert P.base_inertia[0] == pytest.approx(10.0, rel=0.01)       # Table 3.1: J01 = 10
    assert P.weight == pytest.approx(405.0, rel=0.01)                # Table 3.1: 405 N
    assert P.gravity_moment == pytest.approx(41 * 9.81 * 0.42)
    assert 7.67 * SLUG_FT2 == pytest.approx(10.4, rel=0.01)          # 7.67 slug ft² ≠ 10 kg m²
    slug = TorsoParameters.seed_slug_ft2()
    np.testing.assert_allclose(slug.base_inertia, [7.67, 0.299, 7.67])
    ch5 = TorsoParameters.chapter5_tables()
    np.testing.assert_allclose(ch5.base_inertia, [10.0, 0.4, 10.0])
    assert ch5.gravity_moment == pytest.approx(176.1)
    with pytest.raises(ValueError):
        TorsoParameters.from_base_inertia((5.0, 0.4, 10.0))


@pytest.mark.parametrize("x", STATES)
def test_gravity_moment_closed_form_against_cross_product(x):
    theta = x[:3]
    rho = np.array([0.0, P.base_to_com, 0.0])
    expected = np.cross(rho, body_to_inertial(theta).T @ np.array([0.0, -P.weight, 0.0]))
    np.testing.assert_allclose(gravity_moment_about_base(theta, P), expected, atol=1e-12)


def test_gravity_destabilizes_upright():
    """+m g ℓ sin θ on θ1 and θ3 (K 3.96, 3.98): the weight pushes a tilted torso further."""
    for j in (0, 2):
        theta = np.zeros(3)
        theta[j] = 0.1
        acc = rate_matrix(theta) @ eliminated_acceleration(theta, np.zeros(3), np.zeros(3), P)
        assert acc[j] == pytest.approx(P.gravity_moment * np.sin(0.1) / P.base_inertia[j], rel=1e-12)


# -- formulation (a) against (b) -----------------------------------------------------------------
def test_static_reaction_is_the_weight():
    sol = solve_with_reactions(np.zeros(3), np.zeros(3), np.zeros(3), P)
    np.testing.assert_allclose(sol.reaction, [0.0, P.weight, 0.0], atol=1e-10)
    np.testing.assert_allclose(sol.body_acceleration, 0.0, atol=1e-12)


@pytest.mark.parametrize("x,n", list(zip(STATES, TORQUES)))
def test_formulations_give_the_same_acceleration(x, n):
    theta, w = x[:3], x[3:]
    a = solve_with_reactions(theta, w, n, P)
    np.testing.assert_allclose(a.body_acceleration, eliminated_acceleration(theta, w, n, P),
                               rtol=1e-10, atol=1e-10)
    # K 3.53 by hand: the base stays put, Ẍ = −A (Ẇ × R + W × (W × R)), and m Ẍ = G + r.
    A, R = body_to_inertial(theta), P.base_point
    w_dot = a.body_acceleration
    x_ddot = -A @ (np.cross(w_dot, R) + np.cross(w, np.cross(w, R)))
    np.testing.assert_allclose(a.com_acceleration, x_ddot, atol=1e-10)
    np.testing.assert_allclose(a.reaction, P.mass * x_ddot - P.gravity_vector, atol=1e-8)
    # Euler's equation about the centre of mass with the reaction's moment (K 3.22).
    J = np.asarray(P.principal_inertia)
    lhs = J * w_dot
    rhs = -np.cross(w, J * w) + n + skew(R) @ A.T @ a.reaction
    np.testing.assert_allclose(lhs, rhs, atol=1e-9)


def test_reaction_matches_finite_difference_of_the_centre_of_mass():
    """r = m Ẍ − G with Ẍ from the simulated trajectory of X = −A(θ) R (K 3.41)."""
    plant = TorsoPlant(P, formulation="reactions")
    n = np.array([5.0, -2.0, 8.0])
    x0 = np.array([0.2, -0.1, 0.15, 0.3, -0.5, 0.2])
    sol = solve_ivp(lambda t, x: plant.derivative(t, x, n), (0, 0.6), x0, rtol=1e-12, atol=1e-13,
                    dense_output=True, method="DOP853")
    t, h = 0.4, 1e-4
    com = [-body_to_inertial(sol.sol(tt)[:3]) @ P.base_point for tt in (t - h, t, t + h)]
    x_ddot = (com[0] - 2 * com[1] + com[2]) / h**2
    np.testing.assert_allclose(plant.reaction(sol.sol(t), n), P.mass * x_ddot - P.gravity_vector,
                               atol=2e-3)


def test_inertial_moment_input():
    """K 3.10: N = B⁻¹(θ) M; at upright M and N coincide, in general they do not."""
    m = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(body_torque_from_moment(np.zeros(3), m), m)
    theta = np.array([0.3, 0.4, -0.2])
    n = body_torque_from_moment(theta, m)
    np.testing.assert_allclose(rate_matrix(theta) @ n, m, atol=1e-12)


def test_rk4_step_converges_to_solve_ivp():
    plant = TorsoPlant(P)
    n = np.array([20.0, 1.0, -15.0])
    x0 = np.array([0.1, 0.05, -0.1, 0.0, 0.2, 0.0])
    ref = solve_ivp(lambda t, x: plant.derivative(t, x, n), (0, 0.5), x0, rtol=1e-12, atol=1e-13).y[:, -1]
    x = x0.copy()
    for _ in range(500):
        x = plant.step(x, n, 1e-3)
    np.testing.assert_allclose(x, ref, atol=1e-9)


# -- the hard stop θ2 ≥ 0 ------------------------------------------------------------------------
def on_stop_states():
    out = []
    for _ in range(6):
        theta = np.array([RNG.uniform(-0.5, 0.5), 0.0, RNG.uniform(-0.5, 0.5)])
        theta_dot = np.array([RNG.normal(), 0.0, RNG.normal()])
        w = np.linalg.solve(rate_matrix(theta), theta_dot)
        out.append((theta, w, theta_dot, RNG.normal(scale=40.0, size=3)))
    return out


@pytest.mark.parametrize("theta,w,theta_dot,moment", on_stop_states())
def test_stop_torque_and_reduced_equations(theta, w, theta_dot, moment):
    """τ* (b) equals the multiplier of the augmented (a) solve; with it θ̈2 = 0 and θ̈1, θ̈3 are
    K 3.96 and K 3.98. θ̈ from a central difference of θ̇ = B(θ) W along the flow."""
    n = body_torque_from_moment(theta, moment)
    tau = stop_torque_required(theta, w, n, P)
    augmented = solve_with_reactions(theta, w, n, P, stop_active=True)
    assert augmented.stop_torque == pytest.approx(tau, rel=1e-9, abs=1e-9)
    w_dot = eliminated_acceleration(theta, w, n, P, stop_torque=tau)
    np.testing.assert_allclose(augmented.body_acceleration, w_dot, atol=1e-9)
    h = 1e-6
    theta_ddot = (rate_matrix(theta + h * theta_dot) @ (w + h * w_dot)
                  - rate_matrix(theta - h * theta_dot) @ (w - h * w_dot)) / (2 * h)
    assert abs(theta_ddot[1]) < 1e-7
    assert theta_ddot[0] == pytest.approx(reduced_sagittal_acceleration(
        theta[0], theta[2], theta_dot[0], theta_dot[2], moment[0], P), rel=1e-7, abs=1e-7)
    assert theta_ddot[2] == pytest.approx(reduced_coronal_acceleration(
        theta[0], theta[2], theta_dot[0], moment[2], P), rel=1e-7, abs=1e-7)


def test_reduced_equations_by_hand():
    """K 3.96 / 3.98 at a hand-checkable point: θ3 = 0 decouples them."""
    j01, j02, j03 = P.base_inertia
    assert reduced_sagittal_acceleration(0.2, 0.0, 1.0, 2.0, 5.0, P) == pytest.approx(
        (5.0 + P.gravity_moment * np.sin(0.2)) / j01)
    assert reduced_coronal_acceleration(0.2, np.pi / 4, 2.0, 5.0, P) == pytest.approx(
        (-0.5 * (j01 - j02) * 4.0 + 5.0 + P.gravity_moment * np.sin(np.pi / 4) * np.cos(0.2)) / j03)


def test_impact_impulse():
    theta = np.array([0.2, 0.0, 0.3])
    w = np.linalg.solve(rate_matrix(theta), np.array([0.1, -0.4, 0.2]))
    for e in (0.0, 0.5):
        w_plus = stop_impulse(theta, w, P, restitution=e)
        assert (rate_matrix(theta) @ w_plus)[1] == pytest.approx(0.4 * e)
        # The impulse is along J0⁻¹ Bᵀ d: the momentum change J0 ΔW is parallel to Bᵀ d.
        dp = P.base_inertia * (w_plus - w)
        np.testing.assert_allclose(np.cross(dp, rate_matrix(theta).T @ [0, 1, 0]), 0, atol=1e-12)
    np.testing.assert_allclose(stop_impulse(theta, -w, P), -w)   # leaving: no impulse


def pd_with_twist(t, x):
    """Holds θ1, θ3 near 0 (PD on top of gravity) and twists θ2 back and forth (N m, body axes)."""
    theta, w = x[:3], x[3:]
    n = -gravity_moment_about_base(theta, P) - 200.0 * rate_matrix(theta).T @ theta - 10.0 * w
    return n + np.array([0.0, 3.0 * np.sin(2 * np.pi * t / 0.8), 0.0])


def test_unilateral_stop_makes_and_loses_contact():
    plant = TorsoPlant(P, self_rotation_stop=True)
    x0 = np.array([0.1, 0.0, -0.1, 0.0, 0.0, 0.0])
    sim = simulate_with_stop(plant, x0, pd_with_twist, 3.0, sample_dt=0.002)
    assert len(sim.contact_intervals) >= 3 and len(sim.impact_times) >= 3
    assert sim.x[:, 1].min() > -1e-9
    assert np.all(sim.stop_torque >= 0.0) and sim.stop_torque.max() > 1.0
    assert np.all(sim.stop_torque[~sim.in_contact] == 0.0)
    contact_x = sim.x[sim.in_contact]
    assert np.abs(contact_x[:, 1]).max() < 1e-9                     # held on the stop
    unclipped = np.array([plant.stop_torque_unclipped(x, pd_with_twist(t, x))
                          for t, x in zip(sim.t[sim.in_contact], contact_x)])
    assert unclipped.min() > -1e-6                                  # released where τ* = 0
    free = ~sim.in_contact
    assert np.all(sim.x[free, 1] > -1e-12)
    # The fixed-step plant (mode held over each RK4 step, projection after it) follows it.
    x = x0.copy()
    dt = 1e-3
    for k in range(3000):
        x = plant.step(x, pd_with_twist(k * dt, x), dt)
        assert x[1] >= 0.0
    np.testing.assert_allclose(x[:3], sim.x[-1, :3], atol=2e-3)


def test_bouncing_stop_with_restitution():
    plant = TorsoPlant(P, self_rotation_stop=True, restitution=0.6)
    x0 = np.array([0.0, 0.05, 0.0, 0.0, -1.0, 0.0])
    push = np.array([0.0, -2.0, 0.0])                               # θ̈2 = −2 / 0.4 = −5
    sim = simulate_with_stop(plant, x0, lambda t, x: push, 1.0, sample_dt=0.001)
    # Free fall onto the stop by hand: 0.05 − t − 2.5 t² = 0, θ̇2⁻ = −1 − 5 t.
    t_hit = (-1.0 + np.sqrt(1.5)) / 5.0
    assert sim.impact_times[0] == pytest.approx(t_hit, rel=1e-6)
    x_hit = sim.x[np.flatnonzero(sim.t == sim.impact_times[0])[-1]]   # the post-impact state
    assert plant.theta2_rate(x_hit) == pytest.approx(0.6 * (1.0 + 5.0 * t_hit), rel=1e-6)
    # Bounces shrink geometrically, then it rests on the stop pressed by the push.
    assert len(sim.impact_times) > 5
    assert sim.in_contact[-1] and sim.stop_torque[-1] == pytest.approx(2.0, rel=1e-6)
    assert sim.x[:, 1].min() > -1e-9
