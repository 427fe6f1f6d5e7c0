"""Two interconnected rigid bodies with the elbow or knee constraint (K 3.2.2-3.2.3, 3.3.2).

Body 1 is pinned at the inertial origin by its point K1 and carries body 2 at its point L1;
body 2 hangs on L1 by its point K2 (K Fig. 3.2). K1, L1 in body-1 axes and K2 in body-2 axes
are positions relative to the body's centre of mass, m. Each body i has Euler angles θi (rad),
body angular velocity Wi (rad/s), centre of mass Xi and velocity Vi (inertial, m and m/s), and
the rotation Ai = A(θi) of :mod:`arm_dynamics.euler`.

Equations (K 3.29, with the body-axes torques Ni = Bi⁻¹(θi) Mi of K 3.10 as inputs):
    J1 Ẇ1 = −f1(W1) + KK1 A1ᵀ r1 − LL1 A1ᵀ r2 + N1,   m1 V̇1 = G1 + r1 − r2
    J2 Ẇ2 = −f2(W2) + KK2 A2ᵀ r2 + N2,                m2 V̇2 = G2 + r2
r1 (inertial, N) acts on body 1 at the origin, r2 on body 2 at the joint (−r2 on body 1).
Holonomic constraints (K 3.58) X1 + A1 K1 = 0, X2 + A2 K2 − X1 − A1 L1 = 0, twice
differentiated, S Ẏ = T (K 3.60-3.61), Y = [V1, W1, V2, W2] (12,):
    S = [[ I, −A1 KK1, 0, 0], [−I, A1 LL1, I, −A2 KK2]]
    T = [−A1 WW1² K1, −A2 WW2² K2 + A1 WW1² L1]
and r = [S m′⁻¹ Sᵀ]⁻¹ (T − S m′⁻¹ h) (K 3.62), m′ = diag(m1 I, J1, m2 I, J2),
h = [G1, −f1 + N1, G2, −f2 + N2]. (K 3.60 prints −A1 LL1 in the second row; the derivation, and
the seed's own remark h4 = Sᵀ, give +A1 LL1.)

Nonholonomic constraints (K 3.31-3.39): H(Z) Y = 0 with H = [0, 0, 0, Rᵀ A1ᵀ A2] — body 2's
angular velocity has no component along the axes Rᵀ fixed in body 1:
    elbow: Rᵀ = [0 0 1] (no rotation about Z1; one torque a, K 3.33);
    knee:  Rᵀ = [[0 1 0], [0 0 1]] (rotation only about X1; two torques, K 3.34).
The constraint torques enter as Hᵀ a (K 3.36-3.39), i.e. A2ᵀ A1 R a on body 2 only. This is
the seed's form: it constrains body 2's *absolute* angular velocity. ``relative=True`` instead
constrains the relative one, Rᵀ (A1ᵀ A2 W2 − W1) = 0, with equal and opposite torques on body 1
(a real joint); both are exact for a body 1 that does not turn about those axes.
Differentiated: H Ẏ = Rᵀ (W1 × A1ᵀ A2 W2). All multipliers are solved together:
[r1, r2, a] = [C m′⁻¹ Cᵀ]⁻¹ (c − C m′⁻¹ h), C = [S; H], c = [T; Rᵀ (W1 × A1ᵀ A2 W2)].

State x = [θ1, θ2, W1, W2] (12,): the positions and velocities follow from the holonomic
constraints (:func:`link_positions`, :func:`link_velocities`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import numpy as np

from .euler import body_to_inertial, cross, rate_matrix, skew

#: Rᵀ rows of the nonholonomic constraints of K 3.33 (elbow) and K 3.34 (knee).
CONSTRAINT_AXES = {
    "none": np.zeros((0, 3)),
    "elbow": np.array([[0.0, 0.0, 1.0]]),
    "knee": np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
}


@dataclass(frozen=True)
class LinkParameters:
    """One rigid body of the chain.

    Attributes:
        mass: kg. principal_inertia: about the centre of mass, principal body axes, kg m².
        proximal_point: K (3,), body axes, m, the point pinned to the parent (or the origin).
        distal_point: L (3,), body axes, m, where the child hangs (body 1 only).
    """

    mass: float
    principal_inertia: tuple[float, float, float]
    proximal_point: tuple[float, float, float]
    distal_point: tuple[float, float, float] = (0.0, 0.0, 0.0)


def _default_upper_arm() -> LinkParameters:
    # Not in K (no numbers for the two-link model): a human upper arm, 2.0 kg, 0.30 m long,
    # centre of mass mid-length, slender-rod inertias.
    return LinkParameters(2.0, (0.015, 0.002, 0.015), (0.0, -0.15, 0.0), (0.0, 0.15, 0.0))


def _default_forearm() -> LinkParameters:
    # Not in K: forearm and hand, 1.5 kg, 0.30 m, centre of mass mid-length.
    return LinkParameters(1.5, (0.011, 0.0015, 0.011), (0.0, -0.15, 0.0))


@dataclass(frozen=True)
class TwoLinkParameters:
    """The chain: link1 pinned at the origin, link2 on link1's distal point; g in m/s²."""

    link1: LinkParameters = field(default_factory=_default_upper_arm)
    link2: LinkParameters = field(default_factory=_default_forearm)
    gravity: float = 9.81


