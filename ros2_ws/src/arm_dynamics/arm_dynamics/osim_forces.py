"""Generalized forces of an OpenSim model's non-muscle forces (pure functions, ROS-free).

Every generalized force here is conjugate to the coordinates' rates q̇ (power τ·q̇), the
project's convention (:mod:`arm_dynamics.osim_multibody`); it is OpenSim's mobility force
wherever OpenSim's generalized speed is q̇ (every coordinate but the Euler angles of a
Ball / Ellipsoid / Free / Scapulothoracic mobilizer, where OpenSim's is τ_u = Nᵀ τ_q).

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

The passive forces of :func:`arm_dynamics.osim.read_passive_forces`:

* :func:`spring_generalized_force`: ``SpringGeneralizedForce::computeForceMagnitude``,
  τ = −k (q − q_rest) − c q̇ on its coordinate (``applyGeneralizedForce``).
* :func:`ligament_tension`: ``Ligament::computeForce``, T = pcsa_force · f(l/resting_length)
  for l > resting_length, else 0 (N); :func:`path_spring_tension`: ``PathSpring::getTension``,
  T = k max(l − l_rest, 0)(1 + d l̇). A path force acts through its GeometryPath
  (``GeometryPath::addInEquivalentForces``: T along every segment at the path's points), so
  its generalized forces are :func:`path_generalized_forces`, τ_j = T r_j with r_j the path's
  moment arm per unit rate of q_j (OpenSim's force-based one, −∂l/∂q_j where the path is a
  geodesic; ``muscle_model.osim_paths.ModelPaths.force_moment_arms``), and its lengthening
  speed l̇ = −Σ_j r_j q̇_j (``GeometryPath::getLengtheningSpeed``).
* :func:`bushing_generalized_force`: ``BushingForce`` (OpenSim 4.6, a
  ``TwoFrameLinker<Force, PhysicalFrame>``). F, M: the bushing's frames (X_GF = X_GB1 X_B1F,
  X_GM = X_GB2 X_B2M), X_FM = X_GF⁻¹ X_GM; deflection dq = (θ, p), θ the body-fixed X-Y-Z
  angles of R_FM (:func:`xyz_body_fixed_angles`, Simbody's ``convertRotationToBodyFixedXYZ``),
  p = p_FM (``computeDeflection``); its rate dq̇ = (N(θ) ω_FM^M, R_GFᵀ(v_M − v_M*))
  (``computeDeflectionRate``: ω_FM^M the angular velocity of M in F expressed in M, N =
  :func:`arm_dynamics.euler.rate_matrix`, Simbody's ``calcNForBodyXYZInBodyFrame``; v_M the
  velocity of M's origin, v_M* that of the point of body 1 at it). Force in the deflection
  basis f = −K ⊙ dq − D ⊙ dq̇ (``calcStiffnessForce`` + ``calcDampingForce``; an
  ``ExpressionBasedBushingForce`` has its Lepton expressions f_k(dq) for K ⊙ dq:
  ``BushingForce.stiffness_force``), applied as
  ``convertInternalForceToForcesOnFrames`` does: the moment R_GM Nᵀ f_θ on body 2 and its
  negative on body 1, the force R_GF f_p on body 2 at M and its negative on body 1 at the
  same point. Its generalized force, with J_ω and J_v(x) the angular and point Jacobians of
  the bodies (∂/∂q̇): τ = (J_ω2 − J_ω1)ᵀ R_GM Nᵀ f_θ + (J_v2(M) − J_v1(M))ᵀ R_GF f_p, which is
  (∂dq/∂q)ᵀ f: the force does the work of the deflection's potential.
* :func:`point_to_point_spring_generalized_force`: ``PointToPointSpring`` (Simbody
  ``Force::TwoPointLinearSpring``): with p1, p2 its points in ground, d = |p2 − p1|, û their
  unit vector, τ = −k (d − d₀) (J_v2(p2) − J_v1(p1))ᵀ û (0 where d = 0, as Simbody).
"""
from __future__ import annotations

import numpy as np

from .euler import rate_matrix, skew
from .osim import (BushingForce, CoordinateLimitForce, Ligament, PathSpring, PointToPointSpring,
                   SpringGeneralizedForce)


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


