"""Two-link chain (K 3.29-3.39, 3.58-3.62): reactions of both links, elbow and knee constraints."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from arm_dynamics.euler import body_to_inertial
from arm_dynamics.two_link import (CONSTRAINT_AXES, LinkParameters, TwoLinkChain, TwoLinkParameters,
                                   link_positions, link_velocities)

P = TwoLinkParameters()
G = P.gravity


def consistent_state(constraint, relative=False, seed=0):
    """A generic state whose W2 satisfies the constraint (projected)."""
    rng = np.random.default_rng(seed)
    x = np.zeros(12)
    x[0:3] = [0.3, 0.2, 2.8]          # upper arm hanging, tilted
    x[3:6] = [0.1, -0.2, 2.5]
    x[6:9] = rng.normal(scale=0.5, size=3)
    w2 = rng.normal(size=3)
    axes = CONSTRAINT_AXES[constraint]
    if axes.shape[0]:
        m = axes @ body_to_inertial(x[0:3]).T @ body_to_inertial(x[3:6])
        target = axes @ x[6:9] if relative else np.zeros(axes.shape[0])
        w2 = w2 - np.linalg.pinv(m) @ (m @ w2 - target)
    x[9:12] = w2
    return x


@pytest.mark.parametrize("angle", [0.0, np.pi])
def test_static_reactions_by_hand(angle):
    """Both links aligned vertically at rest (upright: angle 0, hanging: π about Z):
    r1 carries both weights, r2 the second one, whatever the orientation."""
    chain = TwoLinkChain(P, "none")
    x = np.zeros(12)
    x[2] = x[5] = angle
    sol = chain.solve(x, np.zeros(6))
    m1, m2 = P.link1.mass, P.link2.mass
    np.testing.assert_allclose(sol.base_reaction, [0, (m1 + m2) * G, 0], atol=1e-10)
    np.testing.assert_allclose(sol.joint_reaction, [0, m2 * G, 0], atol=1e-10)
    np.testing.assert_allclose(sol.body_acceleration, 0, atol=1e-10)


def test_positions_satisfy_the_holonomic_constraints():
    x = consistent_state("none")
    x1, x2 = link_positions(x, P)
    A1, A2 = body_to_inertial(x[0:3]), body_to_inertial(x[3:6])
    np.testing.assert_allclose(x1 + A1 @ P.link1.proximal_point, 0, atol=1e-15)      # K 3.58
    np.testing.assert_allclose(x2 + A2 @ P.link2.proximal_point, x1 + A1 @ P.link1.distal_point,
                               atol=1e-15)


@pytest.mark.parametrize("constraint", ["none", "elbow", "knee"])
def test_reactions_match_newton_on_the_simulated_motion(constraint):
    """r2 = m2 Ẍ2 − G2 and r1 = m1 Ẍ1 − G1 + r2 with Ẍ from finite differences of the centres
    of mass along the simulated trajectory (independent of the multiplier solve)."""
    chain = TwoLinkChain(P, constraint)
    x0 = consistent_state(constraint)
    n = np.array([0.3, -0.2, 0.5, 0.1, 0.2, -0.3])
    sol = solve_ivp(lambda t, x: chain.derivative(t, x, n), (0, 0.21), x0, rtol=1e-12, atol=1e-14,
                    dense_output=True, method="DOP853")
    t, h = 0.2, 2e-4
    pos = [link_positions(sol.sol(tt), P) for tt in (t - h, t, t + h)]
    acc1 = (pos[0][0] - 2 * pos[1][0] + pos[2][0]) / h**2
    acc2 = (pos[0][1] - 2 * pos[1][1] + pos[2][1]) / h**2
    s = chain.solve(sol.sol(t), n)
    g1 = np.array([0, -P.link1.mass * G, 0])
    g2 = np.array([0, -P.link2.mass * G, 0])
    np.testing.assert_allclose(s.joint_reaction, P.link2.mass * acc2 - g2, rtol=1e-4, atol=1e-3)
    np.testing.assert_allclose(s.base_reaction, P.link1.mass * acc1 - g1 + s.joint_reaction,
                               rtol=1e-4, atol=1e-3)
    # The velocities are the derivatives of the positions.
    v = link_velocities(sol.sol(t), P)
    np.testing.assert_allclose(v[0], (pos[2][0] - pos[0][0]) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(v[1], (pos[2][1] - pos[0][1]) / (2 * h), atol=1e-5)


@pytest.mark.parametrize("constraint,relative", [("none", False), ("elbow", False), ("knee", False),
                                                 ("elbow", True)])
def test_energy_is_conserved_and_the_forbidden_rotation_stays_zero(constraint, relative):
    chain = TwoLinkChain(P, constraint, relative)
    x0 = consistent_state(constraint, relative, seed=1)
    sol = solve_ivp(lambda t, x: chain.derivative(t, x, np.zeros(6)), (0, 1.0), x0, rtol=1e-11,
                    atol=1e-12, method="DOP853")
    energy = np.array([chain.energy(x) for x in sol.y.T])
    assert np.ptp(energy) < 1e-7 * max(1.0, abs(energy[0]))
    if constraint != "none":
        forbidden = np.array([chain.forbidden_rate(x) for x in sol.y.T])
        assert np.abs(forbidden).max() < 1e-7


@pytest.mark.parametrize("constraint", ["elbow", "knee"])
def test_constraint_torque_cancels_a_forbidden_twist(constraint):
    """A torque on body 2 about body 1's Z axis would spin it there; the constraint torque
    keeps that rotation at zero, and without the constraint it grows."""
    x0 = consistent_state(constraint, seed=2)
    z1_in_2 = body_to_inertial(x0[3:6]).T @ body_to_inertial(x0[0:3]) @ [0, 0, 1]
    n = np.concatenate([np.zeros(3), 0.5 * z1_in_2])
    chain = TwoLinkChain(P, constraint)
    sol = solve_ivp(lambda t, x: chain.derivative(t, x, n), (0, 0.5), x0, rtol=1e-11, atol=1e-12,
                    method="DOP853")
    forbidden = np.array([chain.forbidden_rate(x) for x in sol.y.T])
    assert np.abs(forbidden).max() < 1e-7
    a0 = chain.solve(x0, n).constraint_torque
    assert a0.shape == (CONSTRAINT_AXES[constraint].shape[0],)
    assert np.abs(a0).max() > 0.1
    free = TwoLinkChain(P, "none")
    sol_free = solve_ivp(lambda t, x: free.derivative(t, x, n), (0, 0.5), x0, rtol=1e-10, atol=1e-12)
    assert np.abs(chain.forbidden_rate(sol_free.y[:, -1])).max() > 0.1


def test_knee_allows_rotation_about_x1_only():
    """With body 1 at rest and the knee constraint, body 2's angular velocity stays parallel
    to body 1's X axis (Q = [1, 0, 0], K 3.34)."""
    params = TwoLinkParameters(link1=LinkParameters(5.0, (0.1, 0.02, 0.1), (0, -0.2, 0), (0, 0.2, 0)))
    chain = TwoLinkChain(params, "knee")
    x0 = np.zeros(12)
    x0[3:6] = [0.4, 0.0, 0.0]
    x0[9:12] = [1.5, 0.0, 0.0]
    sol = solve_ivp(lambda t, x: chain.derivative(t, x, np.zeros(6)), (0, 0.4), x0, rtol=1e-11,
                    atol=1e-12)
    for x in sol.y.T:
        omega2 = body_to_inertial(x[3:6]) @ x[9:12]
        x1_axis = body_to_inertial(x[0:3]) @ [1, 0, 0]
        np.testing.assert_allclose(np.cross(omega2, x1_axis), 0, atol=1e-7)