@dataclass(frozen=True)
class TwoLinkSolution:
    """Accelerations and constraint forces at one instant.

    theta_dot (6,) [θ̇1, θ̇2] rad/s; body_acceleration (6,) [Ẇ1, Ẇ2] rad/s²;
    com_acceleration (6,) [V̇1, V̇2] m/s²; base_reaction r1 (3,) N and joint_reaction r2 (3,) N,
    inertial; constraint_torque a (0, 1 or 2,) N m.
    """

    theta_dot: np.ndarray
    body_acceleration: np.ndarray
    com_acceleration: np.ndarray
    base_reaction: np.ndarray
    joint_reaction: np.ndarray
    constraint_torque: np.ndarray


def _split(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=np.float64)
    if x.shape != (12,):
        raise ValueError(f"two-link state must have shape (12,) = [θ1, θ2, W1, W2], got {x.shape}")
    return x[0:3], x[3:6], x[6:9], x[9:12]


def link_positions(x: np.ndarray, params: TwoLinkParameters) -> tuple[np.ndarray, np.ndarray]:
    """Centres of mass X1, X2 (3,) each, inertial, m (from K 3.58)."""
    t1, t2, _, _ = _split(x)
    A1, A2 = body_to_inertial(t1), body_to_inertial(t2)
    l1, l2 = params.link1, params.link2
    x1 = -A1 @ np.asarray(l1.proximal_point)
    x2 = x1 + A1 @ np.asarray(l1.distal_point) - A2 @ np.asarray(l2.proximal_point)
    return x1, x2


def link_velocities(x: np.ndarray, params: TwoLinkParameters) -> tuple[np.ndarray, np.ndarray]:
    """V1, V2 (3,) each, inertial, m/s: d/dt (A K) = −A KK W (K 3.59)."""
    t1, t2, w1, w2 = _split(x)
    A1, A2 = body_to_inertial(t1), body_to_inertial(t2)
    l1, l2 = params.link1, params.link2
    v1 = A1 @ cross(l1.proximal_point, w1)
    v2 = v1 - A1 @ cross(l1.distal_point, w1) + A2 @ cross(l2.proximal_point, w2)
    return v1, v2


def forbidden_rate(x: np.ndarray, constraint: str = "elbow", relative: bool = False) -> np.ndarray:
    """Rᵀ A1ᵀ A2 W2 (− Rᵀ W1 if relative), rad/s: the rotation the constraint forbids (0, 1 or 2,)."""
    t1, t2, w1, w2 = _split(x)
    axes = CONSTRAINT_AXES[constraint]
    omega2_in_1 = body_to_inertial(t1).T @ body_to_inertial(t2) @ w2
    return axes @ (omega2_in_1 - w1) if relative else axes @ omega2_in_1


