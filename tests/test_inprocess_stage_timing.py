"""``run_inprocess(..., timing=...)``: the per-stage wall times of benchmarks/replay_stages.py.

Timing must not change a number: the run with ``timing`` equals the run without, topic by
topic, to the last bit; every stage of ``STAGES`` a replay has (IK, CMC, muscles, sensors,
mapper, plant, recording) gets time, and nothing else does. No bound on the times themselves
(speed claims are benchmarks).
"""
from __future__ import annotations

import numpy as np

from neuromuscular_bringup.inprocess import STAGES, run_inprocess
from neuromuscular_bringup.scenarios import load_scenario

from conftest import ROOT


def _scenario():
    return load_scenario("mocap-replay-arm26", overrides=["arm_dynamics.duration=0.1"],
                         markers_bag=ROOT / "bags" / "mocap" / "arm26-elbow-flex")


def test_timing_a_replay_changes_no_number_and_times_every_stage() -> None:
    plain = run_inprocess(_scenario())
    timing: dict[str, float] = {}
    timed = run_inprocess(_scenario(), timing=timing)
    assert set(plain.topics) == set(timed.topics)
    for topic, a in plain.topics.items():
        b = timed.topics[topic]
        for name, value in vars(a).items():
            if isinstance(value, np.ndarray):
                assert np.array_equal(value, vars(b)[name]), (topic, name)
            else:
                assert value == vars(b)[name], (topic, name)
    assert set(timing) == set(STAGES)
    assert all(timing[stage] > 0.0 for stage in STAGES), timing

