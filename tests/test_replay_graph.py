"""`nmloop replay` of a bundled marker bag as the multi-process graph (bag player → IK →
CMC → muscles/plant → sensors → mapper → recorder), checked from the output bag alone.

Bag: bags/mocap/arm26-elbow-flex (OpenSim's arm26 tutorial markers, 1 s at 120 Hz, via
nmloop import). Tolerances (issue "From motion capture to spinal maps", item 7):
q¹ (/joint_states) within 2° RMS of q⁰ (/reference/joint_states, the IK angles,
interpolated linearly onto the steps) per joint; reserve torques below 10 % of the muscle
torques (RMS per joint); activations in [0.01, 1] (the muscle model's floor a_min = 0.01,
±1e-12); afferent rates ≥ 0; /spinal/activity equal (rtol 1e-12) to P 3.5 recomputed offline
from the recorded /afferents/rates with the mapper's library function; the same bag gives
the same output data (the graph's bag equals, bit for bit, the in-process run of the same
scenario, which itself does not depend on DDS timing).
"""
from __future__ import annotations

import functools

import numpy as np
import pytest

from neuromuscular_bringup.bag_io import open_bag, read_arrays, read_joint_states
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

from conftest import (ROOT, assert_bag_equals_inprocess, assert_spinal_maps_are_p3_5, nmloop, rms,
                      run_length, tracking_error_deg)

pytestmark = pytest.mark.graph

BAG = ROOT / "bags" / "mocap" / "arm26-elbow-flex"
SCENARIO = "mocap-replay-arm26"


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay") / "arm26"
    proc = nmloop("replay", str(BAG), "--out", str(out), "--no-report", timeout=600)
    assert "scenario mocap-replay-arm26" in proc.stdout   # chosen from the bag's markers
    assert "ETA" in proc.stdout                           # progress lines
    return open_bag(out / "bag")


def test_the_bag_holds_every_stage(replay):
    stages = {topics.MOCAP_MARKERS, topics.REFERENCE_JOINT_STATES, topics.CNS_COMMAND,
              topics.CNS_RESERVE_TORQUES, topics.CNS_FILTERED_REFERENCE, topics.JOINT_STATES,
              topics.MUSCLE_STATE, topics.MUSCLE_JOINT_TORQUES, topics.AFFERENT_RATES,
              topics.SPINAL_ACTIVITY}
    counts = replay.topics()
    assert stages <= set(counts)
    assert counts[topics.MOCAP_MARKERS][1] == counts[topics.REFERENCE_JOINT_STATES][1] == 121
    assert counts[topics.JOINT_STATES][1] == run_length(SCENARIO)[1]   # 1 s


def test_cmc_tracks_the_ik_angles_within_two_degrees(replay):
    err = tracking_error_deg(replay)
    assert all(e < 2.0 for e in err.values()), err


def test_reserves_stay_below_ten_percent_of_the_muscle_torques(replay):
    reserve = read_joint_states(replay, topics.CNS_RESERVE_TORQUES).effort
    muscle = read_joint_states(replay, topics.MUSCLE_JOINT_TORQUES).effort
    ratio = rms(reserve) / rms(muscle)
    assert np.all(ratio < 0.1), ratio
    # and they act on the plant: its applied torque is muscles + reserves
    applied = read_joint_states(replay, topics.JOINT_STATES).effort
    np.testing.assert_allclose(applied[1:], (muscle + reserve)[:-1], rtol=0, atol=1e-9)


def test_activations_stay_in_bounds_and_rates_are_not_negative(replay):
    state = read_arrays(replay, topics.MUSCLE_STATE)
    a = state.values[:, :, state.fields.index("activation")]
    assert a.min() >= 0.01 - 1e-12 and a.max() <= 1.0 + 1e-12, (a.min(), a.max())
    rates = read_arrays(replay, topics.AFFERENT_RATES)
    assert np.all(rates.values >= 0.0)


def test_spinal_maps_are_p3_5_of_the_recorded_afferents(replay):
    assert_spinal_maps_are_p3_5(replay, "arm26")


@functools.lru_cache(maxsize=None)
def _inprocess():
    return run_inprocess(load_scenario(SCENARIO, markers_bag=BAG))


def test_the_same_bag_gives_the_same_output_data(replay):
    compared = assert_bag_equals_inprocess(replay, _inprocess())
    assert topics.CNS_COMMAND in compared and topics.SPINAL_ACTIVITY in compared
