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


#: forearm: K 4.4 (silent at x <= 0); torso: K 5.9 (also fires at s = 0 while being stretched).
SPINDLE_LAWS = {"forearm": spindle_output, "torso": spindle_output_stretched_side}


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

    def __init__(self, delay_steps: int, law: str = "forearm") -> None:
        self.delay = DelayLine(delay_steps)
        if law not in SPINDLE_LAWS:
            raise ValueError(f"unknown spindle law {law!r}; known: {sorted(SPINDLE_LAWS)}")
        self.law = SPINDLE_LAWS[law]

    def step(self, stretch: np.ndarray, stretch_velocity: np.ndarray, position_gain: np.ndarray,
             velocity_gain: np.ndarray, amplification: np.ndarray) -> SpindleSignals:
        ms = self.law(stretch, stretch_velocity, position_gain, velocity_gain)
        delayed = self.delay.push(ms)
        return SpindleSignals(ms, delayed, np.asarray(amplification) * delayed)
