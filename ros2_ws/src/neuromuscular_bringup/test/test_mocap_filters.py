"""The 6 Hz zero-phase low-pass of joint angles (P 2.3.3; mocap.filters).

Order 2 forward-backward: |H(f)|² = 1 / (1 + (tan(π f/fs) / tan(π 6/fs))^4), the digital
(bilinear) Butterworth magnitude squared, so at 100 Hz 1 Hz passes at 0.9992, 6 Hz at 0.5,
20 Hz at 0.0047 (tolerances 2e-3 absolute on the
measured steady-state amplitude, away from the ends); zero phase: a smooth pulse's peak
stays at its sample.
"""
import numpy as np
import pytest

from neuromuscular_bringup.mocap.filters import lowpass_zero_phase

RATE = 100.0


def amplitude_ratio(f_hz: float) -> float:
    t = np.arange(0, 20, 1 / RATE)
    x = np.sin(2 * np.pi * f_hz * t)
    y = lowpass_zero_phase(x, RATE)
    mid = slice(500, -500)
    return float(np.sqrt(np.mean(y[mid] ** 2) / np.mean(x[mid] ** 2)))


@pytest.mark.parametrize("f_hz", [1.0, 6.0, 20.0])
def test_gain_is_the_squared_butterworth_magnitude(f_hz: float) -> None:
    w = np.tan(np.pi * f_hz / RATE) / np.tan(np.pi * 6.0 / RATE)
    assert abs(amplitude_ratio(f_hz) - 1 / (1 + w ** 4)) < 2e-3


def test_zero_phase_and_shape() -> None:
    t = np.arange(0, 4, 1 / RATE)
    q = np.stack([np.exp(-((t - 2.0) / 0.2) ** 2), 1.0 + 0.0 * t], axis=1)   # (T, 2) rad
    y = lowpass_zero_phase(q, RATE)
    assert y.shape == q.shape
    assert int(np.argmax(y[:, 0])) == int(np.argmax(q[:, 0]))
    np.testing.assert_allclose(y[:, 1], 1.0, rtol=0, atol=1e-12)


def test_refuses_nan_and_a_cutoff_above_nyquist() -> None:
    with pytest.raises(ValueError, match="NaN"):
        lowpass_zero_phase(np.array([0.0, np.nan] * 20), RATE)
    with pytest.raises(ValueError, match="cutoff"):
        lowpass_zero_phase(np.zeros(100), 10.0, cutoff_hz=6.0)
