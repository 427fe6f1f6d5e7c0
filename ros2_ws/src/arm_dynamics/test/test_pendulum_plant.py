"""The pendulum plant: K 4.1 with Table 4.1 (the forearm), and several independent joints."""
import numpy as np
import pytest

from arm_dynamics.pendulum import PendulumParameters, PendulumPlant


def _forearm(external_force: float = 0.0) -> PendulumPlant:
    return PendulumPlant(("elbow",), PendulumParameters(), (external_force,))


def test_table_4_1_values_and_gravity_moment():
    p = PendulumParameters()
    assert (p.inertia, p.mass, p.gravity, p.weight_lever_arm) == ((0.2,), (1.85,), 9.8, (0.25,))
    assert p.gravity_moment[0] == pytest.approx(1.85 * 9.8 * 0.25)  # 4.5325 N m


def test_acceleration_is_k_4_1():
    plant = _forearm(external_force=2.0)
    theta, tau = 0.3, -1.5
    expected = (tau + 1.85 * 9.8 * 0.25 * np.sin(theta) - 0.30 * 2.0) / 0.2
    assert plant.acceleration(np.array([theta]), np.zeros(1), np.array([tau]))[0] == pytest.approx(expected)


def test_gravity_extends_and_rk4_matches_the_exact_small_angle_solution():
    plant = _forearm()
    q, qd = np.array([1e-4]), np.zeros(1)
    for _ in range(500):  # 0.5 s, linear regime θ̈ = (mgl/I) θ
        q, qd = plant.step(q, qd, np.zeros(1), 1e-3)
    w = np.sqrt(1.85 * 9.8 * 0.25 / 0.2)
    assert q[0] == pytest.approx(1e-4 * np.cosh(w * 0.5), rel=1e-6)
    assert qd[0] > 0  # the unsupported forearm falls into extension


def test_external_force_resists_extension():
    acc = _forearm(external_force=2.0).acceleration(np.zeros(1), np.zeros(1), np.zeros(1))[0]
    assert acc == pytest.approx(-0.30 * 2.0 / 0.2)


def test_joints_are_independent_links():
    params = PendulumParameters(inertia=(0.2, 0.05), mass=(1.85, 0.5), weight_lever_arm=(0.25, 0.1),
                                external_force_lever_arm=(0.3, 0.2))
    two = PendulumPlant(("shoulder", "elbow"), params, (0.0, 1.0))
    acc = two.acceleration(np.array([0.3, -0.2]), np.zeros(2), np.array([0.1, 0.2]))
    assert acc[0] == pytest.approx((0.1 + 1.85 * 9.8 * 0.25 * np.sin(0.3)) / 0.2)
    assert acc[1] == pytest.approx((0.2 + 0.5 * 9.8 * 0.1 * np.sin(-0.2) - 0.2 * 1.0) / 0.05)


def test_a_per_joint_list_of_the_wrong_length_names_the_parameter():
    with pytest.raises(ValueError, match="inertia"):
        PendulumPlant(("a", "b"), PendulumParameters(), (0.0, 0.0))
