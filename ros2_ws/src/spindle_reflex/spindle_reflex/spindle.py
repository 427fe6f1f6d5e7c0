"""The muscle spindle of K 4.4 and its delayed, amplified pathway to the spinal cord."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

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


#: The spindle laws a body's muscles may name (``spindle_law``): ``heaviside`` K 4.4 (silent at
#: x <= 0, the forearm); ``stretched_side`` K 5.9 (also fires at x = 0 while being stretched,
#: the torso).
SPINDLE_LAWS = {"heaviside": spindle_output, "stretched_side": _torso_spindle}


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
