"""The linear Hill muscle of K 4.3 (Fig. 4.2): spring ‖ dashpot ‖ force generator.

F = K x + B ẋ + F0 α, with x the stretch from the resting length (m), ẋ its rate (m/s),
α the motoneuron drive (dimensionless) and F0 the recruitment gain (N). Each element is a
function of its own so it can be evaluated alone; all are vectorized over muscles (and time).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LinearHillParameters:
    """K 4.3 / 4.4 parameters shared by the forearm's identical muscles.

    Attributes:
        recruitment_gain: F0, N per unit drive (8000, chosen by K from Table 4.2).
        viscosity: B, N s/m (80, K 4.3).
        clip_negative_force: muscles only pull: a force that comes out negative is set to 0.
            K's equations are linear and do not say; clipping is this project's choice and can
            be switched off (e.g. for the linearized Table 4.2 analysis).
    """

    recruitment_gain: float = 8000.0
    viscosity: float = 80.0
    clip_negative_force: bool = True


def contractile_force(drive: np.ndarray, recruitment_gain: float) -> np.ndarray:
    """Force generator F0 α (N)."""
    return recruitment_gain * np.asarray(drive, dtype=np.float64)


def elastic_force(stiffness: np.ndarray, stretch: np.ndarray) -> np.ndarray:
    """Parallel spring K x (N); ``stiffness`` N/m may be per muscle (programmed, K 4.15)."""
    return np.asarray(stiffness, dtype=np.float64) * np.asarray(stretch, dtype=np.float64)


def viscous_force(viscosity: float, stretch_velocity: np.ndarray) -> np.ndarray:
    """Parallel dashpot B ẋ (N)."""
    return viscosity * np.asarray(stretch_velocity, dtype=np.float64)


def linear_hill_force(drive: np.ndarray, stiffness: np.ndarray, stretch: np.ndarray,
                      stretch_velocity: np.ndarray,
                      params: LinearHillParameters = LinearHillParameters()) -> np.ndarray:
    """Muscle force of K 4.3 / 4.7-4.8: F0 α + K x + B ẋ, clipped at 0 when configured."""
    force = (contractile_force(drive, params.recruitment_gain) + elastic_force(stiffness, stretch)
             + viscous_force(params.viscosity, stretch_velocity))
    return np.maximum(force, 0.0) if params.clip_negative_force else force
