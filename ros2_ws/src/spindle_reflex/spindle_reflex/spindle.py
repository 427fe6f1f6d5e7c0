"""The muscle spindle laws (K 4.4, K 5.9) and the delayed, amplified pathway to the spinal cord.

Two laws, which differ only at the resting length:

* :func:`spindle_output` (K 4.4, the forearm): MS = (k_sp x + B_sp ẋ) · H(x), silent at x ≤ 0.
* :func:`spindle_output_stretched_side` (K 5.9, the torso): the same response on the stretched
  side, which also counts x = 0 with ẋ > 0 (a muscle at its resting length being stretched).
  The second clause is this project's choice: K 4.4's unit step is silent at x = 0, which would
  hide B_sp from a linearization at the upright rest state, whereas K's Table 5.2 shows B_sp
  acting there. For the torso, x is the stretch written on the plane's angle (rad,
  :func:`muscle_model.torso_geometry.angular_stretch`) and the gains of Table 5.1 are
  Ksp = 0.1546 per rad, Bsp = 0.01 s/rad (:data:`muscle_model.torso_muscles.TABLE_5_1`;
  Table 5.2 varies Bsp).

Neither is clipped at 0 while the stretched muscle shortens fast (as in the seed).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from neuromuscular_common.delay_line import DelayLine


def _fusimotor_response(x: np.ndarray, x_dot: np.ndarray, position_gain: np.ndarray,
                        velocity_gain: np.ndarray) -> np.ndarray:
    """k_sp x + B_sp ẋ, the response both laws gate."""
    return np.asarray(position_gain) * x + np.asarray(velocity_gain) * x_dot


def spindle_output(stretch: np.ndarray, stretch_velocity: np.ndarray,
                   position_gain: np.ndarray, velocity_gain: np.ndarray) -> np.ndarray:
    """K 4.4: MS = (k_sp x + B_sp ẋ) · H(x), silent while the muscle is not stretched.

    Args:
        stretch: x (m), stretch_velocity: ẋ (m/s), shape (n_muscles,) or (T, n_muscles).
        position_gain: k_sp, static gamma gain (1/m); velocity_gain: B_sp, dynamic gamma
            gain (s/m); broadcastable to the same shape.
    Returns:
        Dimensionless spindle output, same shape (K's MS, scaled into force by F0).
        As in the seed, it is not clipped at zero while the stretched muscle shortens fast.
    """
    x = np.asarray(stretch, dtype=np.float64)
    x_dot = np.asarray(stretch_velocity, dtype=np.float64)
    return np.where(x > 0.0, _fusimotor_response(x, x_dot, position_gain, velocity_gain), 0.0)


def spindle_output_stretched_side(stretch: np.ndarray, stretch_velocity: np.ndarray,
                                  position_gain: np.ndarray, velocity_gain: np.ndarray
                                  ) -> np.ndarray:
    """K 5.9: MS = (Ksp x + Bsp ẋ) · H, H = 1 on the stretched side (x > 0, or x = 0 with ẋ > 0).

    Arguments and result as :func:`spindle_output` (any shape, e.g. (…, 6) for the torso with
    x in rad, Ksp in 1/rad, Bsp in s/rad; gains scalars or broadcastable arrays, per muscle or
    per time step when the CNS programmes them).
    """
    x = np.asarray(stretch, dtype=np.float64)
    x_dot = np.asarray(stretch_velocity, dtype=np.float64)
    stretched = (x > 0.0) | ((x == 0.0) & (x_dot > 0.0))
    return np.where(stretched, _fusimotor_response(x, x_dot, position_gain, velocity_gain), 0.0)


#: The spindle laws a body's muscles may name (``spindle_law``): ``heaviside`` K 4.4 (silent at
#: x <= 0, the forearm); ``stretched_side`` K 5.9 (also fires at x = 0 while being stretched,
#: the torso).
SPINDLE_LAWS = {"heaviside": spindle_output, "stretched_side": spindle_output_stretched_side}


@dataclass(frozen=True)
class SpindleSignals:
    """One step of the spindle pathway, each shape (n_muscles,)."""

    spindle_output: np.ndarray          # MS at the muscle
    delayed_output: np.ndarray          # MS after the conduction delay
    amplified_output: np.ndarray        # delayed MS × the programmed amplification (K Fig 4.9)


class SpindlePathway:
    """Spindle → afferent fibre with a conduction delay (a sim-time delay line) → gain.

    ``delay_steps`` exchange steps of delay (0 = K's cases 1-3, 50 ms = case 4); the delayed
    signal is multiplied by the programmable amplification the CNS sends (presynaptic
    facilitation, K 4.4 case 4; 1 = none).
    """

    def __init__(self, delay_steps: int, laws: Sequence[str] = ("heaviside",)) -> None:
        self.delay = DelayLine(delay_steps)
        unknown = sorted(set(laws) - set(SPINDLE_LAWS))
        if unknown:
            raise ValueError(f"unknown spindle law(s) {unknown}; known: {sorted(SPINDLE_LAWS)}")
        laws = np.asarray(laws)
        #: (law, muscle mask) for each law in use; one law for all muscles is the common case.
        self.laws = [(SPINDLE_LAWS[name], laws == name) for name in dict.fromkeys(laws.tolist())]

    def spindle_output(self, stretch: np.ndarray, stretch_velocity: np.ndarray,
                       position_gain: np.ndarray, velocity_gain: np.ndarray) -> np.ndarray:
        """MS per muscle (n_muscles,), each muscle by its own law."""
        if len(self.laws) == 1:
            return self.laws[0][0](stretch, stretch_velocity, position_gain, velocity_gain)
        out = np.zeros(np.shape(stretch))
        for law, mask in self.laws:
            out[mask] = law(np.asarray(stretch)[mask], np.asarray(stretch_velocity)[mask],
                            np.broadcast_to(position_gain, out.shape)[mask],
                            np.broadcast_to(velocity_gain, out.shape)[mask])
        return out

    def step(self, stretch: np.ndarray, stretch_velocity: np.ndarray, position_gain: np.ndarray,
             velocity_gain: np.ndarray, amplification: np.ndarray) -> SpindleSignals:
        ms = self.spindle_output(stretch, stretch_velocity, position_gain, velocity_gain)
        delayed = self.delay.push(ms)
        return SpindleSignals(ms, delayed, np.asarray(amplification) * delayed)
