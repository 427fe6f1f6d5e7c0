"""Fixed-step integration of second-order plants with the input held over the step."""
from __future__ import annotations

from typing import Callable

import numpy as np

Acceleration = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
TimedAcceleration = Callable[[float, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def rk4_step(acceleration: Acceleration, q: np.ndarray, qd: np.ndarray, u: np.ndarray,
             dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Classical Runge-Kutta 4 on q̈ = acceleration(q, q̇, u), with u held constant.

    The input (the joint torque of the exchange step) is a zero-order hold: it is what the
    muscle node computed from the state at the start of the step.
    """
    return rk4_step_timed(lambda t, q, qd, u: acceleration(q, qd, u), 0.0, q, qd, u, dt)


def rk4_step_timed(acceleration: TimedAcceleration, t: float, q: np.ndarray, qd: np.ndarray,
                   u: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """RK4 on q̈ = acceleration(t, q, q̇, u) from time t (stages at t, t + dt/2, t + dt), u held."""
    q = np.asarray(q, dtype=np.float64)
    qd = np.asarray(qd, dtype=np.float64)
    th = t + 0.5 * dt
    k1q, k1v = qd, acceleration(t, q, qd, u)
    k2q, k2v = qd + 0.5 * dt * k1v, acceleration(th, q + 0.5 * dt * k1q, qd + 0.5 * dt * k1v, u)
    k3q, k3v = qd + 0.5 * dt * k2v, acceleration(th, q + 0.5 * dt * k2q, qd + 0.5 * dt * k2v, u)
    k4q, k4v = qd + dt * k3v, acceleration(t + dt, q + dt * k3q, qd + dt * k3v, u)
    q_next = q + dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q)
    qd_next = qd + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return q_next, qd_next
