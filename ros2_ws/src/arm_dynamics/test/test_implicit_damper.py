"""The plant's implicit damper (integrators.implicit_damper_correction) on a unit mass with a
linear damper, M q̈ = −b q̇, torque held from the step's start (τ_k = −b q̇_k):

* with the correction the step is backward Euler's, q̇_k+1 = q̇_k M/(M + Δt b) (to 1e-12);
* Δt b/M = 5: holding τ_k alone grows |q̇| by 4× per step (explicit: 1 − Δt b/M = −4), the
  corrected step decays it (1/6 per step).
"""
from __future__ import annotations

import numpy as np

from arm_dynamics.integrators import implicit_damper_correction, rk4_step


def test_the_corrected_step_is_backward_euler_in_the_damper():
    mass, b, dt = np.array([[2.0]]), 10.0, 1.0
    qd = np.array([1.0])
    q_e, qd_e = rk4_step(lambda q, v, u: u / mass[0, 0], np.zeros(1), qd, -b * qd, dt)
    assert abs(qd_e[0]) == 4.0                               # the explicit hold: 1 − 5 = −4
    q, qd_next = implicit_damper_correction(mass, np.array([[b]]), dt, q_e, qd_e, qd)
    assert qd_next[0] == pytest_approx(1.0 / 6.0)
    # the position follows the same torque change over the step: q_e + Δt/2 (Δ − Δ_e)
    assert q[0] == pytest_approx(q_e[0] + 0.5 * dt * ((qd_next[0] - 1.0) - (qd_e[0] - 1.0)))


def pytest_approx(x):
    import pytest

    return pytest.approx(x, rel=1e-12, abs=1e-12)