def solve_two_link(x: np.ndarray, body_torques: np.ndarray, params: TwoLinkParameters,
                   constraint: str = "none", relative: bool = False) -> TwoLinkSolution:
    """Accelerations and all constraint forces from state and input (K 3.60-3.62, 3.38-3.39).

    Args:
        x: [θ1, θ2, W1, W2] (12,). body_torques: [N1, N2] (6,), N m, each in its body's axes.
        constraint: "none", "elbow" (K 3.33) or "knee" (K 3.34). relative: see module doc.
    """
    t1, t2, w1, w2 = _split(x)
    n = np.asarray(body_torques, dtype=np.float64)
    l1, l2 = params.link1, params.link2
    A1, A2 = body_to_inertial(t1), body_to_inertial(t2)
    K1, L1, K2 = (np.asarray(v, dtype=np.float64) for v in
                  (l1.proximal_point, l1.distal_point, l2.proximal_point))
    KK1, LL1, KK2 = skew(K1), skew(L1), skew(K2)
    WW1, WW2 = skew(w1), skew(w2)
    j1, j2 = np.asarray(l1.principal_inertia), np.asarray(l2.principal_inertia)
    inv_mass = np.concatenate([np.full(3, 1.0 / l1.mass), 1.0 / j1, np.full(3, 1.0 / l2.mass), 1.0 / j2])
    g1 = np.array([0.0, -l1.mass * params.gravity, 0.0])
    g2 = np.array([0.0, -l2.mass * params.gravity, 0.0])
    h = np.concatenate([g1, -cross(w1, j1 * w1) + n[:3], g2, -cross(w2, j2 * w2) + n[3:]])
    eye, zero = np.eye(3), np.zeros((3, 3))
    S = np.block([[eye, -A1 @ KK1, zero, zero], [-eye, A1 @ LL1, eye, -A2 @ KK2]])
    T = np.concatenate([-A1 @ WW1 @ WW1 @ K1, -A2 @ WW2 @ WW2 @ K2 + A1 @ WW1 @ WW1 @ L1])
    axes = CONSTRAINT_AXES[constraint]
    k = axes.shape[0]
    H = np.zeros((k, 12))
    H[:, 9:12] = axes @ A1.T @ A2
    if relative:
        H[:, 3:6] = -axes
    h_bias = axes @ cross(w1, A1.T @ A2 @ w2)
    C = np.vstack([S, H])
    c = np.concatenate([T, h_bias])
    CMinv = C * inv_mass
    multipliers = np.linalg.solve(CMinv @ C.T, c - CMinv @ h)
    y_dot = inv_mass * (h + C.T @ multipliers)
    theta_dot = np.concatenate([rate_matrix(t1) @ w1, rate_matrix(t2) @ w2])
    return TwoLinkSolution(theta_dot=theta_dot,
                           body_acceleration=np.concatenate([y_dot[3:6], y_dot[9:12]]),
                           com_acceleration=np.concatenate([y_dot[0:3], y_dot[6:9]]),
                           base_reaction=multipliers[0:3], joint_reaction=multipliers[3:6],
                           constraint_torque=multipliers[6:])


class TwoLinkChain:
    """The chain as a plant: x = [θ1, θ2, W1, W2] (12,), input [N1, N2] (6,) body torques, N m."""

    def __init__(self, params: TwoLinkParameters = TwoLinkParameters(), constraint: str = "elbow",
                 relative: bool = False) -> None:
        if constraint not in CONSTRAINT_AXES:
            raise ValueError(f"constraint must be one of {sorted(CONSTRAINT_AXES)}")
        self.params = params
        self.constraint = constraint
        self.relative = relative

    def solve(self, x: np.ndarray, body_torques: np.ndarray) -> TwoLinkSolution:
        """Accelerations, reactions r1, r2 and the constraint torque(s) at x."""
        return solve_two_link(x, body_torques, self.params, self.constraint, self.relative)

    def derivative(self, t: float, x: np.ndarray, body_torques: np.ndarray) -> np.ndarray:
        """ẋ = [θ̇1, θ̇2, Ẇ1, Ẇ2] (12,)."""
        sol = self.solve(x, body_torques)
        return np.concatenate([sol.theta_dot, sol.body_acceleration])

    def forbidden_rate(self, x: np.ndarray) -> np.ndarray:
        """The constrained angular-velocity components (should stay 0), rad/s."""
        return forbidden_rate(x, self.constraint, self.relative)

    def energy(self, x: np.ndarray) -> float:
        """Kinetic + gravitational potential energy, J (conserved without inputs)."""
        _, _, w1, w2 = _split(x)
        x1, x2 = link_positions(x, self.params)
        v1, v2 = link_velocities(x, self.params)
        l1, l2 = self.params.link1, self.params.link2
        kinetic = 0.5 * (l1.mass * v1 @ v1 + w1 @ (np.asarray(l1.principal_inertia) * w1)
                         + l2.mass * v2 @ v2 + w2 @ (np.asarray(l2.principal_inertia) * w2))
        return float(kinetic + self.params.gravity * (l1.mass * x1[1] + l2.mass * x2[1]))
