"""Fixed-step integration of second-order plants with the input held over the step."""
from __future__ import annotations

from typing import Callable

import numpy as np

Acceleration = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
TimedAcceleration = Callable[[float, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def substeps(dt: float, max_substep: float) -> tuple[int, float]:
    """The plant's sub-steps inside an exchange step of ``dt`` s: n = ⌈dt / max_substep⌉
    equal sub-steps of h = dt / n (n = 1, h = dt exactly, when dt ≤ max_substep).

    Every plant kind integrates its exchange step this way, the input held over all n
    sub-steps (the zero-order hold of :func:`rk4_step`); the 1e-9 guards a ratio that is a
    whole number up to rounding (4 ms / 1 ms gives 4 sub-steps, not 5).
    """
    if max_substep <= 0.0:
        raise ValueError(f"max_substep = {max_substep} must be > 0")
    n = max(1, int(np.ceil(dt / max_substep - 1e-9)))
    return n, dt / n


def rk4_substeps(acceleration: Acceleration, q: np.ndarray, qd: np.ndarray, u: np.ndarray,
                 dt: float, max_substep: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`rk4_step` over ``dt`` in the :func:`substeps` of at most ``max_substep``, u held."""
    n, h = substeps(dt, max_substep)
    for _ in range(n):
        q, qd = rk4_step(acceleration, q, qd, u, h)
    return q, qd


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


def implicit_damper_correction(mass: np.ndarray, damping: np.ndarray, dt: float,
                               q_explicit: np.ndarray, qd_explicit: np.ndarray,
                               qd_start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The step with the input torque evaluated at the step's end velocity (backward Euler on
    a linear damper), from the step taken with it held.

    The input of the step is τ_k − B (q̇_k+1 − q̇_k) instead of τ_k (B = −∂τ/∂q̇, symmetric,
    positive semi-definite: the muscles' joint damping). A torque change δτ held over the step
    changes, to first order in Δt with M frozen at the step's start, q̇_k+1 by Δt M⁻¹ δτ and
    q_k+1 by Δt²/2 M⁻¹ δτ. With Δ_e = q̇_e − q̇_k the change of the step taken with τ_k held
    (q_e, q̇_e) and Δ = q̇_k+1 − q̇_k:

        Δ = Δ_e − Δt M⁻¹ B Δ   →   (M + Δt B) Δ = M Δ_e,
        q̇_k+1 = q̇_k + Δ,   q_k+1 = q_e + (Δt/2)(Δ − Δ_e).

    L-stable in the damper (its modes decay for any Δt) where holding τ_k is stable only for
    Δt λ_max(M⁻¹B) ≲ 2; the correction is O(Δt) for a smooth motion (Δ = O(Δt)), so the
    coupling stays first order, as the held torque is.
    """
    qd_start = np.asarray(qd_start, dtype=np.float64)
    delta_e = np.asarray(qd_explicit) - qd_start
    delta = np.linalg.solve(mass + dt * np.asarray(damping), mass @ delta_e)
    return q_explicit + 0.5 * dt * (delta - delta_e), qd_start + delta
