"""The torso CNS (K ch. 3 and 5), ROS-free: one object per law, stepped once per exchange step.

Inputs of a step: sim time t (s), θ (3,) rad and θ̇ (3,) rad/s (the joint state; W = B⁻¹(θ) θ̇).

* ``lyapunov`` (K 3.73): body torque N = −Bᵀ K1 θ − K2 W − N_g(θ), K2 = J0 of the internal
  model (V̇ = −Wᵀ J0 W, K 3.79); also V (K 3.74) and V̇.
* ``soft`` (K 3.99): N = B⁻¹ M of the soft self-rotation law (also the feedback of the
  hard-stop case 3; the stop itself is in the plant).
* ``muscles`` (K 5.5, Fig. 5.8): α commands U to the six muscles of Table 5.4 and their
  fusimotor gains (Ksp, Bsp of Table 5.1), from a smooth reference θ_ref(t) (quintic from
  ``reference_start`` to ``target_position`` over ``reference_duration``, Fig. 5.9-like),
  u_j = bias_j(θ_ref) + k_pj (θ_ref,j − θj) + k_vj (θ̇_ref,j − θ̇j) per plane, U from u
  reciprocally (u_j > 0 drives the agonist of +θj). The bias is the static inverse of the
  internal model for gravity (:func:`.torso_muscle_model.gravity_bias`); for the shortening
  muscle it comes out ≈ the antagonist's spindle signal at the target (K 5.5: the shortening
  muscle is relaxed at the target; the stretched one holds the weight by its reflex). The
  gains come from pole placement on K 5.10 (``*_poles``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from arm_dynamics.euler import inverse_rate_matrix
from arm_dynamics.torso import TorsoParameters
from muscle_model.torso_geometry import TORSO_MUSCLES
from muscle_model.torso_muscles import TABLE_5_1, TorsoMuscleParameters, reciprocal_commands

from .lyapunov import (SoftConstraintGains, lyapunov_derivative, lyapunov_feedback,
                       lyapunov_function, soft_constraint_feedback)
from .torso_muscle_model import gravity_bias, plane_gains, upright_linearization

PLANE_FIELDS = ("reference_position", "reference_velocity", "bias", "feedback", "command")
LYAPUNOV_FIELDS = ("V", "V_dot")
MUSCLE_NAMES = tuple(m.name for m in TORSO_MUSCLES)


def quintic(t: float, start: np.ndarray, end: np.ndarray, duration: float
            ) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-jerk (quintic) reference from ``start`` to ``end`` over ``duration`` s."""
    tau = min(max(t / duration, 0.0), 1.0)
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    ds = 30.0 * tau**2 * (1.0 - tau)**2 / duration if 0.0 < tau < 1.0 else 0.0
    return start + (end - start) * s, (end - start) * ds


@dataclass
class TorsoStep:
    """One step: ``torque`` (3,) body-axes N m (torque laws) or the muscle ``command`` table
    (6 × COMMAND_FIELDS); ``lyapunov`` [V, V̇]; ``planes`` (3 × PLANE_FIELDS); reference θ, θ̇."""

    torque: np.ndarray | None = None
    command: np.ndarray | None = None
    lyapunov: np.ndarray | None = None
    planes: np.ndarray | None = None
    reference: tuple[np.ndarray, np.ndarray] | None = None


@dataclass
class TorsoCNS:
    law: str
    params: TorsoParameters
    position_gain: np.ndarray = field(default_factory=lambda: np.full(3, 100.0))
    soft: SoftConstraintGains = SoftConstraintGains()
    muscles: TorsoMuscleParameters = TABLE_5_1
    # The fusimotor gains the CNS programmes (sent in the command table and used by the
    # internal model); ``muscles.spindle_*`` are not read here.
    spindle_position_gain: float = TABLE_5_1.spindle_position_gain
    spindle_velocity_gain: float = TABLE_5_1.spindle_velocity_gain
    target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    reference_start: np.ndarray = field(default_factory=lambda: np.zeros(3))
    reference_duration: float = 0.5
    design_params: TorsoParameters | None = None
    poles: dict[int, tuple[float, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.law not in ("lyapunov", "soft", "muscles"):
            raise ValueError(f"unknown torso law {self.law!r}")
        self.gains = np.zeros((3, 2))
        if self.law == "muscles":
            lm = upright_linearization(self.design_params or self.params,
                                       self.spindle_position_gain, self.spindle_velocity_gain,
                                       self.muscles)
            self.gains = plane_gains(lm, self.poles)
        self._bias_cache: tuple[bytes, np.ndarray] | None = None

    def _bias(self, theta_ref: np.ndarray) -> np.ndarray:
        key = theta_ref.tobytes()
        if self._bias_cache is None or self._bias_cache[0] != key:
            self._bias_cache = (key, gravity_bias(theta_ref, self.params,
                                                  self.spindle_position_gain, self.muscles))
        return self._bias_cache[1]

    def step(self, t: float, theta: np.ndarray, theta_dot: np.ndarray,
             reference: tuple[np.ndarray, np.ndarray] | None = None) -> TorsoStep:
        """One step of the law; ``reference`` (θ_ref, θ̇_ref) replaces the generated quintic
        (law ``muscles`` only, e.g. a reference replayed from a bag)."""
        theta = np.asarray(theta, dtype=np.float64)
        w = inverse_rate_matrix(theta) @ np.asarray(theta_dot, dtype=np.float64)
        if self.law == "lyapunov":
            torque = lyapunov_feedback(theta, w, self.position_gain, self.params)
            v = lyapunov_function(theta, w, self.position_gain, self.params.base_inertia)
            return TorsoStep(torque=torque,
                             lyapunov=np.array([v, lyapunov_derivative(w, self.params)]))
        if self.law == "soft":
            return TorsoStep(torque=soft_constraint_feedback(theta, w, self.soft))
        if reference is None:
            ref, ref_dot = quintic(t, self.reference_start, self.target, self.reference_duration)
        else:
            ref, ref_dot = (np.asarray(r, dtype=np.float64) for r in reference)
        bias = self._bias(ref)
        feedback = self.gains[:, 0] * (ref - theta) + self.gains[:, 1] * (ref_dot - theta_dot)
        u = bias + feedback
        alpha = reciprocal_commands(u)
        n = len(MUSCLE_NAMES)
        command = np.column_stack([alpha, np.full(n, self.muscles.stiffness),
                                   np.full(n, self.spindle_position_gain),
                                   np.full(n, self.spindle_velocity_gain), np.ones(n)])
        planes = np.column_stack([ref, ref_dot, bias, feedback, u])
        return TorsoStep(command=command, planes=planes, reference=(ref, ref_dot))
