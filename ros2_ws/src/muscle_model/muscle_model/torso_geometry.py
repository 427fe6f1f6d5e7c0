"""Geometry of the six torso muscles of K ch. 5 (Table 5.4, K 5.1-5.2, 5.7).

Straight-line muscles with point attachments: origin o_i fixed in inertial axes (pelvis),
insertion p_i fixed in body axes (torso); both in m. Axes as in :mod:`arm_dynamics.torso`:
Y up, front (rectus abdominis) at +Z, subject's right at −X; Euler angles θ (rad) with
A(θ) = A1(θ1) A2(θ2) A3(θ3) (:mod:`arm_dynamics.euler`): +θ1 bends forward (flexion, toward
+Z), +θ2 turns toward the right about the long axis, +θ3 bends to the right (toward −X).

Muscle order (Table 5.4, used by every array of shape (…, 6)):
    0 rectus_abdominis, 1 sacrospinalis, 2 right_lateral_flexor, 3 left_lateral_flexor,
    4 right_transverse, 5 left_transverse.
Pairs: sagittal θ1 (rectus / sacrospinalis), transversal θ2 (right / left transverse),
coronal θ3 (right / left lateral flexor). The first muscle of each pair in K 5.7 — rectus,
right transverse, right lateral flexor — is the *agonist* of +θj: its force gives +Mj and it
shortens as θj grows (tested against ∂L/∂θ).

Table 5.4 oddities (kept, documented): the transverse muscles' resting length is printed as
0.28 m, but their attachments are 0.14 √2 = 0.198 m apart at upright (K Fig. 5.29 plots
≈0.194-0.202 m, i.e. the seed computed the geometric length); the OCR drops decimal points
("(0, 33, .14)", "(-14, .20, 0)"), read as 0.33 and −0.14. K 5.3's text puts the rectus
origin at z = −x, contradicting Table 5.4; the table is used (it gives the rectus 0.33 → 0.30 m
at θ1 = 0.2 of Fig. 5.28).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from arm_dynamics.euler import body_to_inertial, skew
from neuromuscular_common.numerics import numerical_jacobian

#: x of K 5.7: the common moment arm of the six muscles, m.
TORSO_MOMENT_ARM = 0.14


@dataclass(frozen=True)
class TorsoMuscle:
    """One muscle of Table 5.4.

    Attributes:
        name: domain name.
        origin: o (3,), inertial axes, m. insertion: p (3,), body axes, m.
        resting_length: as printed in Table 5.4, m.
        joint_index: j, the angle θj of its plane (0 sagittal, 1 transversal, 2 coronal).
        agonist: True if its force gives +Mj in K 5.7 (it shortens as θj grows).
    """

    name: str
    origin: tuple[float, float, float]
    insertion: tuple[float, float, float]
    resting_length: float
    joint_index: int
    agonist: bool

    @property
    def stretch_sign(self) -> float:
        """σ: its K 5.8 stretch is σ θj (−1 for the agonist of +θj, +1 for the antagonist)."""
        return -1.0 if self.agonist else 1.0


TORSO_MUSCLES: tuple[TorsoMuscle, ...] = (
    TorsoMuscle("rectus_abdominis", (0.0, 0.0, 0.14), (0.0, 0.33, 0.14), 0.33, 0, True),
    TorsoMuscle("sacrospinalis", (0.0, 0.0, -0.14), (0.0, 0.46, -0.14), 0.46, 0, False),
    TorsoMuscle("right_lateral_flexor", (-0.14, 0.0, 0.0), (-0.14, 0.20, 0.0), 0.20, 2, True),
    TorsoMuscle("left_lateral_flexor", (0.14, 0.0, 0.0), (0.14, 0.20, 0.0), 0.20, 2, False),
    TorsoMuscle("right_transverse", (0.0, 0.0, 0.14), (-0.14, 0.0, 0.0), 0.28, 1, True),
    TorsoMuscle("left_transverse", (0.0, 0.0, 0.14), (0.14, 0.0, 0.0), 0.28, 1, False),
)

MUSCLE_NAMES: tuple[str, ...] = tuple(m.name for m in TORSO_MUSCLES)
#: Index of each muscle's antagonist (the other muscle of its pair).
ANTAGONIST = np.array([1, 0, 3, 2, 5, 4])
#: θ index of each muscle's plane, shape (6,).
JOINT_INDEX = np.array([m.joint_index for m in TORSO_MUSCLES])
#: σ of each muscle, shape (6,).
STRETCH_SIGN = np.array([m.stretch_sign for m in TORSO_MUSCLES])
#: Index of the agonist of +θ1, +θ2, +θ3 (rectus, right transverse, right lateral flexor).
AGONIST_OF_JOINT = np.array([0, 4, 2])
ORIGINS = np.array([m.origin for m in TORSO_MUSCLES])          # (6, 3) inertial, m
INSERTIONS = np.array([m.insertion for m in TORSO_MUSCLES])    # (6, 3) body, m
RESTING_LENGTHS = np.array([m.resting_length for m in TORSO_MUSCLES])


def _rotations(theta: np.ndarray) -> np.ndarray:
    theta = np.asarray(theta, dtype=np.float64)
    flat = theta.reshape(-1, 3)
    return np.stack([body_to_inertial(t) for t in flat]).reshape(theta.shape[:-1] + (3, 3))


def muscle_vectors(theta: np.ndarray) -> np.ndarray:
    """A(θ) p_i − o_i, origin → insertion in inertial axes, m; θ (…, 3) → (…, 6, 3)."""
    A = _rotations(theta)
    return np.einsum("...ab,mb->...ma", A, INSERTIONS) - ORIGINS


def muscle_lengths(theta: np.ndarray) -> np.ndarray:
    """L_i = ‖o_i − A(θ) p_i‖ (K 5.1-5.2), m; θ (…, 3) → (…, 6)."""
    return np.linalg.norm(muscle_vectors(theta), axis=-1)


def muscle_length_rates(theta: np.ndarray, body_rates: np.ndarray) -> np.ndarray:
    """L̇_i, m/s: d/dt ‖A p_i − o_i‖ with Ȧ p = A (W × p); θ, W (…, 3) → (…, 6)."""
    theta = np.asarray(theta, dtype=np.float64)
    w = np.asarray(body_rates, dtype=np.float64)
    vec = muscle_vectors(theta)
    A = _rotations(theta)
    w_cross_p = np.einsum("...ab,mb->...ma", skew_batch(w), INSERTIONS)
    vel = np.einsum("...ab,...mb->...ma", A, w_cross_p)
    return np.einsum("...ma,...ma->...m", vec, vel) / np.linalg.norm(vec, axis=-1)


def skew_batch(v: np.ndarray) -> np.ndarray:
    """skew() over the last axis: (…, 3) → (…, 3, 3)."""
    v = np.asarray(v, dtype=np.float64)
    flat = v.reshape(-1, 3)
    return np.stack([skew(x) for x in flat]).reshape(v.shape[:-1] + (3, 3))


def length_jacobian(theta: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """∂L_i/∂θ_j (6, 3), m/rad, at one θ (3,), by central differences (absolute step in rad,
    :func:`neuromuscular_common.numerics.numerical_jacobian`).

    −∂L/∂θ is the exact moment arm of each muscle on the generalized angles; at upright it is
    −x for the agonists and +x for the antagonists of the sagittal and coronal pairs (K 5.7's
    x cos θj is its approximation) and ∓x/√2 for the transverse pair.
    """
    return numerical_jacobian(muscle_lengths, theta, step, absolute=True)


def muscle_moments(theta: np.ndarray, forces: np.ndarray,
                   moment_arm: float = TORSO_MOMENT_ARM) -> np.ndarray:
    """M (…, 3), N m, seed's axes (K 5.7): x cos θj (F_agonist − F_antagonist) for each plane.

    M1 = x cos θ1 (Fr − Fs), M2 = x cos θ2 (Ftr − Ftl), M3 = x cos θ3 (Ffr − Ffl).
    θ (…, 3), forces (…, 6) N. The body torque is N = B⁻¹(θ) M (K 3.10).
    """
    theta = np.asarray(theta, dtype=np.float64)
    f = np.asarray(forces, dtype=np.float64)
    difference = np.stack([f[..., 0] - f[..., 1], f[..., 4] - f[..., 5], f[..., 2] - f[..., 3]],
                          axis=-1)
    return moment_arm * np.cos(theta) * difference


def angular_stretch(theta: np.ndarray, theta_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The stretch variable of K 5.8-5.9 per muscle: s_i = σ_i θ_j(i), ṡ_i = σ_i θ̇_j(i), rad, rad/s.

    K 5.8 writes the muscle's elastic and viscous forces, and K 5.9 the spindle input, on the
    plane's angle θj rather than on the length; σ = −1 for the agonist of +θj (it shortens),
    +1 for its antagonist. θ, θ̇ (…, 3) → two arrays (…, 6).
    """
    theta = np.asarray(theta, dtype=np.float64)
    theta_dot = np.asarray(theta_dot, dtype=np.float64)
    return STRETCH_SIGN * theta[..., JOINT_INDEX], STRETCH_SIGN * theta_dot[..., JOINT_INDEX]
