"""First-order activation dynamics of P 2.3-2.4 (P ch. 2), vectorized over muscles.

P 2.3: ȧ = (u − â)/τ with the normalized activation â = (a − a_min)/(1 − a_min);
P 2.4: τ = τ_act (0.5 + 1.5 â) if u > â, else τ_deact/(0.5 + 1.5 â), τ_act = 10 ms,
τ_deact = 40 ms; a ≥ a_min = 0.01. Activation rises faster than it falls.

Relation to OpenSim: this is the law of OpenSim's ``MuscleFirstOrderActivationDynamicModel``
(Thelen 2003, eq. 1), which both Thelen2003Muscle and Millard2012EquilibriumMuscle use.
Two differences, both parameters here:

* time constants: P's 10/40 ms are the Millard2012EquilibriumMuscle defaults;
  Thelen2003Muscle's defaults are τ_act = 15 ms, τ_deact = 50 ms;
* normalization: OpenSim 4.6 evaluates ȧ = (u − a)/τ(a) with a itself (clamped to
  [a_min, 1]) where P writes â; ``normalized=False`` reproduces OpenSim (checked against
  ``MuscleFirstOrderActivationDynamicModel.calcDerivative``), ``normalized=True`` (default)
  is P 2.3-2.4 as printed. The two differ by O(a_min) = 1 %.

In both, the excitation is clamped to [0, 1] and the activation to [a_min, 1] before use.
"""
from __future__ import annotations

import numpy as np

TAU_ACTIVATION = 0.010      # s, P 2.4
TAU_DEACTIVATION = 0.040    # s, P 2.4
MIN_ACTIVATION = 0.01       # P 2.1.2 (a ≥ 0.01)


def normalized_activation(activation: np.ndarray, a_min: float = MIN_ACTIVATION) -> np.ndarray:
    """â = (a − a_min)/(1 − a_min) (P 2.3), with a clamped to [a_min, 1]."""
    a = np.clip(np.asarray(activation, dtype=float), a_min, 1.0)
    return (a - a_min) / (1.0 - a_min)


def _compared_activation(activation: np.ndarray, a_min: float, normalized: bool) -> np.ndarray:
    """What P 2.3-2.4 compare the excitation with: â (``normalized``) or OpenSim's a."""
    return (normalized_activation(activation, a_min) if normalized
            else np.clip(np.asarray(activation, dtype=float), a_min, 1.0))


def activation_time_constant(excitation: np.ndarray, activation: np.ndarray,
                             tau_act: float = TAU_ACTIVATION, tau_deact: float = TAU_DEACTIVATION,
                             a_min: float = MIN_ACTIVATION, normalized: bool = True) -> np.ndarray:
    """τ(u, a) of P 2.4 (s): τ_act (0.5 + 1.5 â) when u > â, τ_deact/(0.5 + 1.5 â) otherwise."""
    u = np.clip(np.asarray(excitation, dtype=float), 0.0, 1.0)
    a = _compared_activation(activation, a_min, normalized)
    return np.where(u > a, tau_act * (0.5 + 1.5 * a), tau_deact / (0.5 + 1.5 * a))


def activation_derivative(excitation: np.ndarray, activation: np.ndarray,
                          tau_act: float = TAU_ACTIVATION, tau_deact: float = TAU_DEACTIVATION,
                          a_min: float = MIN_ACTIVATION, normalized: bool = True) -> np.ndarray:
    """ȧ (1/s) of P 2.3 for excitation u ∈ [0, 1] and activation a (shape (n_muscles,) or any)."""
    u = np.clip(np.asarray(excitation, dtype=float), 0.0, 1.0)
    a = _compared_activation(activation, a_min, normalized)
    tau = activation_time_constant(u, activation, tau_act, tau_deact, a_min, normalized)
    return (u - a) / tau


def check_initial_activation(name: str, value):
    """A parameter ``initial_activation``: one a(0) ≥ 0 for every muscle, or a list of them
    (one per muscle, body order: e.g. the static optimization at a replay's first state)."""
    from neuromuscular_common.parameters import ParameterError
    if isinstance(value, (list, tuple)):
        if not value or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0
                            for v in value):
            raise ParameterError(f"parameter '{name}' = {value!r} must be a number >= 0 or a "
                                 "non-empty list of numbers >= 0 (one per muscle)")
        return [float(v) for v in value]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value >= 0:
        raise ParameterError(f"parameter '{name}' = {value!r} must be a number >= 0 or a list "
                             "of numbers >= 0 (one per muscle)")
    return float(value)


def initial_activations(value, n_muscles: int, a_min: float = MIN_ACTIVATION) -> np.ndarray:
    """a(0) (n_muscles,) from an ``initial_activation`` value (:func:`check_initial_activation`),
    clamped to [a_min, 1]; a list must have one value per muscle."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 1 and a.size != n_muscles:
        raise ValueError(f"initial_activation has {a.size} values, expected {n_muscles} "
                         "(one per muscle)")
    return clamp_activation(np.broadcast_to(a, (n_muscles,)).copy(), a_min)


def clamp_activation(activation: np.ndarray, a_min: float = MIN_ACTIVATION) -> np.ndarray:
    """a ∈ [a_min, 1] (P 2.1.2), to apply after each integration step."""
    return np.clip(np.asarray(activation, dtype=float), a_min, 1.0)
