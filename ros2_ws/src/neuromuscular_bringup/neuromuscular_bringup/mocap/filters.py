"""The zero-phase low-pass of joint angles before muscle control (P 2.3.3, P 2.2: 6 Hz).

The seed names the cutoff (6 Hz) and zero phase but not the filter; chosen: a Butterworth of
order 2 run forward and backward (``scipy.signal.filtfilt``, odd-extension
padding of 3 × the filter length at both ends), the biomechanics convention (Winter): zero phase, an effective order 4, and a
gain of 1/2 (−6 dB, the single pass's −3 dB squared) at the cutoff.
"""
from __future__ import annotations

import numpy as np

DEFAULT_CUTOFF_HZ = 6.0
DEFAULT_ORDER = 2


def lowpass_zero_phase(signal: np.ndarray, rate_hz: float, cutoff_hz: float = DEFAULT_CUTOFF_HZ,
                       order: int = DEFAULT_ORDER, axis: int = 0) -> np.ndarray:
    """Zero-phase Butterworth low-pass of ``signal`` along ``axis`` (time).

    Args:
        signal: e.g. joint angles (T, n_joints), rad (any units: the filter is linear).
        rate_hz: sampling rate (Hz); cutoff_hz must be below its Nyquist rate / 2.
        order: Butterworth order of one pass (the forward-backward response is its square).

    Returns:
        array of the same shape. Raises ValueError for a cutoff at or above Nyquist, a
        non-positive rate or order, or a signal too short for filtfilt's padding.
    """
    from scipy.signal import butter, filtfilt

    x = np.asarray(signal, dtype=np.float64)
    if not rate_hz > 0 or not 0 < cutoff_hz < rate_hz / 2 or order < 1:
        raise ValueError(f"low-pass: need rate > 0, 0 < cutoff < rate/2 and order ≥ 1; got "
                         f"rate {rate_hz} Hz, cutoff {cutoff_hz} Hz, order {order}")
    if not np.all(np.isfinite(x)):
        raise ValueError("low-pass: the signal has NaN/inf samples (fill gaps first)")
    b, a = butter(order, cutoff_hz / (rate_hz / 2.0))
    pad = 3 * max(len(a), len(b))
    if x.shape[axis] <= pad:
        raise ValueError(f"low-pass: {x.shape[axis]} samples, filtfilt needs more than {pad}")
    return filtfilt(b, a, x, axis=axis)
