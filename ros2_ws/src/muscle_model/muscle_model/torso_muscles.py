"""Table 5.1 and the plane commands of the six torso muscles (K 5.8-5.10).

    F_i = K0 (U_i + MS_i − MS_i′) + K s_i + B ṡ_i                               (K 5.8)

U_i the α command from higher centres (dimensionless), MS_i the muscle's own spindle output
(excitatory, K 5.9), MS_i′ its antagonist's (inhibitory, reciprocal innervation), s_i = σ_i θj
the stretch written on the plane's angle (rad, :func:`muscle_model.torso_geometry.angular_stretch`).
K 5.8 is the linear Hill law of K 4.3 with the drive α = U + (MS − MS′): the force is
:func:`muscle_model.linear_hill.linear_hill_force` (with :attr:`TorsoMuscleParameters.hill` and
the stiffness K), the reflex drive MS − MS′ is the reciprocal arc
:class:`spindle_reflex.reflex_arc.ReciprocalReflexArc` of the three pairs; in the graph the
spindle node computes the drive and the muscle node the force (:class:`.muscles.TorsoMuscles`),
in the CNS's internal model :func:`cns_controller.torso_muscle_model.torso_muscle_forces`
composes the two. Muscle order as in :mod:`muscle_model.torso_geometry`; arrays of shape (…, 6).

Muscles only pull: a force that comes out negative is set to 0 (switchable). K 5.8 is linear
and does not say; clipping is what makes the seed's linear model come out — at upright the
shortened muscle of a pair is slack, so only the stretched one contributes K, B and the spindle
gain, once each (the moment −(K x + K0 Ksp x) θ − (B x + K0 Bsp x) θ̇ of K ch. 5, not twice).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .linear_hill import LinearHillParameters
from .torso_geometry import AGONIST_OF_JOINT, ANTAGONIST


@dataclass(frozen=True)
class TorsoMuscleParameters:
    """K 5.8-5.9 parameters of the identical torso muscles; the defaults are K Table 5.1
    (:data:`TABLE_5_1`, the one place these numbers are written in the model layer).

    Attributes:
        recruitment_gain: K0, N per unit drive (8000).
        stiffness: K, N/rad (38.26; chosen by K so the passive force is ≈3 % of the total
            force of a stretched muscle at θ = [0.2, 0, 0.2]).
        viscosity: B, N s/rad (80).
        clip_negative_force: muscles only pull (this project's choice, see module doc).
        spindle_position_gain: Ksp, 1/rad (0.1546), static fusimotor gain of K 5.9.
        spindle_velocity_gain: Bsp, s/rad (0.01), dynamic fusimotor gain (Table 5.2 varies it).
    """

    recruitment_gain: float = 8000.0
    stiffness: float = 38.26
    viscosity: float = 80.0
    clip_negative_force: bool = True
    spindle_position_gain: float = 0.1546
    spindle_velocity_gain: float = 0.01

    @property
    def hill(self) -> LinearHillParameters:
        """The force law's parameters (K0, B, clipping) for :func:`.linear_hill.linear_hill_force`."""
        return LinearHillParameters(self.recruitment_gain, self.viscosity, self.clip_negative_force)


#: K Table 5.1: K0 = 8000 N, K = 38.26 N/rad, B = 80 N s/rad, Ksp = 0.1546 /rad, Bsp = 0.01 s/rad.
TABLE_5_1 = TorsoMuscleParameters()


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
