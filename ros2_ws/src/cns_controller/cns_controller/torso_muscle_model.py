"""The muscle-driven torso as the CNS's internal model (K ch. 5, ROS-free).

ẋ = f(x, u) of the nonlinear torso (K 3.72) driven by the six muscles of Table 5.4: K 5.7
moments, K 5.8 forces (:func:`torso_muscle_forces`: the reciprocal arc of
:mod:`spindle_reflex.reflex_arc` and the linear Hill force of :mod:`muscle_model.linear_hill`,
the same two laws the graph's spindle and muscle nodes run), K 5.9 spindles
(:func:`spindle_reflex.spindle.spindle_output_stretched_side`); x = [θ, W] (6,), u (3,) the
signed command per plane (sagittal, transversal, coronal;
:func:`muscle_model.torso_muscles.reciprocal_commands`).
Its linearization about upright is K 5.10 (Tables 5.2, 5.3): used for pole placement and by
``nmloop analyze torso``.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from arm_dynamics.euler import rate_matrix
from arm_dynamics.torso import (TorsoParameters, body_torque_from_moment, eliminated_acceleration,
                                gravity_moment_about_base)
from muscle_model.linear_hill import linear_hill_force
from muscle_model.torso_geometry import ANTAGONIST, MUSCLE_NAMES, angular_stretch, muscle_moments
from muscle_model.torso_muscles import TABLE_5_1, TorsoMuscleParameters, reciprocal_commands
from spindle_reflex.reflex_arc import ReciprocalReflexArc
from spindle_reflex.spindle import spindle_output_stretched_side

from .linear_analysis import LinearModel, linearize, pole_placement_gains

PLANES = ("sagittal", "transversal", "coronal")

#: Reciprocal innervation of the three torso pairs (K 5.8): drive_i = MS_i − MS_i′.
TORSO_REFLEX_ARC = ReciprocalReflexArc(
    MUSCLE_NAMES, {name: [MUSCLE_NAMES[ANTAGONIST[i]]] for i, name in enumerate(MUSCLE_NAMES)})


def torso_muscle_forces(commands: np.ndarray, spindle: np.ndarray, stretch: np.ndarray,
                        stretch_rate: np.ndarray,
                        params: TorsoMuscleParameters = TABLE_5_1) -> np.ndarray:
    """F (…, 6), N, of K 5.8: K0 (U + MS − MS′) + K s + B ṡ, clipped as ``params`` says.

    The drive is U + (MS − MS′) with MS − MS′ from :data:`TORSO_REFLEX_ARC`, as in the graph
    (spindle node → /reflex/drive → muscle node, :class:`muscle_model.muscles.TorsoMuscles`).

    Args:
        commands: U (…, 6), α commands (dimensionless).
        spindle: MS (…, 6), spindle outputs (dimensionless, K 5.9).
        stretch, stretch_rate: s, ṡ (…, 6), rad and rad/s.
    """
    drive = np.asarray(commands, dtype=np.float64) + TORSO_REFLEX_ARC.drive(spindle)
    return linear_hill_force(drive, params.stiffness, stretch, stretch_rate, params.hill)


def muscle_driven_torso(params: TorsoParameters, ksp: float, bsp: float,
                        muscles: TorsoMuscleParameters = TABLE_5_1
                        ) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """f(x, u) of the torso with muscles and spindles (gains Ksp 1/rad, Bsp s/rad)."""
    def f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        theta, w = x[:3], x[3:]
        theta_dot = rate_matrix(theta) @ w
        s, s_dot = angular_stretch(theta, theta_dot)
        spindle = spindle_output_stretched_side(s, s_dot, ksp, bsp)
        forces = torso_muscle_forces(reciprocal_commands(u), spindle, s, s_dot, muscles)
        n = body_torque_from_moment(theta, muscle_moments(theta, forces))
        return np.concatenate([theta_dot, eliminated_acceleration(theta, w, n, params)])
    return f


def upright_linearization(params: TorsoParameters, ksp: float, bsp: float,
                          muscles: TorsoMuscleParameters = TABLE_5_1) -> LinearModel:
    """K 5.10 about θ = W = 0, u = 0."""
    return linearize(muscle_driven_torso(params, ksp, bsp, muscles), np.zeros(6), np.zeros(3))


def plane_gains(lm: LinearModel, poles: dict[int, tuple[float, float]]) -> np.ndarray:
    """Position and velocity gains (3, 2) per plane by pole placement on each plane's 2×2 block
    (the planes decouple at upright); planes missing from ``poles`` get zero gains."""
    gains = np.zeros((3, 2))
    for j, p in poles.items():
        idx = [j, 3 + j]
        gains[j] = pole_placement_gains(lm.A[np.ix_(idx, idx)], lm.B[idx, j], list(p))[0]
    return gains


def static_plane_moment(theta: np.ndarray, u: np.ndarray, ksp: float,
                        muscles: TorsoMuscleParameters) -> np.ndarray:
    """K 5.7 moments M (3,), N m, of the muscles held still at θ with plane commands u."""
    s, s_dot = angular_stretch(theta, np.zeros(3))
    spindle = spindle_output_stretched_side(s, s_dot, ksp, 0.0)
    forces = torso_muscle_forces(reciprocal_commands(u), spindle, s, s_dot, muscles)
    return muscle_moments(theta, forces)


def gravity_bias(theta: np.ndarray, params: TorsoParameters, ksp: float,
                 muscles: TorsoMuscleParameters) -> np.ndarray:
    """Plane commands u (3,) that hold the internal model still at θ against gravity.

    Approximate inverse dynamics (K 5.5, Fig. 5.8): only the weight is compensated (no
    inertial or gyroscopic terms). Muscle body torque must cancel the gravity moment,
    N = −N_g(θ), i.e. M = (B⁻¹(θ))⁻¹ (−N_g(θ)), solved per plane from K 5.7 with the K 5.8 forces and the
    static spindle outputs at θ. Each plane's moment is increasing in u_j (piecewise linear),
    solved by Brent's method to 1e-15.
    """
    from arm_dynamics.euler import inverse_rate_matrix

    theta = np.asarray(theta, dtype=np.float64)
    needed = np.linalg.solve(inverse_rate_matrix(theta), -gravity_moment_about_base(theta, params))
    from scipy.optimize import brentq

    u = np.zeros(3)
    for j in range(3):
        def residual(value: float, j: int = j) -> float:
            trial = np.zeros(3)
            trial[j] = value
            return float(static_plane_moment(theta, trial, ksp, muscles)[j] - needed[j])
        u[j] = brentq(residual, -1.0, 1.0, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return u
