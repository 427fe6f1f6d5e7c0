"""The paced lock-step's schedule and lag report (neuromuscular_common.pacing), on made-up
wall-clock readings: no ROS, no real time."""
from __future__ import annotations

import math

import pytest

from neuromuscular_common.pacing import (Pacer, check_pace, default_warn_lag, report_lines,
                                         warning_line)


@pytest.mark.parametrize("bad", [0, -1, "0", "-1", "nan", float("nan"), "inf", float("inf"),
                                 "fast", None])
def test_a_pace_must_be_positive_and_finite_and_the_error_names_the_option(bad):
    with pytest.raises(ValueError, match=r"--pace .* is not a positive finite number"):
        check_pace(bad)


def test_a_pace_is_read_as_a_number():
    assert check_pace("0.25") == 0.25 and check_pace(2) == 2.0


def test_the_default_warning_threshold_is_10_steps_or_20_ms():
    assert default_warn_lag(0.001, 1.0) == pytest.approx(0.020)      # 10 ms < 20 ms
    assert default_warn_lag(0.001, 0.25) == pytest.approx(0.040)     # 10 steps of 4 ms
    assert Pacer(1.0, 0.001, 10, warn_lag=0.5).warn_lag == 0.5


def test_the_schedule_starts_at_step_1_and_steps_are_due_every_dt_over_pace():
    pacer = Pacer(0.5, 0.001, 4)
    assert not pacer.published(0, 100.0)      # the start-up handshake: no schedule yet
    assert pacer.wait_s(1, 100.7) == 0.0
    assert not pacer.published(1, 100.7)      # t1: step 1 is due when it is published
    assert pacer.due(2) == pytest.approx(100.702)   # dt / P = 2 ms per step
    assert pacer.wait_s(2, 100.7005) == pytest.approx(0.0015)
    assert pacer.wait_s(2, 100.8) == 0.0      # behind: publish at once
    assert pacer.lags[0] == 0.0 and pacer.lags[1] == 0.0


def test_lags_max_p99_and_how_far_the_run_ended_behind():
    pacer = Pacer(1.0, 0.001, 100, warn_lag=0.005)
    pacer.published(0, 0.0)
    pacer.published(1, 1.0)
    for k in range(2, 101):                   # on time, except step 50: 10 ms late
        late = 0.010 if k == 50 else 0.0
        pacer.published(k, pacer.due(k) + late)
    report = pacer.report()
    assert report["steps"] == 101
    assert report["max_lag_s"] == pytest.approx(0.010)
    assert report["p99_lag_s"] == 0.0         # one late step in 101: the max sees it, p99 not
    assert report["min_lag_s"] == 0.0
    assert report["final_lag_s"] == 0.0 and report["final_sim_behind_s"] == 0.0
    assert report["steps_over_warn_lag"] == 1
    assert not report["kept_up"] and report["behind_from_sim_s"] == pytest.approx(0.050)
    assert report["wall_s"] == pytest.approx(0.099) and report["sim_s"] == pytest.approx(0.099)
    assert report["achieved_real_time_factor"] == pytest.approx(1.0)


def test_the_warning_fires_once_at_the_first_step_over_the_threshold():
    pacer = Pacer(1.0, 0.001, 10, warn_lag=0.020)
    pacer.published(0, 0.0)
    pacer.published(1, 5.0)
    fired = [pacer.published(k, pacer.due(k) + 0.001 * k * 10) for k in range(2, 11)]
    assert fired == [False, True] + [False] * 7   # 30 ms at step 3 is the first over 20 ms
    report = pacer.report()
    assert report["behind_from_sim_s"] == pytest.approx(0.003)
    assert report["final_lag_s"] == pytest.approx(0.100)
    assert report["final_sim_behind_s"] == pytest.approx(0.100)
    assert report["achieved_real_time_factor"] == pytest.approx(0.009 / 0.109)
    lines = report_lines(report)
    assert len(lines) == 2 and lines[1] == "warning: " + warning_line(report)
    assert "t = 0.003 s" in lines[1] and "could not keep pace 1" in lines[1]


def test_a_run_that_kept_up_has_no_warning():
    pacer = Pacer(0.25, 0.001, 20)
    pacer.published(0, 0.0)
    pacer.published(1, 3.0)
    for k in range(2, 21):
        pacer.published(k, pacer.due(k) + 0.001)
    report = pacer.report()
    assert report["kept_up"] and report["behind_from_sim_s"] is None
    assert warning_line(report) is None and len(report_lines(report)) == 1
    assert report["max_lag_s"] == pytest.approx(0.001)
    assert report["achieved_real_time_factor"] == pytest.approx(0.019 / (0.076 + 0.001))
    assert all(math.isfinite(v) for v in (report["p99_lag_s"], report["mean_lag_s"]))


def test_a_step_published_early_shows_as_a_negative_minimum_lag():
    pacer = Pacer(0.5, 0.001, 3)
    pacer.published(0, 0.0)
    pacer.published(1, 1.0)
    pacer.published(2, 1.001)                 # due at 1.002: 1 ms early
    pacer.published(3, 1.004)
    report = pacer.report()
    assert report["min_lag_s"] == pytest.approx(-0.001)
    assert report["wall_s"] == pytest.approx(0.004)   # measured: step 1 to step 3
    assert report["kept_up"]


def test_a_step_outside_the_run_is_refused():
    with pytest.raises(ValueError, match="outside the run's 0..3"):
        Pacer(1.0, 0.001, 3).published(4, 0.0)
