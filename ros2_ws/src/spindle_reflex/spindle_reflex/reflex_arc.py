"""The monosynaptic stretch reflex with reciprocal innervation (K 4.7-4.8, Fig. 4.4)."""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np


class ReciprocalReflexArc:
    """Spindle afferents excite their own muscle's motoneurons and inhibit the antagonists'.

    reflex drive_i = MS_i − Σ_{j antagonist of i} MS_j, so that the α input of K 4.7 is
    U_i + drive_i (Fe = F0 (Ue + MSe − MSf) + ...).

    Args:
        muscle_names: the muscles, in array order.
        antagonists: muscle name → names of its antagonists (the relation is made symmetric).
    """

    def __init__(self, muscle_names: Sequence[str],
                 antagonists: Mapping[str, Sequence[str]]) -> None:
        self.muscle_names = tuple(muscle_names)
        index = {m: i for i, m in enumerate(self.muscle_names)}
        n = len(index)
        self.inhibition = np.zeros((n, n))
        for muscle, others in antagonists.items():
            for other in others:
                for name in (muscle, other):
                    if name not in index:
                        raise ValueError(f"antagonist pair {muscle!r}/{other!r}: unknown muscle "
                                         f"{name!r} (muscles: {list(self.muscle_names)})")
                if muscle == other:
                    raise ValueError(f"muscle {muscle!r} cannot be its own antagonist")
                self.inhibition[index[muscle], index[other]] = 1.0
                self.inhibition[index[other], index[muscle]] = 1.0

    def drive(self, spindle_signal: np.ndarray) -> np.ndarray:
        """Net reflex drive to each muscle's motoneurons, shape (n_muscles,) or (T, n)."""
        s = np.asarray(spindle_signal, dtype=np.float64)
        return s - s @ self.inhibition.T
