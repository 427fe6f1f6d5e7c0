"""Constant-thickness (parallelogram) pennation, as OpenSim's ``MuscleFixedWidthPennationModel``.

The fibres keep a constant height h = l_opt sin α0 (α0: pennation at optimal fibre length),
so sin α = h/l_M and the fibre length along the tendon is l_M cos α = √(l_M² − h²). With it,
P 2.7 reads l_T = l_MT − l_M cos α. The angle is capped at α_max (OpenSim's default
acos(0.1) ≈ 84.3°; a muscle's own ``maximum_pennation_angle`` where given: ``max_angle``),
which gives a minimum fibre length h/sin α_max. Vectorized over muscles.
"""
from __future__ import annotations

import numpy as np

MAX_PENNATION = float(np.arccos(0.1))     # rad, OpenSim's maximum_pennation_angle default


def parallelogram_height(l_opt: np.ndarray, alpha0: np.ndarray) -> np.ndarray:
    """h = l_opt sin α0 (m)."""
    return np.asarray(l_opt, dtype=float) * np.sin(np.asarray(alpha0, dtype=float))


def pennation_angle(fibre_length: np.ndarray, height: np.ndarray,
                    max_angle: float | np.ndarray = MAX_PENNATION) -> np.ndarray:
    """α = asin(h/l_M), capped at α_max = ``max_angle`` (rad; one value or one per muscle)."""
    s = np.asarray(height, dtype=float) / np.asarray(fibre_length, dtype=float)
    return np.minimum(np.arcsin(np.clip(s, 0.0, np.sin(max_angle))), max_angle)


def fibre_length_along_tendon(fibre_length: np.ndarray, height: np.ndarray,
                              max_angle: float | np.ndarray = MAX_PENNATION) -> np.ndarray:
    """l_M cos α (m): √(l_M² − h²) where α is below its cap ``max_angle``."""
    l = np.asarray(fibre_length, dtype=float)
    return l * np.cos(pennation_angle(l, height, max_angle))


def fibre_length_from_along_tendon(along: np.ndarray, height: np.ndarray) -> np.ndarray:
    """l_M = √((l_M cos α)² + h²), the inverse of :func:`fibre_length_along_tendon` (m)."""
    return np.hypot(np.asarray(along, dtype=float), np.asarray(height, dtype=float))


def minimum_fibre_length(height: np.ndarray,
                         max_angle: float | np.ndarray = MAX_PENNATION) -> np.ndarray:
    """h/sin α_max, the shortest fibre the parallelogram allows (m); 0 without pennation."""
    return np.asarray(height, dtype=float) / np.sin(max_angle)


def fibre_velocity_along_tendon(fibre_velocity: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """d/dt(l_M cos α) = l̇_M / cos α (constant height: l_M l̇_M = x ẋ with x = l_M cos α)."""
    return np.asarray(fibre_velocity, dtype=float) / np.cos(np.asarray(alpha, dtype=float))
