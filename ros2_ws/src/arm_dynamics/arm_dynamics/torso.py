"""The torso as a constrained inverted pendulum on a fixed hip (K ch. 3).

One rigid body, base point fixed at the inertial origin, three rotational degrees of freedom.
State ``x = [θ1, θ2, θ3, W1, W2, W3]`` (shape (6,)): Euler angles θ (rad, see
:mod:`arm_dynamics.euler`) and the body angular velocity W (body axes, rad/s). Inertial axes:
Y up, gravity G = [0, −m g, 0] (K 3.18); body axes: principal, body Y from the base to the
centre of mass. Input: body-axes torque N (N m) — the seed's inertial-axes torques M
(components along the rotation axes, K 3.2) become N = B⁻¹(θ) M (K 3.10,
:func:`body_torque_from_moment`).

Two formulations, which give the same motion (tested):

(a) constraint forces kept (K 3.40-3.57): Euler's equations about the centre of mass
    J Ẇ = −W × J W + N + RR Aᵀ r (K 3.6, 3.13, 3.22) with m Ẍ = G + r (K 3.17) and the base
    held at the origin, X + A R = 0 (K 3.41); the base reaction r (inertial axes, N, force of
    the ground on the torso) is solved from state and input (K 3.57):
    r = [Dᵀ M⁻¹ D]⁻¹ (−A WW² R − Dᵀ M⁻¹ h), D = [I; RR Aᵀ], M = diag(m I, J), h = [G; −f + N].
(b) constraint forces eliminated (K 3.63-3.72): J0 Ẇ = −f0(W) + N_g(θ) + N with
    J0 = J − m RR² = diag(J1 + m ℓ², J2, J3 + m ℓ²) (K 3.68-3.69), f0(W) = W × J0 W (K 3.70) and
    N_g the moment of the weight about the base.

Sign of the gravity term (K 3.67 vs 3.71). With R = [0, −ℓ, 0] the base point seen from the
centre of mass (K 3.15), the elimination K 3.67 correctly gives −RR Aᵀ(θ) G; K 3.71-3.72 print
+RR Aᵀ(θ) G (and K 3.73 cancels it with −RR Aᵀ G). The printed form is right only if "RR" there
is the skew matrix of the centre of mass seen from the base, ρ = −R = [0, ℓ, 0]. This module
uses the physical N_g(θ) = ρ × Aᵀ(θ) G = −skew(R) Aᵀ(θ) G (it is what formulation (a) implies,
and it makes the upright equilibrium unstable, + m g ℓ sin θ in K 3.96/3.98), and the Lyapunov
law (:mod:`cns_controller.lyapunov`) cancels exactly this term.

Hard unilateral stop θ2 ≥ 0 (K 3.82-3.91, K ch. 3): the stop torque τ (N m) enters along
Bᵀ(θ) d, d = [0, 1, 0] (K 3.83) — τ is the generalized force on θ2. In contact it keeps
θ̈2 = dᵀ(Ḃ W + B Ẇ) = 0 (K 3.84-3.87):
    τ* = −[dᵀ B J0⁻¹ Bᵀ d]⁻¹ dᵀ (Ḃ W + B J0⁻¹ rhs),  rhs = −f0 + N_g + N
(K 3.91 prints this with J0 as a scalar). The stop only pushes: in contact τ = τ* while τ* ≥ 0;
τ* < 0 means the body pulls away (contact lost, τ = 0). Arriving at θ2 = 0 with θ̇2 < 0 is an
impact, which the seed does not treat: it is resolved by an impulse along Bᵀd with a coefficient
of restitution e (default 0, a plastic stop: the ellipsoid-in-cavity of K Fig. 3.6 does not
bounce), J0 ΔW = Bᵀd Λ, Λ = −(1 + e) θ̇2 / (dᵀ B J0⁻¹ Bᵀ d). :meth:`TorsoPlant.step` (fixed
step) decides the contact mode at the start of each step and projects onto the stop after it
(the tests check it against an event-driven reference that locates impacts and releases with
solve_ivp events, ``arm_dynamics/test/torso_stop_simulation.py``).

Reduced equations on the stop (K 3.92-3.98), θ2 ≡ 0, with the seed's M (K 3.10):
    (J01 cos²θ3 + J02 sin²θ3) θ̈1 = (J01 − J02) sin 2θ3 θ̇1 θ̇3 + M1 + m g ℓ sin θ1 cos θ3  (K 3.96)
    J03 θ̈3 = −½ (J01 − J02) sin 2θ3 θ̇1² + M3 + m g ℓ sin θ3 cos θ1                        (K 3.98)
(K 3.96 is garbled in the OCR and is re-derived here by projecting on the row orthogonal to
Bᵀd; K 3.98 prints J03 − J02 where the derivation gives J01 − J02 — equal, J01 = J03.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Sequence

import numpy as np

from .euler import (body_to_inertial, cross, inverse_rate_matrix, rate_matrix, rate_matrix_derivative,
                    skew)

#: The stop direction d of K 3.83: θ2 is the constrained coordinate.
STOP_DIRECTION = np.array([0.0, 1.0, 0.0])

#: 1 slug ft² in kg m² (the seed's Table 3.1 gives both units).
SLUG_FT2 = 14.593903 * 0.3048**2

def _read_only(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TorsoParameters:
    """Table 3.1 of K (SI).

    Attributes:
        mass: m, kg (41; the seed's weight is 405 N = 91 lb).
        base_to_com: ℓ, base point (hip) to centre of mass, m (0.42). R = [0, −ℓ, 0] (K 3.15).
        principal_inertia: J1, J2, J3 about the centre of mass, principal body axes, kg m²
            ((2.7, 0.4, 2.7)).
        gravity: g, m/s². 9.81 is used (Table 3.1 gives the weight, 405 N, which is m g with
            g = 9.88; m g = 402.2 N here, 0.7 % less).
    """

    mass: float = 41.0
    base_to_com: float = 0.42
    principal_inertia: tuple[float, float, float] = (2.7, 0.4, 2.7)
    gravity: float = 9.81

    @classmethod
    def from_base_inertia(cls, base_inertia: Sequence[float], mass: float = 41.0,
                          base_to_com: float = 0.42, gravity: float = 9.81) -> "TorsoParameters":
        """Parameters whose moments of inertia about the base are J0 = ``base_inertia`` (kg m²).

        J1 = J01 − m ℓ², J2 = J02, J3 = J03 − m ℓ² (inverse of K 3.68), so that formulations (a)
        and (b) stay consistent. Table 3.1 lists J01 = J03 = 10, J02 = 0.4 (rounded: J1 + m ℓ²
        = 9.93 with the default parameters).
        """
        j01, j02, j03 = (float(v) for v in base_inertia)
        ml2 = mass * base_to_com**2
        if j01 <= ml2 or j03 <= ml2:
            raise ValueError(f"J01, J03 must exceed m l^2 = {ml2:.4g} kg m^2")
        return cls(mass=mass, base_to_com=base_to_com,
                   principal_inertia=(j01 - ml2, j02, j03 - ml2), gravity=gravity)

    @classmethod
    def seed_slug_ft2(cls) -> "TorsoParameters":
        """The base inertias J0 = diag(7.67, 0.299, 7.67) the seed used for its printed poles.

        K's Lyapunov poles (K 3.80-3.81) come out of s² + s + K1/J0 with the slug ft² numbers of
        Table 3.1 (7.67, 0.299) taken as if they were kg m² (K ch. 3, *checked*). This
        constructor reproduces that slip: m, ℓ and g stay SI, only J0 takes those numbers.
        """
        return cls.from_base_inertia((7.67, 0.299, 7.67))

    @classmethod
    def chapter5_tables(cls, gravity_moment: float = 176.1) -> "TorsoParameters":
        """J0 = diag(10, 0.4, 10) and a gravity stiffness of 176.1 N m: K ch. 5's linear model.

        The A matrix of K Table 5.3 (17.082 = (G − K x)/J01) and Tables 5.2/5.3 need a gravity
        stiffness G1 = G3 = 176.1 N m, whereas Table 3.1 gives m g ℓ = 168.9 N m (168.8 with
        g = 9.8). The seed does not say where the 4 % comes from; it is exposed as
        ``gravity_moment`` and realized by an effective g = gravity_moment / (m ℓ) (10.23 m/s²),
        which keeps both formulations consistent. Use it to reproduce the tables only.
        """
        return cls.from_base_inertia((10.0, 0.4, 10.0)).with_gravity_moment(gravity_moment)

    def with_gravity_moment(self, gravity_moment: float) -> "TorsoParameters":
        """A copy whose m g ℓ equals ``gravity_moment`` (N m), by rescaling g (see chapter5_tables)."""
        return replace(self, gravity=float(gravity_moment) / (self.mass * self.base_to_com))

    @cached_property
    def inertia_matrix(self) -> np.ndarray:
        """J (3, 3), kg m², about the centre of mass (K 3.5)."""
        return _read_only(np.diag(np.asarray(self.principal_inertia, dtype=np.float64)))

    @cached_property
    def base_point(self) -> np.ndarray:
        """R (3,), m: the base point in body axes, seen from the centre of mass (K 3.15)."""
        return _read_only(np.array([0.0, -self.base_to_com, 0.0]))

    @cached_property
    def base_inertia(self) -> np.ndarray:
        """Diagonal of J0 = J − m RR² (3,), kg m², about the base (K 3.68-3.69)."""
        rr = skew(self.base_point)
        return _read_only(np.diag(self.inertia_matrix - self.mass * rr @ rr).copy())

    @cached_property
    def base_inertia_matrix(self) -> np.ndarray:
        """J0 (3, 3), kg m²."""
        return _read_only(np.diag(self.base_inertia))

    @cached_property
    def gravity_vector(self) -> np.ndarray:
        """G = [0, −m g, 0] (3,), N, inertial axes (K 3.18)."""
        return _read_only(np.array([0.0, -self.mass * self.gravity, 0.0]))

    @property
    def weight(self) -> float:
        """m g, N."""
        return self.mass * self.gravity

    @property
    def gravity_moment(self) -> float:
        """m g ℓ, N m: the gravity stiffness of the upright torso (G1 = G3 of K 5.10)."""
        return self.mass * self.gravity * self.base_to_com


# --------------------------------------------------------------------------------------------
# Terms of the equations of motion
# --------------------------------------------------------------------------------------------
def gyroscopic_torque(body_rates: np.ndarray, principal_inertia: Sequence[float]) -> np.ndarray:
    """f(W) = W × J W (K 3.8; with J0, f0 of K 3.70), N m, shape (3,), J diagonal."""
    w = np.asarray(body_rates, dtype=np.float64)
    return cross(w, np.asarray(principal_inertia, dtype=np.float64) * w)


def gravity_moment_about_base(theta: np.ndarray, params: TorsoParameters) -> np.ndarray:
    """N_g(θ) = ρ × Aᵀ(θ) G, ρ = −R = [0, ℓ, 0]: the weight's moment about the base, body axes, N m.

    The seed's "RR Aᵀ(θ) G" of K 3.71-3.73 (sign discussed in the module doc). In closed form
    (Aᵀ G = −m g × the second row of A(θ)):
    N_g = m g ℓ [sin θ1 cos θ2, 0, sin θ1 sin θ2 cos θ3 + cos θ1 sin θ3]. Shape (3,).
    """
    t1, t2, t3 = (float(v) for v in theta)
    s1, c1, s2, c2 = math.sin(t1), math.cos(t1), math.sin(t2), math.cos(t2)
    mgl = params.gravity_moment
    return np.array([mgl * s1 * c2, 0.0, mgl * (s1 * s2 * math.cos(t3) + c1 * math.sin(t3))])


def body_torque_from_moment(theta: np.ndarray, moment: np.ndarray) -> np.ndarray:
    """N = B⁻¹(θ) M (K 3.10): the seed's inertial-axes input torques M → body-axes torque (N m)."""
    return inverse_rate_matrix(theta) @ np.asarray(moment, dtype=np.float64)


def _split(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=np.float64)
    if x.shape != (6,):
        raise ValueError(f"torso state must have shape (6,) = [theta(3), W(3)], got {x.shape}")
    return x[:3], x[3:]


# --------------------------------------------------------------------------------------------
# Formulation (a): constraint forces kept (K 3.40-3.57)
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ReactionSolution:
    """Formulation (a) at one instant.

    theta_dot (3,) rad/s; body_acceleration Ẇ (3,) rad/s²; reaction r (3,) N, inertial axes,
    force of the ground on the torso at the base; com_acceleration Ẍ (3,) m/s², inertial;
    stop_torque τ (N m, 0 unless the stop was imposed).
    """

    theta_dot: np.ndarray
    body_acceleration: np.ndarray
    reaction: np.ndarray
    com_acceleration: np.ndarray
    stop_torque: float = 0.0


def solve_with_reactions(theta: np.ndarray, body_rates: np.ndarray, body_torque: np.ndarray,
                         params: TorsoParameters, stop_active: bool = False) -> ReactionSolution:
    """Formulation (a): accelerations and the base reaction r from state and input (K 3.51-3.57).

    Unknowns Ÿ = [Ẍ, Ẇ] (6,) and the multipliers; with M = diag(m I, J), h = [G; −f(W) + N] and
    the constraint rows Dᵀ = [I, −A RR] (acceleration of X + A R = 0, K 3.53),
    r = [Dᵀ M⁻¹ D]⁻¹ (−A WW² R − Dᵀ M⁻¹ h) (K 3.57). With ``stop_active`` the stop θ̈2 = 0 is
    added as a fourth row [0, dᵀ B] with bias −dᵀ Ḃ W, and its multiplier is τ (unclipped).
    """
    theta = np.asarray(theta, dtype=np.float64)
    w = np.asarray(body_rates, dtype=np.float64)
    n_in = np.asarray(body_torque, dtype=np.float64)
    m, R = params.mass, params.base_point
    A = body_to_inertial(theta)
    RR, WW = skew(R), skew(w)
    inv_mass = np.concatenate([np.full(3, 1.0 / m), 1.0 / np.asarray(params.principal_inertia)])
    h = np.concatenate([params.gravity_vector, -gyroscopic_torque(w, params.principal_inertia) + n_in])
    # Constraint Jacobian rows (in Ÿ space) and their right-hand sides.
    rows = [np.hstack([np.eye(3), -A @ RR])]
    bias = [-A @ WW @ WW @ R]
    if stop_active:
        B = rate_matrix(theta)
        B_dot = rate_matrix_derivative(theta, B @ w)
        rows.append(np.hstack([np.zeros(3), STOP_DIRECTION @ B])[None, :])
        bias.append(np.array([-STOP_DIRECTION @ B_dot @ w]))
    C = np.vstack(rows)
    c = np.concatenate(bias)
    CMinv = C * inv_mass
    multipliers = np.linalg.solve(CMinv @ C.T, c - CMinv @ h)
    y_ddot = inv_mass * (h + C.T @ multipliers)
    tau = float(multipliers[3]) if stop_active else 0.0
    return ReactionSolution(theta_dot=rate_matrix(theta) @ w, body_acceleration=y_ddot[3:],
                            reaction=multipliers[:3], com_acceleration=y_ddot[:3],
                            stop_torque=tau)


def base_reaction(theta: np.ndarray, body_rates: np.ndarray, body_torque: np.ndarray,
                  params: TorsoParameters, stop_torque: float = 0.0) -> np.ndarray:
    """r (3,), N, inertial axes: the base reaction of K 3.57 ("indirect measurement").

    ``stop_torque`` is the τ currently applied by the self-rotation stop (it is an internal
    torque of the hip, so it changes r only through the motion it causes).
    """
    tau = float(stop_torque)
    n_total = np.asarray(body_torque, dtype=np.float64)
    if tau != 0.0:
        n_total = n_total + rate_matrix(theta).T @ STOP_DIRECTION * tau
    return solve_with_reactions(theta, body_rates, n_total, params).reaction


# --------------------------------------------------------------------------------------------
# Formulation (b): constraint forces eliminated (K 3.63-3.72) and the stop (K 3.82-3.91)
# --------------------------------------------------------------------------------------------
def eliminated_right_hand_side(theta: np.ndarray, body_rates: np.ndarray,
                               body_torque: np.ndarray, params: TorsoParameters) -> np.ndarray:
    """rhs = −f0(W) + N_g(θ) + N (3,), N m, so that J0 Ẇ = rhs (K 3.72)."""
    return (-gyroscopic_torque(body_rates, params.base_inertia)
            + gravity_moment_about_base(theta, params) + np.asarray(body_torque, dtype=np.float64))


def eliminated_acceleration(theta: np.ndarray, body_rates: np.ndarray, body_torque: np.ndarray,
                            params: TorsoParameters, stop_torque: float = 0.0) -> np.ndarray:
    """Ẇ (3,), rad/s², of K 3.72 (K 3.83 with a stop torque τ along Bᵀ(θ) d)."""
    rhs = eliminated_right_hand_side(theta, body_rates, body_torque, params)
    if stop_torque:
        rhs = rhs + rate_matrix(theta).T @ STOP_DIRECTION * float(stop_torque)
    return rhs / params.base_inertia


def stop_torque_required(theta: np.ndarray, body_rates: np.ndarray, body_torque: np.ndarray,
                         params: TorsoParameters) -> float:
    """τ* (N m) that keeps θ̈2 = 0 (K ch. 3 form of K 3.91), unclipped.

    τ* = −[dᵀ B J0⁻¹ Bᵀ d]⁻¹ dᵀ (Ḃ W + B J0⁻¹ rhs). Positive: the body presses on the stop.
    """
    w = np.asarray(body_rates, dtype=np.float64)
    B = rate_matrix(theta)
    b_row = STOP_DIRECTION @ B                     # dᵀ B (3,)
    B_dot = rate_matrix_derivative(theta, B @ w)
    rhs = eliminated_right_hand_side(theta, w, body_torque, params)
    free_theta2_acc = STOP_DIRECTION @ B_dot @ w + b_row @ (rhs / params.base_inertia)
    return float(-free_theta2_acc / (b_row @ (b_row / params.base_inertia)))


def stop_impulse(theta: np.ndarray, body_rates: np.ndarray, params: TorsoParameters,
                 restitution: float = 0.0) -> np.ndarray:
    """W after an impact on the stop (3,): J0 ΔW = Bᵀ d Λ with θ̇2⁺ = −e θ̇2⁻ (only if θ̇2⁻ < 0)."""
    w = np.asarray(body_rates, dtype=np.float64)
    b_row = STOP_DIRECTION @ rate_matrix(theta)
    theta2_dot = float(b_row @ w)
    if theta2_dot >= 0.0:
        return w.copy()
    impulse = -(1.0 + restitution) * theta2_dot / float(b_row @ (b_row / params.base_inertia))
    return w + b_row / params.base_inertia * impulse


# --------------------------------------------------------------------------------------------
# Reduced equations on the stop (K 3.92-3.98)
# --------------------------------------------------------------------------------------------
def reduced_sagittal_acceleration(theta1: float, theta3: float, theta1_dot: float,
                                  theta3_dot: float, moment1: float,
                                  params: TorsoParameters) -> float:
    """θ̈1 (rad/s²) from K 3.96, valid while θ2 ≡ 0 (on the stop). ``moment1``: M1, N m."""
    j01, j02, _ = params.base_inertia
    c3, s3 = np.cos(theta3), np.sin(theta3)
    return float(((j01 - j02) * np.sin(2 * theta3) * theta1_dot * theta3_dot + moment1
                  + params.gravity_moment * np.sin(theta1) * c3) / (j01 * c3**2 + j02 * s3**2))


def reduced_coronal_acceleration(theta1: float, theta3: float, theta1_dot: float,
                                 moment3: float, params: TorsoParameters) -> float:
    """θ̈3 (rad/s²) from K 3.98, valid while θ2 ≡ 0 (on the stop). ``moment3``: M3, N m."""
    j01, j02, j03 = params.base_inertia
    return float((-0.5 * (j01 - j02) * np.sin(2 * theta3) * theta1_dot**2 + moment3
                  + params.gravity_moment * np.sin(theta3) * np.cos(theta1)) / j03)


# --------------------------------------------------------------------------------------------
# The plant
# --------------------------------------------------------------------------------------------
class TorsoPlant:
    """The torso plant: x = [θ(3), W(3)], input the body-axes torque N (3,), N m.

    Args:
        params: Table 3.1 parameters.
        formulation: "eliminated" (b, K 3.72, default) or "reactions" (a, K 3.57).
        self_rotation_stop: impose the hard unilateral stop θ2 ≥ 0 (K 3.82-3.91).
        restitution: coefficient of restitution of impacts on the stop (0: plastic).
        contact_tolerance: |θ2| (rad) and θ̇2 (rad/s) below which the body counts as resting on
            the stop when the mode is read from the state (:meth:`derivative`).
    """

    joint_names = ("theta1", "theta2", "theta3")

    def __init__(self, params: TorsoParameters = TorsoParameters(),
                 formulation: str = "eliminated", self_rotation_stop: bool = False,
                 restitution: float = 0.0, contact_tolerance: float = 1e-9) -> None:
        if formulation not in ("eliminated", "reactions"):
            raise ValueError("formulation must be 'eliminated' (K 3.72) or 'reactions' (K 3.57)")
        if not 0.0 <= restitution <= 1.0:
            raise ValueError("restitution must be in [0, 1]")
        self.params = params
        self.formulation = formulation
        self.self_rotation_stop = bool(self_rotation_stop)
        self.restitution = float(restitution)
        self.contact_tolerance = float(contact_tolerance)

    # -- single evaluations ------------------------------------------------------------------
    def theta2_rate(self, x: np.ndarray) -> float:
        """θ̇2 = dᵀ B(θ) W, rad/s."""
        theta, w = _split(x)
        return float(STOP_DIRECTION @ rate_matrix(theta) @ w)

    def on_stop(self, x: np.ndarray) -> bool:
        """Resting on (or pressed into) the stop: θ2 ≤ tol and θ̇2 ≤ tol (False without a stop)."""
        if not self.self_rotation_stop:
            return False
        tol = self.contact_tolerance
        return bool(x[1] <= tol and self.theta2_rate(x) <= tol)

    def stop_torque(self, x: np.ndarray, body_torque: np.ndarray) -> float:
        """τ (N m) the stop applies in state x: max(0, τ*) on the stop, 0 elsewhere."""
        if not self.on_stop(x):
            return 0.0
        theta, w = _split(x)
        return max(0.0, stop_torque_required(theta, w, body_torque, self.params))

    def _derivative(self, x: np.ndarray, body_torque: np.ndarray, contact: bool) -> np.ndarray:
        theta, w = _split(x)
        tau = 0.0
        if contact:
            tau = max(0.0, stop_torque_required(theta, w, body_torque, self.params))
        if self.formulation == "eliminated":
            w_dot = eliminated_acceleration(theta, w, body_torque, self.params, tau)
        else:
            n_total = np.asarray(body_torque, dtype=np.float64)
            if tau:
                n_total = n_total + rate_matrix(theta).T @ STOP_DIRECTION * tau
            w_dot = solve_with_reactions(theta, w, n_total, self.params).body_acceleration
        return np.concatenate([rate_matrix(theta) @ w, w_dot])

    def derivative(self, t: float, x: np.ndarray, body_torque: np.ndarray) -> np.ndarray:
        """ẋ = [θ̇, Ẇ] (6,) for the body torque N (3,). Contact mode read from the state."""
        return self._derivative(x, body_torque, self.on_stop(x))

    def reaction(self, x: np.ndarray, body_torque: np.ndarray) -> np.ndarray:
        """Base reaction r (3,), N, inertial axes (K 3.57), including the stop's effect."""
        theta, w = _split(x)
        return base_reaction(theta, w, body_torque, self.params, self.stop_torque(x, body_torque))

    # -- fixed step ----------------------------------------------------------------------------
    def project_onto_stop(self, x: np.ndarray, resting: bool = False) -> np.ndarray:
        """Put a state that reached (or crossed) the stop onto it: θ2 = 0.

        ``resting=False``: an impact — if θ̇2 < 0, the impulse of :func:`stop_impulse` (restitution
        e) is applied. ``resting=True``: the body stays on the stop — the whole θ̇2 (either sign,
        integration drift) is removed by an impulse along Bᵀd.
        """
        x = np.array(x, dtype=np.float64)
        x[1] = 0.0
        theta, w = x[:3], x[3:]
        if resting:
            b_row = STOP_DIRECTION @ rate_matrix(theta)
            x[3:] = w - b_row / self.params.base_inertia * (
                float(b_row @ w) / float(b_row @ (b_row / self.params.base_inertia)))
        else:
            x[3:] = stop_impulse(theta, w, self.params, self.restitution)
        return x

    def step(self, x: np.ndarray, body_torque: np.ndarray, dt: float) -> np.ndarray:
        """Advance x by ``dt`` s: classical RK4 with the body torque held over the step.

        With the stop, the contact mode is decided at the start of the step (on the stop and
        τ* ≥ 0) and held over the four stages; after the step the state is projected onto the
        stop (resting contact: θ2 = θ̇2 = 0; penetration from free flight: θ2 = 0 and an impact).
        """
        x = np.asarray(x, dtype=np.float64)
        u = np.asarray(body_torque, dtype=np.float64)
        contact = self.on_stop(x) and self.stop_torque_unclipped(x, u) >= 0.0
        f = lambda state: self._derivative(state, u, contact)  # noqa: E731
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x_next = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if self.self_rotation_stop:
            if contact and self.stop_torque_unclipped(x_next, u) >= 0.0:
                x_next = self.project_onto_stop(x_next, resting=True)
            elif x_next[1] < 0.0:
                x_next = self.project_onto_stop(x_next)
        return x_next

    def stop_torque_unclipped(self, x: np.ndarray, body_torque: np.ndarray) -> float:
        """τ* (N m) of :func:`stop_torque_required` in state x."""
        theta, w = _split(x)
        return stop_torque_required(theta, w, body_torque, self.params)
