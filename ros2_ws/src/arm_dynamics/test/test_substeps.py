"""Every plant kind sub-steps its exchange step the same way (integrators.substeps):
⌈step_size / max_substep⌉ equal RK4 sub-steps with the input held."""
import numpy as np
import pytest

from arm_dynamics.integrators import rk4_step, substeps
from arm_dynamics.pendulum import PendulumPlant
from arm_dynamics.plants import MAX_SUBSTEP, PENDULUM, TORSO
from arm_dynamics.torso import TorsoPlant
from arm_dynamics.torso_joints import TorsoJointPlant


@pytest.mark.parametrize("dt, h, n", [(0.001, 0.001, 1), (0.0005, 0.001, 1), (0.004, 0.001, 4),
                                      (0.005, 0.001, 5), (0.0025, 0.001, 3), (0.003, 0.003, 1)])
def test_substeps_are_equal_and_at_most_max_substep(dt, h, n):
    count, size = substeps(dt, h)
    assert count == n and size <= h * (1 + 1e-12) and count * size == pytest.approx(dt, abs=1e-15)


def test_substeps_refuse_a_non_positive_max_substep():
    with pytest.raises(ValueError, match="max_substep = 0.0 must be > 0"):
        substeps(0.001, 0.0)
    with pytest.raises(ValueError, match="parameter 'max_substep' = -1.0 must be > 0"):
        PendulumPlant(("elbow",), max_substep=-1.0)


def test_every_plant_kind_has_the_same_max_substep_parameter():
    assert PENDULUM.parameters["max_substep"] is MAX_SUBSTEP
    assert TORSO.parameters["max_substep"] is MAX_SUBSTEP


def test_pendulum_one_substep_is_the_plain_rk4_step_and_four_are_four_of_them():
    plant = PendulumPlant(("elbow",), max_substep=0.001)
    q, qd, tau = np.array([0.3]), np.array([-0.4]), np.array([1.5])
    single = rk4_step(plant.acceleration, q, qd, tau, 0.001)
    np.testing.assert_array_equal(np.concatenate(plant.step(q, qd, tau, 0.001)),
                                  np.concatenate(single))
    a, b = q, qd
    for _ in range(4):
        a, b = rk4_step(plant.acceleration, a, b, tau, 0.001)
    np.testing.assert_array_equal(np.concatenate(plant.step(q, qd, tau, 0.004)),
                                  np.concatenate((a, b)))


def _pendulum_error(max_substep: float) -> float:
    """|θ − θ_fine| after 1 s of exchange steps of 20 ms, the torque held over each."""
    plant = PendulumPlant(("elbow",), max_substep=max_substep)
    fine = PendulumPlant(("elbow",), max_substep=1e-4)
    q = qd = np.array([0.0])
    qf = qdf = np.array([0.0])
    for k in range(50):
        tau = np.array([2.0 * np.cos(3.0 * k * 0.02)])
        q, qd = plant.step(q, qd, tau, 0.02)
        qf, qdf = fine.step(qf, qdf, tau, 0.02)
    return float(abs(q[0] - qf[0]))


def test_pendulum_substeps_converge_to_the_held_torque_solution():
    assert _pendulum_error(0.001) < 1e-3 * _pendulum_error(0.02)


def test_torso_substeps_are_torso_plant_steps_with_the_stop_handled_in_each():
    torso = TorsoPlant(self_rotation_stop=True)
    plant = TorsoJointPlant(torso, max_substep=0.001)
    q, qd, n = np.array([-0.25, 0.0, 0.3]), np.zeros(3), np.array([5.0, -30.0, 2.0])
    x0 = plant.state(q, qd)
    x = x0
    for _ in range(4):
        x = torso.step(x, n, 0.001)
    got_q, _ = plant.step(q, qd, n, 0.004)
    np.testing.assert_array_equal(got_q, x[:3])
    assert got_q[1] >= 0.0                                  # on the stop after every sub-step
    one_q, _ = TorsoJointPlant(torso, max_substep=0.004).step(q, qd, n, 0.004)
    np.testing.assert_array_equal(one_q, torso.step(x0, n, 0.004)[:3])
