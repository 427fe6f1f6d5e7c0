"""Rosbag-based integration tests: the forearm experiments of K 4.4 as the real 5-node graph.

Every test here starts real OS processes that talk over DDS (loopback, own domain), records
the run into a rosbag2 bag and asserts on what the bag holds.
"""
from __future__ import annotations

import numpy as np
import pytest

from neuromuscular_bringup.bag_io import open_bag, read_arrays, read_joint_states, topics as bag_topics
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

from conftest import assert_bag_equals_inprocess, run_length

pytestmark = pytest.mark.graph  # starts node processes that talk over DDS (make test-fast skips them)


def steps(case):
    """(exchange step s, messages per topic) of the forearm case: 2 s (case 4: 5 s) at the
    scenario's step_size."""
    return run_length("forearm", case)


def joint(bag, topic=topics.JOINT_STATES):
    return read_joint_states(bag, topic)


def field(bag, topic, name):
    series = read_arrays(bag, topic)
    return series.values[:, :, series.fields.index(name)], series.entities


@pytest.mark.parametrize("case, target, holding_force", [("1", 0.2, 18.01), ("2", 0.4, 35.30)])
def test_cases_1_and_2_reach_the_target_and_hold_it_with_the_flexor(runs, case, target,
                                                                     holding_force):
    bag = open_bag(runs.get(f"case{case}", "--case", case) / "bag")
    js = joint(bag)
    theta = js.position[:, 0]
    assert len(theta) == steps(case)[1]
    assert abs(theta[-1] - target) < 0.005                      # |θ(2 s) − θp| < 0.005 rad
    assert (theta.max() - target) / target < 0.02               # no overshoot beyond 2 %
    force, muscles = field(bag, topics.MUSCLE_STATE, "force")
    flexor, extensor = muscles.index("biceps"), muscles.index("triceps")
    assert force[-1, flexor] == pytest.approx(holding_force, rel=0.02)  # m g l sin θp / a
    assert force[-1, extensor] < 0.02 * holding_force           # extensor relaxed at θp
    spindle, _ = field(bag, topics.REFLEX_DRIVE, "spindle_output")
    assert np.all(spindle[:, extensor] == 0.0)                  # extensor spindle silent
    assert spindle[-1, flexor] == pytest.approx(2.2e-3 * target / 0.2, rel=0.05)  # Table 4.4


def test_every_topic_has_every_step_stamped_in_sim_time(runs):
    bag = open_bag(runs.get("case1", "--case", "1") / "bag")
    dt, count = steps("1")
    dt_ns = int(round(dt * 1e9))
    counts = bag_topics(bag)
    for topic in topics.graph_topics():
        assert counts[topic][1] == count, topic
    for topic, (msgtype, _) in counts.items():
        if msgtype == topics.ARRAY_TYPE:
            stamps = read_arrays(bag, topic).stamps_ns
        elif msgtype == topics.JOINT_STATE_TYPE:
            stamps = joint(bag, topic).stamps_ns
        else:
            continue
        np.testing.assert_array_equal(stamps, np.arange(count) * dt_ns, err_msg=topic)
    bag_times = [t for t, _ in bag.raw[topics.JOINT_STATES]]
    assert bag_times == list(np.arange(count) * dt_ns)         # bag time = sim time


def test_the_delayed_case_computes_exactly_what_the_models_compute_in_one_process(runs):
    """Lock-step over DDS with the 50 ms delay line of case 4 changes no number (every
    scenario's default case: test_graph_equals_inprocess.py)."""
    bag = open_bag(runs.get("case4", "--case", "4") / "bag")
    compared = assert_bag_equals_inprocess(bag, run_inprocess(load_scenario("forearm", "4")))
    assert topics.REFLEX_DRIVE in compared and topics.SPINAL_ACTIVITY in compared


