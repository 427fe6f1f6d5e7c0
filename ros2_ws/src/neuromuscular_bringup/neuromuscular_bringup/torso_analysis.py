"""``nmloop analyze torso``: the linearized torso models (K 3.80-3.81, Tables 5.2, 5.3)."""
from __future__ import annotations

import numpy as np

from arm_dynamics.euler import rate_matrix
from arm_dynamics.torso import TorsoParameters, eliminated_acceleration
from cns_controller.linear_analysis import closed_loop_matrix, linearize
from cns_controller.lyapunov import lyapunov_feedback
from cns_controller.torso_muscle_model import plane_gains, upright_linearization
from muscle_model.torso_muscles import TABLE_5_1


def _fmt(values) -> str:
    values = sorted(np.asarray(values, dtype=complex), key=lambda z: (z.real, z.imag))
    return ", ".join(f"{z.real:.4f}" if abs(z.imag) < 1e-9 else f"{z.real:.4f}{z.imag:+.4f}i"
                     for z in values)


def lyapunov_eigenvalues(params: TorsoParameters, k1: float) -> np.ndarray:
    def f(x, u):
        theta, w = x[:3], x[3:]
        n = lyapunov_feedback(theta, w, k1, params) + u
        return np.concatenate([rate_matrix(theta) @ w, eliminated_acceleration(theta, w, n, params)])
    return linearize(f, np.zeros(6), np.zeros(3)).eigenvalues


def torso_analysis_lines(body=None, target: float = 0.2) -> list[str]:
    """``nmloop analyze`` of the torso (K 3.80-3.81, Tables 5.2/5.3); the numbers are the
    seed's tables (their own inertias and gravity stiffness), whatever the body file says."""
    lines = ["Lyapunov law (K 3.80-3.81), K2 = J0, linearized about upright:"]
    for label, params in (("Table 3.1 SI (J0 = 9.93, 0.4, 9.93 kg m^2)", TorsoParameters()),
                          ("seed's slug ft^2 numbers (J0 = 7.67, 0.299, 7.67)",
                           TorsoParameters.seed_slug_ft2())):
        for k1 in (100.0, 10.0):
            lines.append(f"  {label}, K1 = {k1:g} I: {_fmt(lyapunov_eigenvalues(params, k1))}")
    ch5 = TorsoParameters.chapter5_tables()
    lines.append("Muscle-driven torso (K 5.10), J0 = 10, 0.4, 10, gravity stiffness 176.1 N m:")
    lm = upright_linearization(ch5, 0.0, 0.0)
    lines.append(f"  open loop, no spindles (Table 5.3a): {_fmt(lm.eigenvalues)}")
    lines.append(f"    A rows θ̈1: [{lm.A[3, 0]:.3f}, {lm.A[3, 3]:.3f}], θ̈2: [{lm.A[4, 1]:.3f}, "
                 f"{lm.A[4, 4]:.3f}]; B diag {np.round(np.diag(lm.B[3:]), 3).tolist()}")
    ksp = TABLE_5_1.spindle_position_gain
    for bsp in (0.1, 0.01, 0.005):
        lines.append(f"  spindles Ksp = {ksp:g}, Bsp = {bsp} (Table 5.2): "
                     f"{_fmt(upright_linearization(ch5, ksp, bsp).eigenvalues)}")
    lm = upright_linearization(ch5, ksp, TABLE_5_1.spindle_velocity_gain)
    gains = plane_gains(lm, {0: (-2.128, -2.128), 2: (-2.128, -2.128)})
    k = np.zeros((3, 6))
    for j in range(3):
        k[j, j], k[j, 3 + j] = gains[j]
    lines.append(f"  pole placement at −2.128 (double), θ1 and θ3: k_p = {gains[0, 0]:.4f}, "
                 f"k_v = {gains[0, 1]:.4f} (K 5.5: 0.0383, 0.018)")
    lines.append(f"  closed loop: {_fmt(np.linalg.eigvals(closed_loop_matrix(lm.A, lm.B, k)))}")
    phys = TorsoParameters.from_base_inertia((10.0, 0.4, 10.0))
    lines.append(f"  open loop with the physical m g l = {phys.gravity_moment:.1f} N m: "
                 f"{_fmt(upright_linearization(phys, 0.0, 0.0).eigenvalues)}")
    return lines