def spring_generalized_force(force: SpringGeneralizedForce, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    """τ = −stiffness (q − rest_length) − viscosity q̇ on the force's coordinate (N m for a
    rotational coordinate in rad, rad/s; N for a translational one); any broadcasting shape."""
    q = np.asarray(q, dtype=float)
    qdot = np.asarray(qdot, dtype=float)
    return -force.stiffness * (q - force.rest_length) - force.viscosity * qdot


def ligament_tension(force: Ligament, length: np.ndarray) -> np.ndarray:
    """T (N) at path length ``length`` (m, any shape): pcsa_force · f(l/resting_length) when
    l > resting_length, else 0 (``Ligament::computeForce``)."""
    length = np.asarray(length, dtype=float)
    value = force.pcsa_force * np.asarray(force.force_length_curve.value(length / force.resting_length), float)
    return np.where(length > force.resting_length, value, 0.0)


def path_spring_tension(force: PathSpring, length: np.ndarray, lengthening_speed: np.ndarray) -> np.ndarray:
    """T (N) = stiffness · max(l − resting_length, 0) · (1 + dissipation · l̇) (l m, l̇ m/s,
    broadcasting; ``PathSpring::getTension``, negative when the path shortens faster than
    1/dissipation, as in OpenSim)."""
    length = np.asarray(length, dtype=float)
    stretch = np.where(length > force.resting_length, length - force.resting_length, 0.0)
    return force.stiffness * stretch * (1.0 + force.dissipation * np.asarray(lengthening_speed, dtype=float))


def path_generalized_forces(tension: np.ndarray, moment_arms: np.ndarray) -> np.ndarray:
    """τ (..., n_coords) = T r: a path's tension ``tension`` (..., N) through its moment arms
    ``moment_arms`` (..., n_coords) m per unit coordinate rate (module docstring)."""
    return np.asarray(tension, dtype=float)[..., None] * np.asarray(moment_arms, dtype=float)


def xyz_body_fixed_angles(rotation: np.ndarray) -> np.ndarray:
    """(a, b, c) rad with R = Rx(a) Ry(b) Rz(c) (``osim.rotation_xyz_body_fixed``'s inverse,
    Simbody's ``convertRotationToBodyFixedXYZ``; b ∈ [−π/2, π/2]); ``rotation`` (..., 3, 3)."""
    r = np.asarray(rotation, dtype=float)
    a = np.arctan2(-r[..., 1, 2], r[..., 2, 2])
    b = np.arctan2(r[..., 0, 2], np.hypot(r[..., 0, 0], r[..., 0, 1]))
    c = np.arctan2(-r[..., 0, 1], r[..., 0, 0])
    return np.stack([a, b, c], axis=-1)


def bushing_deflection(force: BushingForce, x_gb1: np.ndarray, x_gb2: np.ndarray) -> np.ndarray:
    """dq (6,) = (θ, p) of ``force`` with its bodies at X_GB1, X_GB2 (4×4) (module docstring)."""
    x_fm = np.linalg.inv(x_gb1 @ force.frame_in_body(1)) @ (x_gb2 @ force.frame_in_body(2))
    return np.concatenate([xyz_body_fixed_angles(x_fm[:3, :3]), x_fm[:3, 3]])


def bushing_generalized_force(force: BushingForce, x_gb1: np.ndarray, x_gb2: np.ndarray,
                              j1: np.ndarray, j2: np.ndarray, qdot: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(τ (n,), dq (6,), dq̇ (6,)) of ``force`` (module docstring).

    ``x_gb1``, ``x_gb2``: X_G,body (4×4) of its two bodies; ``j1``, ``j2``: their 6×n
    Jacobians [linear velocity of the body origin; angular velocity], ground axes, with
    respect to q̇ (``rigid_body.frame_jacobian(..., "local_world_aligned")``; zeros for
    ground); ``qdot`` (n,). τ in N m per rad (or N per m) of each coordinate.
    """
    qdot = np.asarray(qdot, dtype=float)
    x_gf = x_gb1 @ force.frame_in_body(1)
    x_gm = x_gb2 @ force.frame_in_body(2)
    x_fm = np.linalg.inv(x_gf) @ x_gm
    theta = xyz_body_fixed_angles(x_fm[:3, :3])
    r_gf, r_gm = x_gf[:3, :3], x_gm[:3, :3]
    m = x_gm[:3, 3]
    # point Jacobians at M: body 2's point M and the point of body 1 at M
    jv2 = j2[:3] - skew(m - x_gb2[:3, 3]) @ j2[3:]
    jv1 = j1[:3] - skew(m - x_gb1[:3, 3]) @ j1[3:]
    jw = j2[3:] - j1[3:]
    n = rate_matrix(theta)
    j_theta = n @ r_gm.T @ jw                       # ∂θ/∂q
    j_p = r_gf.T @ (jv2 - jv1)                      # ∂p/∂q
    dq = np.concatenate([theta, x_fm[:3, 3]])
    dqdot = np.concatenate([j_theta @ qdot, j_p @ qdot])
    d = np.concatenate([force.rotational_damping, force.translational_damping])
    f = -force.stiffness_force(dq) - d * dqdot      # −K ⊙ dq, or an ExpressionBasedBushingForce's −f_k
    return j_theta.T @ f[:3] + j_p.T @ f[3:], dq, dqdot


def point_to_point_spring_generalized_force(force: PointToPointSpring, x_gb1: np.ndarray, x_gb2: np.ndarray,
                                            j1: np.ndarray, j2: np.ndarray) -> tuple[np.ndarray, float]:
    """(τ (n,), d m) of ``force`` with its bodies at X_GB1, X_GB2 (4×4) and their Jacobians
    ``j1``, ``j2`` (as :func:`bushing_generalized_force` takes them; module docstring)."""
    p1 = x_gb1[:3, :3] @ force.point1 + x_gb1[:3, 3]
    p2 = x_gb2[:3, :3] @ force.point2 + x_gb2[:3, 3]
    r = p2 - p1
    d = float(np.linalg.norm(r))
    if d == 0.0:
        return np.zeros(j1.shape[1]), d
    jv2 = j2[:3] - skew(p2 - x_gb2[:3, 3]) @ j2[3:]
    jv1 = j1[:3] - skew(p1 - x_gb1[:3, 3]) @ j1[3:]
    return -force.stiffness * (d - force.rest_length) * ((jv2 - jv1).T @ (r / d)), d
