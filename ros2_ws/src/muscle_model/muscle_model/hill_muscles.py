"""Hill-type musculo-tendon units on an OpenSim model's paths, as a muscle kind (``hill_mtu``).

Per exchange step k (the muscle node's two calls, as for every muscle kind):

* ``kinematics(q, q̇)``: l_MT(q) and the moment arms r(q) = −∂l_MT/∂q from the model's path
  surrogate (:mod:`.path_surrogate`, SPEC §4 / P Appendix B), v_MT = −r·q̇; the fibre length
  and velocity of the rigid tendon (:func:`.hill_mtu.rigid_tendon_state`): the *stretch* the
  spindle pathway reads is the fibre's, x = l_M − l_opt (m), ẋ = l̇_M (m/s);
* ``forces(α, K, reflex)``: excitation u = clip(α + reflex, 0, 1) (the descending command plus
  the reflex drive); force of the MTU at the step's activation a_k (P 2.5-2.6, rigid tendon),
  joint torques τ = rᵀ F_T; then a_{k+1} = a_k + Δt ȧ(u_k, a_k) (P 2.3-2.4, explicit Euler:
  the shortest time constant, τ_act·0.5 = 5 ms, is five steps of 1 ms), clamped to
  [a_min, 1]. The programmed stiffness K of the linear-Hill kinds has no meaning here and is
  ignored.

The tendon is rigid (l_T = l_s; a slack MTU pulls nothing): the elastic-tendon MTU of
:mod:`.hill_mtu` needs an implicit integrator of the fibre length inside the node (its time
constant falls to ~0.1 ms at low activation), which is not written yet. Afferent inputs
(/muscle/state): fibre length and velocity, l_opt, F_max, activation a, force = F_T.
"""
from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from neuromuscular_common.body import Body, BodyError
from neuromuscular_common.parameters import (Param, check_choice, check_non_negative,
                                             check_positive, check_required)
from neuromuscular_common.registry import ModelKind

from .activation import (MIN_ACTIVATION, TAU_ACTIVATION, TAU_DEACTIVATION,
                         activation_derivative, clamp_activation)
from .hill_mtu import MTUParameters, rigid_tendon_state
from .muscles import MuscleOutput
from .path_surrogate import load_path_surrogate

#: Per-muscle parameters a body gives each MTU (OpenSim's names; P Table 2.5's columns).
MTU_FIELDS = ("max_isometric_force", "optimal_fibre_length", "tendon_slack_length",
              "pennation_at_optimal")


class HillMuscles:
    """The MTUs of a body on its model's path surrogate, rigid tendon, P 2.3-2.6."""

    def __init__(self, body: Body, values: Mapping[str, Any]) -> None:
        self.muscle_names = body.muscle_names
        self.joint_names = body.joint_names
        try:
            self.paths = load_path_surrogate(values["paths"])
        except (OSError, KeyError, ValueError) as exc:
            raise BodyError(f"{body.path}: muscle parameter 'paths' = {values['paths']!r}: "
                            f"{exc}") from None
        missing = [m for m in self.muscle_names if m not in self.paths.muscles]
        if missing:
            raise BodyError(f"{body.path}: muscles {missing} have no path in the surrogate "
                            f"{values['paths']!r} (it has {list(self.paths.muscles)})")
        if tuple(self.paths.coordinates) != self.joint_names:
            raise BodyError(f"{body.path}: the path surrogate {values['paths']!r} is over the "
                            f"coordinates {list(self.paths.coordinates)}, the body's joints "
                            f"are {list(self.joint_names)}")
        self._rows = np.array([self.paths.muscles.index(m) for m in self.muscle_names])
        self.params = MTUParameters(*(np.array(body.muscle_parameter(f), dtype=float)
                                      for f in MTU_FIELDS),
                                    curve_set=values["curve_set"], names=self.muscle_names)
        self.dt = float(values["step_size"])
        self.tau_act = float(values["activation_time_constant"])
        self.tau_deact = float(values["deactivation_time_constant"])
        self.a_min = float(values["min_activation"])
        self.activation = clamp_activation(np.full(len(self.muscle_names),
                                                   float(values["initial_activation"])), self.a_min)
        self._step: tuple | None = None

    def kinematics(self, position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Muscles × [length, velocity, stretch, stretch_velocity]: l_MT, v_MT and the rigid-
        tendon fibre's stretch from l_opt and its rate (m, m/s)."""
        q = np.asarray(position, dtype=np.float64)
        lengths, arms = self.paths.lengths_and_moment_arms(q)
        l_mt, r = lengths[self._rows], arms[self._rows]
        v_mt = -(r @ np.asarray(velocity, dtype=np.float64))
        fibre = rigid_tendon_state(l_mt, v_mt, self.activation, self.params)
        self._step = (l_mt, v_mt, r)
        return np.column_stack([l_mt, v_mt, fibre.fibre_length - self.params.optimal_fibre_length,
                                fibre.fibre_velocity])

    def forces(self, alpha_drive: np.ndarray, stiffness: np.ndarray,
               reflex_drive: np.ndarray) -> MuscleOutput:
        """The step's MTU forces at the activation of the step, then the activation update."""
        if self._step is None:
            raise RuntimeError("forces() called before kinematics() for this step")
        l_mt, v_mt, r = self._step
        u = np.clip(np.asarray(alpha_drive) + np.asarray(reflex_drive), 0.0, 1.0)
        a = self.activation
        s = rigid_tendon_state(l_mt, v_mt, a, self.params)
        out = MuscleOutput(force=s.tendon_force, activation=a.copy(), fibre_length=s.fibre_length,
                           fibre_velocity=s.fibre_velocity,
                           optimal_length=self.params.optimal_fibre_length.copy(),
                           max_isometric_force=self.params.max_isometric_force.copy(), drive=u,
                           joint_torque=r.T @ s.tendon_force)
        self.activation = clamp_activation(
            a + self.dt * activation_derivative(u, a, self.tau_act, self.tau_deact, self.a_min),
            self.a_min)
        return out


HILL_MTU = ModelKind({
    "paths": Param("", check_required, "path surrogate of the body's model "
                   "(muscle_model/data/paths/<name>.json, or a JSON file)"),
    "curve_set": Param("millard2012", check_choice("millard2012", "thelen2003"),
                       "OpenSim's curve set (muscle_model.curve_sets)"),
    "step_size": Param(0.001, check_positive,
                       "exchange step, s (the activation update's; = the plant's)"),
    "activation_time_constant": Param(TAU_ACTIVATION, check_positive, "τ_act, s (P 2.4: 10 ms)"),
    "deactivation_time_constant": Param(TAU_DEACTIVATION, check_positive,
                                        "τ_deact, s (P 2.4: 40 ms)"),
    "min_activation": Param(MIN_ACTIVATION, check_non_negative, "a_min (P 2.1.2: 0.01)"),
    "initial_activation": Param(MIN_ACTIVATION, check_non_negative,
                                "a(0), clamped to [a_min, 1]"),
}, HillMuscles, "P 2.3-2.6: Hill-type MTUs (rigid tendon) on an OpenSim model's path surrogate")
