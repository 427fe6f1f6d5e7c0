"""The relay ring (transport-floor benchmark) runs end to end: 3 processes, 200 steps.

Only completion and the shape of the result are checked here -- timing claims belong in
benchmarks/, never in tests.
"""
from __future__ import annotations

import math
import os

import pytest

from neuromuscular_bringup.relay_ring import run_ring

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)

DOMAIN = int(os.environ.get("ROS_DOMAIN_ID", str(40 + os.getpid() % 50)))


def test_three_process_ring_completes() -> None:
    executor = "events"
    result = run_ring(3, 200, executor, DOMAIN, warmup=20, timeout_s=60)

    assert result["steps"] == 200
    assert result["processes"] == 3
    assert result["executor"] == executor
    assert result["unexpected_samples"] == 0
    assert result["ring_stopped"] is True
    assert result["relay_exit_codes"] == [0, 0]
    for key in ("wall_s", "steps_per_s", "rtt_mean_ms", "rtt_p50_ms", "rtt_p99_ms", "rtt_max_ms"):
        value = result[key]
        assert isinstance(value, float) and math.isfinite(value) and value > 0, key
    assert result["rtt_p50_ms"] <= result["rtt_p99_ms"] <= result["rtt_max_ms"]
    assert math.isclose(result["steps_per_s"], result["steps"] / result["wall_s"], rel_tol=0.01)


def test_ring_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError):
        run_ring(1, 10, "events", DOMAIN)
    with pytest.raises(ValueError):
        run_ring(3, 10, "multi", DOMAIN)
