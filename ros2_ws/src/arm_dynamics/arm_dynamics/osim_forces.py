"""Generalized forces of an OpenSim model's non-muscle forces (pure functions, ROS-free).

:func:`coordinate_limit_force`: OpenSim 4.6's ``CoordinateLimitForce`` (``CoordinateLimitForce.cpp``,
``calcLimitForce``), read by :func:`arm_dynamics.osim.read_forces`. With w = π/180 for a
rotational coordinate (the file's limits, transition, stiffnesses and damping are per degree),
else 1, q_up = w·upper_limit, q_low = w·lower_limit, K_up = upper_stiffness/w,
K_low = lower_stiffness/w, c = damping/w, Δ = w·transition and Simbody's smooth step
S(t) = t³(10 − 15t + 6t²) (``SimTK::Function::Step``, 0 for t ≤ 0, 1 for t ≥ 1):

    s_up(q)  = S((q − q_up)/Δ),     s_low(q) = S((q_low − q)/Δ),
    τ(q, q̇)  = −K_up s_up (q − q_up) + K_low s_low (q_low − q) − c (s_up + s_low) q̇,

in N m (rotational, q in rad, q̇ in rad/s) or N (translational, m, m/s). OpenSim writes the
damping factor as K_up(q)/K_up + K_low(q)/K_low, which is s_up + s_low (NaN in OpenSim if a
stiffness is 0; here the step, so a zero stiffness still damps). Vectorized over (q, q̇).
"""
from __future__ import annotations

import numpy as np

from .osim import CoordinateLimitForce


def smooth_step(t: np.ndarray) -> np.ndarray:
    """Simbody's C² step t³(10 − 15t + 6t²) of t clamped to [0, 1]."""
    t = np.clip(np.asarray(t, dtype=float), 0.0, 1.0)
    return t * t * t * (10.0 + t * (-15.0 + 6.0 * t))


def coordinate_limit_force(force: CoordinateLimitForce, q: np.ndarray, qdot: np.ndarray,
                           rotational: bool = True) -> np.ndarray:
    """τ(q, q̇) of ``force`` on its coordinate (module doc): N m for a ``rotational``
    coordinate (q rad, q̇ rad/s), N for a translational one (m, m/s); any broadcasting shape."""
    w = np.pi / 180.0 if rotational else 1.0
    q = np.asarray(q, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    q_up, q_low = w * force.upper_limit, w * force.lower_limit
    k_up, k_low, c = force.upper_stiffness / w, force.lower_stiffness / w, force.damping / w
    width = w * force.transition
    s_up = smooth_step((q - q_up) / width)
    s_low = smooth_step((q_low - q) / width)
    return -k_up * s_up * (q - q_up) + k_low * s_low * (q_low - q) - c * (s_up + s_low) * qdot


def coordinate_limit_force_potential(force: CoordinateLimitForce, q: np.ndarray,
                                     rotational: bool = True) -> np.ndarray:
    """The limit spring's potential energy (J), OpenSim's ``computePotentialEnergy``: with δ the
    penetration past the limit hit and K its stiffness, K δ² x³(2 − 2.5x + 6x²/7) for
    x = δ/Δ < 1, K(δ²/2 − Δ²/7) beyond the transition; 0 between the limits."""
    w = np.pi / 180.0 if rotational else 1.0
    q = np.asarray(q, dtype=float)
    q_up, q_low = w * force.upper_limit, w * force.lower_limit
    width = w * force.transition
    up, low = q > q_up, q < q_low
    k = np.where(up, force.upper_stiffness / w, np.where(low, force.lower_stiffness / w, 0.0))
    delta = np.where(up, q - q_up, np.where(low, q_low - q, 0.0))
    x = delta / width
    inside = k * x ** 3 * (2.0 - 2.5 * x + (6.0 / 7.0) * x * x) * delta * delta
    beyond = k * (-(2.0 / 14.0) * width * width + 0.5 * delta * delta)
    return np.where(delta >= width, beyond, inside)
