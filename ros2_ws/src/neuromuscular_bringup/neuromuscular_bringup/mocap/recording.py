"""A marker recording in memory: what every reader returns and the importer consumes.

Positions are in metres in the *recording's* frame (the capture system's axes), already
converted from the file's units; a missing sample (a gap) is NaN in all three coordinates.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


class MocapError(ValueError):
    """An input that cannot be imported as asked; the message names the file and the
    marker/frames/value at fault (``nmloop import`` prints it and exits 2)."""


#: Length units a capture file may declare, in metres per unit.
UNITS_TO_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def unit_scale(units: str, where: str) -> float:
    """Metres per unit of ``units`` ('mm', 'cm', 'm'); :class:`MocapError` naming ``where``."""
    key = (units or "").strip().lower()
    if key not in UNITS_TO_M:
        raise MocapError(f"{where}: unknown length units {units!r} (expected one of "
                         f"{sorted(UNITS_TO_M)})")
    return UNITS_TO_M[key]


@dataclass(frozen=True)
class AnalogRecording:
    """Analog channels sampled together (EMG, force plates...).

    Attributes:
        labels: channel names, length c.
        rate_hz: sampling rate (Hz).
        values: (S, c) float64, in ``units`` (as recorded, e.g. V); sample 0 is at the time of
            marker frame 0.
        units: per channel unit strings, length c.
    """

    labels: tuple[str, ...]
    rate_hz: float
    values: np.ndarray
    units: tuple[str, ...]


@dataclass(frozen=True)
class MarkerRecording:
    """Markers of one capture.

    Attributes:
        source: the file or bag read.
        labels: recorded marker names, length n.
        rate_hz: frame rate (Hz).
        positions_m: (T, n, 3) float64, metres, recording frame; NaN = missing.
        frame_numbers: (T,) int, the file's own frame numbers (for error messages).
        analog: the analog channels, or None.
        length_scale: metres per unit of the file's declared length unit (already applied).
    """

    source: Path
    labels: tuple[str, ...]
    rate_hz: float
    positions_m: np.ndarray
    frame_numbers: np.ndarray
    analog: AnalogRecording | None = None
    length_scale: float = 1.0

    @property
    def n_frames(self) -> int:
        return int(self.positions_m.shape[0])

    @property
    def times_s(self) -> np.ndarray:
        """(T,) frame times, s, frame 0 at 0 (uniform: k / rate)."""
        return np.arange(self.n_frames) / self.rate_hz

    def index(self, label: str) -> int:
        """Column of a recorded marker; :class:`MocapError` naming the file and the labels."""
        try:
            return self.labels.index(label)
        except ValueError:
            raise MocapError(f"{self.source}: no marker {label!r} in the recording (markers: "
                             f"{', '.join(self.labels)})") from None
