"""The muscle spindle of K 4.4 and its delayed, amplified pathway to the spinal cord."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from neuromuscular_common.delay_line import DelayLine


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
    response = np.asarray(position_gain) * x + np.asarray(velocity_gain) * np.asarray(stretch_velocity)
    return np.where(x > 0.0, response, 0.0)


def _torso_spindle(stretch, stretch_velocity, position_gain, velocity_gain):
    from .torso_spindle import torso_spindle_output

    return torso_spindle_output(stretch, stretch_velocity, position_gain, velocity_gain)


#: forearm: K 4.4 (silent at x <= 0); torso: K 5.9 (also fires at s = 0 while being stretched).
SPINDLE_LAWS = {"forearm": spindle_output, "torso": _torso_spindle}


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
