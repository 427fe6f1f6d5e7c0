"""The minimum-jerk prescribed function (arm_dynamics.prescribed.MinimumJerk).

Bounds: q̇, q̈ against central differences of q, q̇ with h = 1e-6 s: truncation h²/6·max|q'''|
(q''' ≤ 60 A/T³: ≈ 5e-9 of the peak velocity for the stretch below) plus round-off
ε·|q|/h ≈ 4e-10: bound 1e-6 of the peak. Rest outside the span is exact (== 0).
"""
import numpy as np
import pytest

from arm_dynamics.prescribed import MinimumJerk, prescribed_motion
from neuromuscular_common.parameters import ParameterError

STRETCH = MinimumJerk(0.1, 0.1, 1.5708, -np.deg2rad(30.0))   # arm-stretch-reflex's elbow


def test_at_rest_exactly_outside_its_span_and_at_its_end_points():
    for t in (0.0, 0.05, 0.1):
        assert STRETCH(t) == (1.5708, 0.0, 0.0)
    for t in (0.2, 0.25):
        assert STRETCH(t) == (1.5708 - np.deg2rad(30.0), 0.0, 0.0)
    assert STRETCH(0.1 + 1e-3)[1] < 0.0          # moving from the first step after the onset


def test_derivatives_are_those_of_its_angle_and_the_peak_is_1_875_a_over_t():
    h, peak = 1e-6, 1.875 * np.deg2rad(30.0) / 0.1
    for t in np.linspace(0.101, 0.199, 25):
        q_plus, v_plus, _ = STRETCH(t + h)
        q_minus, v_minus, _ = STRETCH(t - h)
        _, v, a = STRETCH(t)
        assert v == pytest.approx((q_plus - q_minus) / (2 * h), abs=1e-6 * peak)
        assert a == pytest.approx((v_plus - v_minus) / (2 * h), abs=1e-6 * peak / 0.1)
    assert -STRETCH(0.15)[1] == pytest.approx(peak, rel=1e-12)


def test_it_is_a_prescribed_function_with_checked_parameters():
    m = prescribed_motion(["a", "b"], ["b"], ["minimum_jerk"], [0.1], [0.1], [1.0], [0.5])
    assert isinstance(m.functions[0], MinimumJerk)
    with pytest.raises(ParameterError, match="'prescribed_duration' = 0.0 .* minimum_jerk"):
        prescribed_motion(["a"], ["a"], ["minimum_jerk"], [0.1], [0.0], [1.0], [0.5])
    with pytest.raises(ParameterError, match="prescribed_start_time' = 2.0"):
        prescribed_motion(["a"], ["a"], ["minimum_jerk"], [2.0], [0.1], [1.0], [0.5]).check_run(1.0)
