"""The real Vicon recording of a human arm on the macaque arm scaled to that subject (issue "From
motion capture to spinal maps", item 3; docs/subjects.md): ``nmloop replay
bags/mocap/pyomeca-arm --body macaque-arm-pyomeca --set arm_dynamics.step_size=0.005`` (the
demo's run, which covers the whole 5.79 s) as the multi-process graph over the recording's first
0.5 s (:data:`PART`: the suite's time; the replay to the bag's end is test_replay_graph's), checked
from the output bag alone; and ``nmloop scale`` from the command line.

Tolerances: every stage is in the bag; q¹ within 2° RMS of q⁰ (the IK angles, interpolated
onto the steps) per joint; activations in [0.01, 1] (±1e-12); the plant's torque is the
muscles' plus the reserves' (1e-9 N m); afferent rates ≥ 0; the spinal maps are P 3.5 of the
recorded afferents (1e-12 relative); the graph's bag equals, bit for bit, the
in-process run on the same body. Reserves are reported, not bounded: the human pose lies on
the macaque's pronation and wrist limits, where passive forces need them (benchmarks/README.md).
"""
from __future__ import annotations

import functools

import numpy as np
import pytest
import yaml

from neuromuscular_bringup.bag_io import open_bag, read_arrays, read_joint_states
from neuromuscular_bringup.inprocess import run_inprocess
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

from conftest import (ROOT, assert_bag_equals_inprocess, assert_spinal_maps_are_p3_5, nmloop,
                      run_length, tracking_error_deg)

pytestmark = pytest.mark.graph

BAG = ROOT / "bags" / "mocap" / "pyomeca-arm"
BODY = "macaque-arm-pyomeca"
#: the demo's step: on the subject's arm the recording holds every check to 5 ms
#: (benchmarks/results/replay-exchange-step-pyomeca-subject-*.json)
STEP = "arm_dynamics.step_size=0.005"
#: the part of the recording replayed (the start of the shoulder's flexion)
PART = "arm_dynamics.duration=0.5"


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay") / "subject"
    proc = nmloop("replay", str(BAG), "--body", BODY, "--set", STEP, "--set", PART,
                  "--out", str(out), "--no-report", timeout=900)
    assert "scenario mocap-replay-macaque" in proc.stdout
    params = {p.stem: yaml.safe_load(p.read_text())[p.stem]["ros__parameters"]
              for p in (out / "params").glob("*.yaml")}
    return open_bag(out / "bag"), params


def test_the_run_is_on_the_subject_body_and_the_bag_holds_every_stage(replay):
    bag, params = replay
    for node in ("arm_dynamics", "muscle_model", "cns_controller", "inverse_kinematics",
                 "spindle_reflex", "afferent_mapper"):
        assert params[node]["body"] == BODY, node
    stages = {topics.MOCAP_MARKERS, topics.MOCAP_EMG, topics.REFERENCE_JOINT_STATES,
              topics.CNS_COMMAND, topics.CNS_RESERVE_TORQUES, topics.CNS_FILTERED_REFERENCE,
              topics.JOINT_STATES, topics.MUSCLE_STATE, topics.MUSCLE_JOINT_TORQUES,
              topics.AFFERENT_RATES, topics.SPINAL_ACTIVITY}
    counts = bag.topics()
    assert stages <= set(counts), stages - set(counts)
    _, messages = run_length("mocap-replay-macaque", overrides=[STEP, PART])
    assert messages == 101         # 0.5 s of the recording, end to end
    assert counts[topics.JOINT_STATES][1] == messages


def test_cmc_tracks_the_ik_angles_within_two_degrees(replay):
    err = tracking_error_deg(replay[0])
    assert all(e < 2.0 for e in err.values()), err


def test_activations_rates_torques_and_maps(replay):
    bag, _ = replay
    state = read_arrays(bag, topics.MUSCLE_STATE)
    a = state.values[:, :, state.fields.index("activation")]
    assert a.min() >= 0.01 - 1e-12 and a.max() <= 1.0 + 1e-12, (a.min(), a.max())
    assert read_arrays(bag, topics.AFFERENT_RATES).values.min() >= 0.0
    reserve = read_joint_states(bag, topics.CNS_RESERVE_TORQUES).effort
    muscle = read_joint_states(bag, topics.MUSCLE_JOINT_TORQUES).effort
    applied = read_joint_states(bag, topics.JOINT_STATES).effort
    np.testing.assert_allclose(applied[1:], (muscle + reserve)[:-1], rtol=0, atol=1e-9)
    assert_spinal_maps_are_p3_5(bag, BODY)


@functools.lru_cache(maxsize=None)
def _inprocess():
    return run_inprocess(load_scenario("mocap-replay-macaque", overrides=[STEP, PART],
                                       markers_bag=BAG, body=BODY))


def test_the_graph_equals_the_inprocess_run_on_the_subject_body(replay):
    compared = assert_bag_equals_inprocess(replay[0], _inprocess())
    assert topics.CNS_COMMAND in compared and topics.SPINAL_ACTIVITY in compared


def test_nmloop_scale_writes_a_body_and_refuses_to_overwrite_it(tmp_path):
    args = ("scale", str(BAG), "--body", "macaque-arm", "--settings",
            str(ROOT / "data" / "vicon-pyomeca" / "scaleSettings.xml"), "--name", "s1",
            "--out", str(tmp_path))
    proc = nmloop(*args)
    assert "humerus 2.938" in proc.stdout and "may be approximate" in proc.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == \
        ["s1.osim", "s1.paths.json", "s1.scale.json", "s1.yaml"]
    before = (tmp_path / "s1.yaml").read_text()
    again = nmloop(*args, check=False)
    assert again.returncode == 2 and f"{tmp_path / 's1.yaml'} exists" in again.stderr
    assert (tmp_path / "s1.yaml").read_text() == before
    bad = tmp_path / "bad.xml"
    bad.write_text("<OpenSimDocument><ScaleTool>")
    wrong = nmloop(*args[:5], str(bad), "--name", "s2", "--out", str(tmp_path), check=False)
    assert wrong.returncode == 2 and f"{bad}: not well-formed XML" in wrong.stderr
