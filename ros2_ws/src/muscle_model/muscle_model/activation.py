"""First-order activation dynamics of P 2.3-2.4 (SPEC §4), vectorized over muscles.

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


def clamp_activation(activation: np.ndarray, a_min: float = MIN_ACTIVATION) -> np.ndarray:
    """a ∈ [a_min, 1] (P 2.1.2), to apply after each integration step."""
    return np.clip(np.asarray(activation, dtype=float), a_min, 1.0)
