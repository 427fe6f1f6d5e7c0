"""``mean_acceleration_torque``: the torque that makes the CMC's target q̈* the mean
acceleration of the plant's own step (computed_muscle_control module doc, 2).

On a plant whose step is linear in the torque (two damped inertias, I = 1.5e-5 kg m² and
1e-3 kg m², c = 0.01 N m s/rad: the macaque forearm's I/c = 1.5 ms and a slow joint; its exact
step v₁ = v e^(−cΔt/I) + (τ/c)(1 − e^(−cΔt/I))), the torque lands the step's end velocity on
q̇ + Δt q̈* to 1e-9 rad/s at 1 and 5 ms, where the initial-acceleration torque τ₀ = I q̈* + c q̇
misses it by more than 10 % of Δt q̈* on the fast joint.
"""
from __future__ import annotations

import numpy as np
import pytest

from cns_controller.computed_muscle_control import mean_acceleration_torque

INERTIA = np.array([1.5e-5, 1e-3])
DAMPING = 0.01


def _plant(dt):
    def step(q, qd, tau, t):
        decay = np.exp(-DAMPING * dt / INERTIA)
        v1 = qd * decay + (tau / DAMPING) * (1.0 - decay)
        return q + dt * 0.5 * (qd + v1), v1   # q is not used by the test
    return step


@pytest.mark.parametrize("dt", [0.001, 0.005])
def test_the_step_ends_on_the_mean_acceleration_target(dt):
    q, qd, qdd = np.zeros(2), np.array([0.5, -0.2]), np.array([40.0, -3.0])
    tau0 = INERTIA * qdd + DAMPING * qd                  # q̈* at the step's start only
    step = _plant(dt)
    tau = mean_acceleration_torque(step, q, qd, tau0, qdd, dt, 0.0)
    target = qd + dt * qdd
    np.testing.assert_allclose(step(q, qd, tau, 0.0)[1], target, rtol=0, atol=1e-9)
    miss = np.abs(step(q, qd, tau0, 0.0)[1] - target)
    assert miss[0] > 0.1 * dt * abs(qdd[0]), miss
