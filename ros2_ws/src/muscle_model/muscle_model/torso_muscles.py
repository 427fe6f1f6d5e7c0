"""Forces of the six torso muscles (K 5.8, Table 5.1), vectorized over arrays.

    F_i = K0 (U_i + MS_i − MS_i′) + K s_i + B ṡ_i                               (K 5.8)

U_i the α command from higher centres (dimensionless), MS_i the muscle's own spindle output
(excitatory), MS_i′ its antagonist's (inhibitory, reciprocal innervation), s_i = σ_i θj the
stretch written on the plane's angle (rad, :func:`muscle_model.torso_geometry.angular_stretch`).
Table 5.1: K0 = 8000 N, K = 38.26 N/rad, B = 80 N s/rad. Muscle order as in
:mod:`muscle_model.torso_geometry`; arrays of shape (…, 6).

Muscles only pull: a force that comes out negative is set to 0 (switchable). K 5.8 is linear
and does not say; clipping is what makes the seed's linear model come out — at upright the
shortened muscle of a pair is slack, so only the stretched one contributes K, B and the spindle
gain, once each (the moment −(K x + K0 Ksp x) θ − (B x + K0 Bsp x) θ̇ of SPEC §3, not twice).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .torso_geometry import AGONIST_OF_JOINT, ANTAGONIST


@dataclass(frozen=True)
class TorsoMuscleParameters:
    """Table 5.1 (identical muscles).

    Attributes:
        recruitment_gain: K0, N per unit drive (8000).
        stiffness: K, N/rad (38.26; chosen by K so the passive force is ≈3 % of the total
            force of a stretched muscle at θ = [0.2, 0, 0.2]).
        viscosity: B, N s/rad (80).
        clip_negative_force: muscles only pull (this project's choice, see module doc).
    """

    recruitment_gain: float = 8000.0
    stiffness: float = 38.26
    viscosity: float = 80.0
    clip_negative_force: bool = True


def torso_muscle_forces(commands: np.ndarray, spindle: np.ndarray, stretch: np.ndarray,
                        stretch_rate: np.ndarray,
                        params: TorsoMuscleParameters = TorsoMuscleParameters()) -> np.ndarray:
    """F (…, 6), N, from K 5.8.

    Args:
        commands: U (…, 6), α commands (dimensionless).
        spindle: MS (…, 6), spindle outputs (dimensionless, K 5.9).
        stretch, stretch_rate: s, ṡ (…, 6), rad and rad/s.
    """
    ms = np.asarray(spindle, dtype=np.float64)
    force = (params.recruitment_gain * (np.asarray(commands, dtype=np.float64) + ms
                                        - ms[..., ANTAGONIST])
             + params.stiffness * np.asarray(stretch, dtype=np.float64)
             + params.viscosity * np.asarray(stretch_rate, dtype=np.float64))
    return np.maximum(force, 0.0) if params.clip_negative_force else force


def reciprocal_commands(plane_commands: np.ndarray) -> np.ndarray:
    """U (…, 6) from one signed command per plane u (…, 3) (sagittal, transversal, coronal).

    u_j > 0 drives the agonist of +θj (rectus, right transverse, right lateral flexor) with
    u_j, u_j < 0 drives its antagonist with −u_j; the other muscle gets 0. This is the single
    input per plane of K 5.10 (B column K0 x / J0j = 112, 2800, 112).
    """
    u = np.asarray(plane_commands, dtype=np.float64)
    commands = np.zeros(u.shape[:-1] + (6,))
    for j in range(3):
        agonist = AGONIST_OF_JOINT[j]
        commands[..., agonist] = np.maximum(u[..., j], 0.0)
        commands[..., ANTAGONIST[agonist]] = np.maximum(-u[..., j], 0.0)
    return commands
