"""Gaps in marker trajectories: short ones filled, long ones refused (issue item 4).

A gap is a run of consecutive frames where a marker is missing (NaN). Gaps of at most
``max_frames`` frames are filled: inside the recording by a cubic spline through every valid
frame of the marker (``scipy.interpolate.CubicSpline``, not-a-knot, per coordinate; the
"spline fill" of Vicon Nexus), at the start or the end by holding the nearest valid sample.
A longer gap is an error that names the marker, the file's frame numbers and the times.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .recording import MocapError


@dataclass(frozen=True)
class Gap:
    """Frames [start, stop) (indices into the recording) where ``marker`` is missing."""

    marker: str
    start: int
    stop: int

    @property
    def length(self) -> int:
        return self.stop - self.start


class GapError(MocapError):
    """Gaps longer than the limit; ``gaps`` lists them."""

    def __init__(self, message: str, gaps: list[Gap]):
        super().__init__(message)
        self.gaps = gaps


def find_gaps(missing: np.ndarray, marker: str) -> list[Gap]:
    """The runs of True in ``missing`` (T,) as :class:`Gap` s."""
    m = np.asarray(missing, dtype=bool).astype(np.int8)
    d = np.diff(np.concatenate(([0], m, [0])))
    return [Gap(marker, int(a), int(b)) for a, b in zip(np.nonzero(d == 1)[0], np.nonzero(d == -1)[0])]


def describe(gap: Gap, frame_numbers: np.ndarray, rate_hz: float) -> str:
    """'marker M: 45 frames missing, frames 131-175 (t = 1.300-1.740 s)'."""
    return (f"marker {gap.marker}: {gap.length} frames missing, frames "
            f"{int(frame_numbers[gap.start])}-{int(frame_numbers[gap.stop - 1])} "
            f"(t = {gap.start / rate_hz:.3f}-{(gap.stop - 1) / rate_hz:.3f} s)")


def fill_gaps(positions: np.ndarray, names: list[str] | tuple[str, ...], max_frames: int,
              frame_numbers: np.ndarray, rate_hz: float, source: str = "?"
              ) -> tuple[np.ndarray, list[Gap]]:
    """Fill the short gaps of ``positions`` (T, n, 3) (NaN = missing; a sample is missing if
    any coordinate is NaN) and return (filled copy, the gaps filled).

    Raises:
        GapError: naming ``source`` and every gap longer than ``max_frames`` (all markers at
            once), or a marker with no valid frame.
    """
    from scipy.interpolate import CubicSpline

    out = np.array(positions, dtype=np.float64, copy=True)
    t = np.arange(out.shape[0], dtype=np.float64)
    filled: list[Gap] = []
    long: list[Gap] = []
    for j, name in enumerate(names):
        missing = ~np.all(np.isfinite(out[:, j]), axis=1)
        if not missing.any():
            continue
        gaps = find_gaps(missing, name)
        if missing.all():
            long.append(gaps[0])
            continue
        too_long = [g for g in gaps if g.length > max_frames]
        if too_long:
            long.extend(too_long)
            continue
        valid = ~missing
        inner = missing.copy()
        first, last = np.nonzero(valid)[0][[0, -1]]
        inner[:first] = False
        inner[last + 1:] = False
        if inner.any():
            if valid.sum() >= 4:
                spline = CubicSpline(t[valid], out[valid, j], axis=0)
                out[inner, j] = spline(t[inner])
            else:  # too few samples for a cubic: linear
                for k in range(3):
                    out[inner, j, k] = np.interp(t[inner], t[valid], out[valid, j, k])
        out[:first, j] = out[first, j]
        out[last + 1:, j] = out[last, j]
        filled.extend(gaps)
    if long:
        lines = [describe(g, frame_numbers, rate_hz) if g.length < out.shape[0]
                 else f"marker {g.marker}: missing in every frame" for g in long]
        raise GapError(f"{source}: {len(long)} gap(s) longer than the limit of {max_frames} "
                       f"frames ({max_frames / rate_hz:.3f} s at {rate_hz:g} Hz); not filled:\n  "
                       + "\n  ".join(lines) + "\n(raise the limit with --max-gap / gaps.max_gap_s, "
                       "or map another marker)", long)
    return out, filled
