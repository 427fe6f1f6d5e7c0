"""`nmloop replay bags/mocap/pyomeca-arm` — the real Vicon recording of a human arm on the
39-muscle macaque arm — as the multi-process graph, over its first 0.5 s
(``--set arm_dynamics.duration=0.5``: the graph test's time; the whole 5.79 s recording is
measured in benchmarks/README.md), checked from the output bag alone.

Tolerances: the bag picks mocap-replay-macaque (and only it); every stage is in the bag; q¹
(/joint_states) within 2° RMS of q⁰ (IK, /reference/joint_states, interpolated onto the steps)
per joint; activations in [0.01, 1] (±1e-12); the plant's applied torque is the muscles' plus
the reserves' (1e-9 N m); the reserves are finite and reported — they are as large as the
muscle torques here (the human pose is outside the macaque's range: cns_controller README), so
the 10 % criterion of arm26 is not asserted; the graph's bag equals, bit for bit, the in-process
run of the same scenario and span.
"""
from __future__ import annotations

import functools

import numpy as np
import pytest

from neuromuscular_bringup.bag_io import open_bag, read_arrays, read_joint_states
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

from conftest import ROOT, assert_bag_equals_inprocess, nmloop, run_length, tracking_error_deg

pytestmark = pytest.mark.graph

BAG = ROOT / "bags" / "mocap" / "pyomeca-arm"
SPAN = "arm_dynamics.duration=0.5"


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay") / "macaque"
    proc = nmloop("replay", str(BAG), "--set", SPAN, "--out", str(out), "--no-report",
                  timeout=900)
    assert "scenario mocap-replay-macaque" in proc.stdout
    return open_bag(out / "bag")


def test_the_bag_holds_every_stage(replay):
    stages = {topics.MOCAP_MARKERS, topics.MOCAP_EMG, topics.REFERENCE_JOINT_STATES,
              topics.CNS_COMMAND, topics.CNS_RESERVE_TORQUES, topics.CNS_FILTERED_REFERENCE,
              topics.JOINT_STATES, topics.MUSCLE_STATE, topics.MUSCLE_JOINT_TORQUES,
              topics.AFFERENT_RATES, topics.SPINAL_ACTIVITY}
    counts = replay.topics()
    assert stages <= set(counts), stages - set(counts)
    assert counts[topics.JOINT_STATES][1] == run_length("mocap-replay-macaque", None, [SPAN])[1]


def test_cmc_tracks_the_ik_angles_within_two_degrees(replay):
    err = tracking_error_deg(replay)
    assert all(e < 2.0 for e in err.values()), err


def test_activations_in_bounds_and_reserves_applied(replay):
    state = read_arrays(replay, topics.MUSCLE_STATE)
    a = state.values[:, :, state.fields.index("activation")]
    assert a.min() >= 0.01 - 1e-12 and a.max() <= 1.0 + 1e-12, (a.min(), a.max())
    reserve = read_joint_states(replay, topics.CNS_RESERVE_TORQUES).effort
    muscle = read_joint_states(replay, topics.MUSCLE_JOINT_TORQUES).effort
    assert np.all(np.isfinite(reserve))
    applied = read_joint_states(replay, topics.JOINT_STATES).effort
    np.testing.assert_allclose(applied[1:], (muscle + reserve)[:-1], rtol=0, atol=1e-9)


@functools.lru_cache(maxsize=None)
def _inprocess():
    return run_inprocess(load_scenario("mocap-replay-macaque", overrides=[SPAN],
                                       markers_bag=BAG))


def test_the_same_bag_gives_the_same_output_data(replay):
    compared = assert_bag_equals_inprocess(replay, _inprocess())
    assert topics.CNS_COMMAND in compared and topics.SPINAL_ACTIVITY in compared
