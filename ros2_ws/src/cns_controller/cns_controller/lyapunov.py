"""Torso feedback laws of K ch. 3: the Lyapunov law (K 3.73-3.81) and the soft constraint (K 3.99).

State as in :mod:`arm_dynamics.torso`: θ (3,) Euler angles, rad; W (3,) body angular velocity,
rad/s. Torques in N m.

Lyapunov law (K 3.73), body axes:
    N = −Bᵀ(θ) K1 θ − K2 W − N_g(θ)
with K1, K2 symmetric positive definite (3, 3) and N_g the weight's moment about the base (the
seed's "RR Aᵀ(θ) G", see :func:`arm_dynamics.torso.gravity_moment_about_base` for its sign).
With V = ½ (θᵀ K1 θ + Wᵀ K2 W) (K 3.74) and K2 = J0 the closed loop has V̇ = −Wᵀ J0 W ≤ 0
(K 3.79): W × J0 W is orthogonal to W and the gravity moment is cancelled exactly. Linearized
about upright (B(0) = I): θ̈ = −J0⁻¹ K1 θ − θ̇, poles s² + s + K1_i/J0_i = 0 →
−0.5 ± i √(K1_i/J0_i − 1/4) (K 3.80-3.81; the seed's printed poles use J0 in slug ft², see
:meth:`arm_dynamics.torso.TorsoParameters.seed_slug_ft2`).

Soft self-rotation constraint (K 3.99, case 2; also the feedback of case 3), seed's axes
(M, K 3.2; body torque N = B⁻¹(θ) M, K 3.10):
    M1 = −K θ̇1 − [S12 + 2 C0 g + 2 C0 G0 sat(θ1 θ̇1)] θ1
    M3 = −K θ̇3 − [S22 + 2 C0 g + 2 C0 G0 sat(θ3 θ̇3)] θ3
    M2 = −K_ψ θ̇2 − S_ψ θ2       (the soft constraint on θ2 itself; its gains are not printed)
sat(x) = 1 if x > 0 else 0. Reading of the garbled K 3.99 (K ch. 3): S12 = 53.24 N m,
S22 = 13.3 N m, K = 2.7 N m s, C0 = 22.6 (printed "0.52 slug-feet = 22.6 N-m"), G0 = 0.9 m/s²
(3.0 ft/s²). The products 2 C0 g and 2 C0 G0 are taken with the printed numbers, g = 9.81:
2 C0 g = 443.4 N m/rad, 2 C0 G0 = 40.7 N m/rad. (Units do not close — C0 = 0.52 slug ft is a
mass moment, 2.31 kg m, and "22.6 N m" is C0·g — but the dimensionally consistent reading,
2 C0 g = 45.2 N m/rad, is weaker than gravity, m g ℓ = 168.9 N m/rad, and the torso falls,
while the printed-number reading is stable and, with the hard stop, presses on it at t = 0 with
τ ≈ 37 N m, lifts off at 0.8 s and touches again at 0.85 s and later, close to K 3.8 case 3.)
K 3.99 prints laws for θ1 and θ3 only (those of the two-angle model of the seed's ref. [28]); the θ2 law is
this project's choice: S_ψ = S12 + 2 C0 g (θ1's position gain without the sat term) and
K_ψ = K. No separate gravity compensation is added (the 2 C0 g term plays that role).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from arm_dynamics.euler import inverse_rate_matrix, rate_matrix
from arm_dynamics.torso import TorsoParameters, gravity_moment_about_base


def _matrix(gain: np.ndarray | float) -> np.ndarray:
    g = np.asarray(gain, dtype=np.float64)
    if g.ndim == 0:
        return g * np.eye(3)
    if g.shape == (3,):
        return np.diag(g)
    if g.shape != (3, 3):
        raise ValueError(f"gain must be a scalar, (3,) diagonal or (3, 3), got {g.shape}")
    return g


# --------------------------------------------------------------------------------------------
# Lyapunov law (K 3.73-3.81)
# --------------------------------------------------------------------------------------------
def lyapunov_feedback(theta: np.ndarray, body_rates: np.ndarray, position_gain: np.ndarray | float,
                      params: TorsoParameters,
                      velocity_gain: Optional[np.ndarray | float] = None) -> np.ndarray:
    """N = −Bᵀ(θ) K1 θ − K2 W − N_g(θ) (K 3.73), body axes, N m, shape (3,).

    Args:
        theta: θ (3,), rad. body_rates: W (3,), rad/s.
        position_gain: K1, N m/rad — scalar, diagonal (3,) or symmetric (3, 3) (K 3.80: 100 I).
        params: the torso, for the gravity moment and (default K2) J0.
        velocity_gain: K2, N m s/rad; default J0 (the choice of K 3.79 that makes V̇ = −Wᵀ J0 W).
    """
    theta = np.asarray(theta, dtype=np.float64)
    w = np.asarray(body_rates, dtype=np.float64)
    k1 = _matrix(position_gain)
    k2 = params.base_inertia_matrix if velocity_gain is None else _matrix(velocity_gain)
    return -rate_matrix(theta).T @ (k1 @ theta) - k2 @ w - gravity_moment_about_base(theta, params)


def lyapunov_function(theta: np.ndarray, body_rates: np.ndarray, position_gain: np.ndarray | float,
                      velocity_gain: np.ndarray | float) -> float:
    """V = ½ (θᵀ K1 θ + Wᵀ K2 W) (K 3.74), J (with K2 = J0)."""
    theta = np.asarray(theta, dtype=np.float64)
    w = np.asarray(body_rates, dtype=np.float64)
    return float(0.5 * (theta @ _matrix(position_gain) @ theta + w @ _matrix(velocity_gain) @ w))


def lyapunov_derivative(body_rates: np.ndarray, params: TorsoParameters) -> float:
    """V̇ = −Wᵀ J0 W (K 3.79), W, valid on the closed loop with K2 = J0."""
    w = np.asarray(body_rates, dtype=np.float64)
    return float(-w @ (params.base_inertia * w))


def linearized_lyapunov_poles(position_gain: np.ndarray | float,
                              base_inertia: np.ndarray) -> np.ndarray:
    """The six closed-loop poles −0.5 ± i √(K1_i/J0_i − 1/4) (K 3.80-3.81), complex (6,).

    Closed form for K2 = J0 and a diagonal K1; order: axis 1 (+, −), axis 2, axis 3.
    """
    k1 = np.diag(_matrix(position_gain))
    j0 = np.asarray(base_inertia, dtype=np.float64)
    root = np.sqrt((k1 / j0 - 0.25).astype(complex))
    return np.ravel(np.column_stack([-0.5 + 1j * root, -0.5 - 1j * root]))


# --------------------------------------------------------------------------------------------
# Soft self-rotation constraint (K 3.99)
# --------------------------------------------------------------------------------------------
def saturation(x: float) -> float:
    """sat(x) of K 3.99: 1 if x > 0 else 0."""
    return 1.0 if x > 0.0 else 0.0


@dataclass(frozen=True)
class SoftConstraintGains:
    """Gains of K 3.99 (see the module doc for the reading of the garbled print).

    Attributes:
        sagittal_stiffness: S12, N m/rad (53.24), θ1 law.
        coronal_stiffness: S22, N m/rad (13.3), θ3 law.
        damping: K, N m s/rad (2.7).
        c0: C0 as printed (22.6; "0.52 slug-feet = 22.6 N-m").
        g0: G0, m/s² (0.9).
        gravity: g in 2 C0 g, m/s² (9.81).
        self_rotation_stiffness: S_ψ, N m/rad, θ2 law (not in K: None → S12 + 2 C0 g).
        self_rotation_damping: K_ψ, N m s/rad (not in K: None → K).
    """

    sagittal_stiffness: float = 53.24
    coronal_stiffness: float = 13.3
    damping: float = 2.7
    c0: float = 22.6
    g0: float = 0.9
    gravity: float = 9.81
    self_rotation_stiffness: Optional[float] = None
    self_rotation_damping: Optional[float] = None

    def position_gain(self, stiffness: float, angle: float, rate: float) -> float:
        """S + 2 C0 g + 2 C0 G0 sat(θ θ̇), N m/rad."""
        return (stiffness + 2.0 * self.c0 * self.gravity
                + 2.0 * self.c0 * self.g0 * saturation(angle * rate))


def soft_constraint_moment(theta: np.ndarray, theta_dot: np.ndarray,
                           gains: SoftConstraintGains = SoftConstraintGains()) -> np.ndarray:
    """M = [M1, M2, M3] (3,), N m, seed's axes (K 3.2), from K 3.99 and the θ2 law.

    Args:
        theta: θ (3,), rad. theta_dot: θ̇ (3,), rad/s (θ̇ = B(θ) W).
    """
    t1, t2, t3 = (float(v) for v in theta)
    d1, d2, d3 = (float(v) for v in theta_dot)
    k = gains.damping
    s_psi = (gains.sagittal_stiffness + 2.0 * gains.c0 * gains.gravity
             if gains.self_rotation_stiffness is None else gains.self_rotation_stiffness)
    k_psi = k if gains.self_rotation_damping is None else gains.self_rotation_damping
    return np.array([
        -k * d1 - gains.position_gain(gains.sagittal_stiffness, t1, d1) * t1,
        -k_psi * d2 - s_psi * t2,
        -k * d3 - gains.position_gain(gains.coronal_stiffness, t3, d3) * t3,
    ])


def soft_constraint_feedback(theta: np.ndarray, body_rates: np.ndarray,
                             gains: SoftConstraintGains = SoftConstraintGains()) -> np.ndarray:
    """Body torque N = B⁻¹(θ) M (K 3.10) of :func:`soft_constraint_moment`, N m, shape (3,)."""
    theta = np.asarray(theta, dtype=np.float64)
    theta_dot = rate_matrix(theta) @ np.asarray(body_rates, dtype=np.float64)
    return inverse_rate_matrix(theta) @ soft_constraint_moment(theta, theta_dot, gains)


__all__ = ["lyapunov_feedback", "lyapunov_function", "lyapunov_derivative",
           "linearized_lyapunov_poles", "saturation", "SoftConstraintGains",
           "soft_constraint_moment", "soft_constraint_feedback"]
