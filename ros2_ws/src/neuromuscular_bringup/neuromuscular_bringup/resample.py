"""Resampling a recorded trajectory at the sim times of the loop (ROS-free).

A trajectory is a set of samples at strictly increasing integer-nanosecond stamps
``times_ns`` (T,) with values of shape (T, ...). It is evaluated at any time t by linear
interpolation between the two samples around t, and held at the first (last) sample before
(after) the recorded range. At a sample's own stamp the value is that sample exactly.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np


def check_samples(times_ns: np.ndarray, values: Mapping[str, np.ndarray]) -> None:
    """Validate samples for interpolation.

    Args:
        times_ns: (T,) stamps, integer ns.
        values: name -> (T, ...) array (e.g. ``{'position': (T, n), ...}``).

    Raises:
        ValueError: naming the first bad sample index: no samples, a stamp that is not after
            the previous one, a value array of another length, or a non-finite value.
    """
    times_ns = np.asarray(times_ns)
    if times_ns.ndim != 1 or times_ns.size == 0:
        raise ValueError("no samples")
    steps = np.diff(times_ns)
    if (bad := np.flatnonzero(steps <= 0)).size:
        i = int(bad[0]) + 1
        how = "repeats" if times_ns[i] == times_ns[i - 1] else "goes backwards"
        raise ValueError(f"time is not increasing at index {i} (the stamp {how}): "
                         f"{times_ns[i] * 1e-9:.9f} s after {times_ns[i - 1] * 1e-9:.9f} s at "
                         f"index {i - 1}")
    for name, array in values.items():
        array = np.asarray(array, dtype=np.float64)
        if array.shape[:1] != times_ns.shape:
            raise ValueError(f"{name} has {array.shape[0] if array.ndim else 0} samples, "
                             f"times have {times_ns.size}")
        finite = np.isfinite(array.reshape(array.shape[0], -1)).all(axis=1)
        if not finite.all():
            i = int(np.flatnonzero(~finite)[0])
            raise ValueError(f"non-finite {name} at index {i} "
                             f"(t = {times_ns[i] * 1e-9:.9f} s): {array[i].tolist()}")


def interpolate(times_ns: np.ndarray, values: np.ndarray, t_ns: int) -> np.ndarray:
    """Value of a trajectory at time ``t_ns`` (linear between samples, held outside).

    Args:
        times_ns: (T,) strictly increasing stamps, integer ns (see :func:`check_samples`).
        values: (T, ...) samples.
        t_ns: the query time, integer ns.

    Returns:
        An array of shape ``values.shape[1:]``.
    """
    values = np.asarray(values, dtype=np.float64)
    if t_ns <= times_ns[0]:
        return values[0].copy()
    if t_ns >= times_ns[-1]:
        return values[-1].copy()
    i = int(np.searchsorted(times_ns, t_ns, side="right")) - 1  # times[i] <= t < times[i+1]
    t0, t1 = int(times_ns[i]), int(times_ns[i + 1])
    w = (t_ns - t0) / (t1 - t0)
    return (1.0 - w) * values[i] + w * values[i + 1]


def resample(times_ns: np.ndarray, values: np.ndarray, query_ns: np.ndarray) -> np.ndarray:
    """:func:`interpolate` at each of ``query_ns`` (K,): returns (K, ...)."""
    return np.array([interpolate(times_ns, values, int(t)) for t in query_ns])