def test_case_4_delay_makes_the_arm_fall_and_the_amplification_restores_the_hold(runs):
    js = joint(open_bag(runs.get("case4", "--case", "4") / "bag"))
    held = js.position[:, 0]
    dt, count = steps("4")
    assert count == round(5.0 / dt) + 1 and len(held) == count  # case 4 runs 5 s
    assert abs(held[-1] - 0.2) < 0.01
    assert np.all(np.abs(held) < 0.25)
    after = js.stamps_ns >= 1_000_000_000                        # hold gains of the delayed loop:
    assert np.all(np.abs(held[after] - 0.2) < 0.01)              # |θ − 0.2| < 0.01 from 1 s to 5 s
    fell = joint(open_bag(runs.get("case4_unamplified", "--case", "4", "--set",
                                   "cns_controller.delayed_gain_initial=1.0") / "bag"))
    assert np.max(np.abs(fell.position[:, 0])) > 0.5
    bag = open_bag(runs.get("case4", "--case", "4") / "bag")
    drive = read_arrays(bag, topics.REFLEX_DRIVE)
    i = drive.entities.index("biceps")
    ms = drive.values[:, i, drive.fields.index("spindle_output")]
    delayed = drive.values[:, i, drive.fields.index("delayed_output")]
    d = round(0.050 / dt)                                        # 50 ms, a whole number of steps
    assert d * dt == pytest.approx(0.050, abs=1e-12)
    np.testing.assert_array_equal(delayed[d:], ms[:-d])          # exactly d steps = 50 ms
    assert np.all(delayed[:d] == 0.0) and np.any(ms[:-d] != 0.0)


def test_case_5_external_force_needs_more_triceps_and_ends_in_co_activation(runs):
    f1, muscles = field(open_bag(runs.get("case1", "--case", "1") / "bag"), topics.MUSCLE_STATE, "force")
    f5, _ = field(open_bag(runs.get("case5", "--case", "5") / "bag"), topics.MUSCLE_STATE, "force")
    flexor, extensor = muscles.index("biceps"), muscles.index("triceps")
    assert f5[:, extensor].max() > f1[:, extensor].max() + 5.0
    assert f5[-1, flexor] > 1.0 and f5[-1, extensor] > 1.0


def _decoded(bag):
    out = {}
    for topic, (msgtype, _) in bag_topics(bag).items():
        if msgtype == topics.ARRAY_TYPE:
            s = read_arrays(bag, topic)
            out[topic] = (s.stamps_ns, s.entities, s.fields, s.values)
        elif msgtype == topics.JOINT_STATE_TYPE:
            s = joint(bag, topic)
            out[topic] = (s.stamps_ns, s.names, s.position, s.velocity, s.effort)
        else:
            out[topic] = [t for t, _ in bag.raw[topic]]
    return out


def _assert_same_bag_data(a, b):
    assert sorted(a) == sorted(b)
    for topic in a:
        for x, y in zip(a[topic], b[topic]):
            np.testing.assert_array_equal(np.asarray(x), np.asarray(y), err_msg=topic)


def test_two_runs_of_a_case_give_identical_bag_data(runs):
    first = _decoded(open_bag(runs.get("case1", "--case", "1") / "bag"))
    second = _decoded(open_bag(runs.get("case1_again", "--case", "1") / "bag"))
    _assert_same_bag_data(first, second)


def test_a_recorded_reference_bag_drives_the_cns_and_reproduces_the_run(runs):
    source = runs.get("case1", "--case", "1") / "bag"
    replay = open_bag(runs.get("case1_replayed", "--case", "1", "--bag", str(source)) / "bag")
    original = open_bag(source)
    np.testing.assert_array_equal(joint(replay, topics.REFERENCE_JOINT_STATES).position,
                                  joint(original, topics.REFERENCE_JOINT_STATES).position)
    np.testing.assert_array_equal(joint(replay).position, joint(original).position)


def test_sqlite3_storage_and_case_3(runs):
    out = runs.get("case3_sqlite", "--case", "3", "--storage", "sqlite3")
    assert list((out / "bag").glob("*.db3"))
    theta = joint(open_bag(out / "bag")).position[:, 0]
    assert theta[0] == pytest.approx(-0.2) and abs(theta[-1] - 0.2) < 0.005
