"""The floor graph (neuromuscular_bringup/floor_graph.py) carries exactly the real graph's
message pattern: the same recorded topics, types, message counts, stamps and message sizes
(array layouts and lengths, JointState names and filled arrays), with no model work. No
timing is asserted here (the speed figures are in benchmarks/README.md)."""
from __future__ import annotations

import pytest

from neuromuscular_bringup.bag_io import open_bag, read_messages, topics as bag_topics
from neuromuscular_bringup.floor_graph import (FloorError, done, floor_scenario, floor_specs,
                                               node_name_from_arguments)
from neuromuscular_bringup.graph import GraphRun
from neuromuscular_bringup.isolation import RunInfo
from neuromuscular_bringup.scenarios import load_scenario
from neuromuscular_common import topics

from conftest import next_domain_id


def shape(msgtype: str, msg) -> tuple:
    """What a message's size and layout are made of (not its values, not its stamp; the run
    id by its length: two runs have two ids)."""
    if msgtype == topics.JOINT_STATE_TYPE:
        return (tuple(msg.name), len(msg.position), len(msg.velocity), len(msg.effort),
                len(msg.header.frame_id))
    if msgtype == topics.ARRAY_TYPE:
        dims = tuple((d.label if i < 2 else len(d.label), d.size, d.stride)
                     for i, d in enumerate(msg.layout.dim))
        return dims, msg.layout.data_offset, len(msg.data)
    return (msgtype,)


def pattern(bag) -> dict[str, tuple[str, list[int], set[tuple]]]:
    """topic → (type, bag stamps of every message, the set of message shapes)."""
    out = {}
    for topic, (msgtype, _count) in bag_topics(bag).items():
        messages = read_messages(bag, topic)
        out[topic] = (msgtype, [t for t, _ in messages], {shape(msgtype, m) for _, m in messages})
    return out


def test_forearm_floor_rules_follow_the_nodes():
    s = load_scenario("forearm", "1")
    specs = floor_specs(s)
    muscles = specs["muscle_model"]["rules"]
    assert muscles[0] == {"inputs": [topics.JOINT_STATES], "outputs": [topics.MUSCLE_KINEMATICS]}
    assert set(muscles[1]["inputs"]) == {topics.REFLEX_DRIVE, topics.CNS_COMMAND,
                                         done(topics.MUSCLE_KINEMATICS)}
    # the torque the plant waits for goes out before the state the afferents read
    assert muscles[1]["outputs"] == [topics.MUSCLE_JOINT_TORQUES, topics.MUSCLE_STATE]
    assert specs["cns_controller"]["rules"][0]["outputs"] == [topics.CNS_COMMAND,
                                                             topics.REFERENCE_JOINT_STATES]
    assert specs["afferent_mapper"]["messages"][topics.SPINAL_ACTIVITY]["entities"] == \
        ["C5", "C6", "C7", "C8", "T1"]
    assert specs["arm_dynamics"]["last_step"] == round(2.0 / s.step_size)   # 2 s


def test_floor_rules_take_the_model_flags():
    arm = floor_specs(load_scenario("arm-bench", "1"))       # hill_mtu: joint damping
    assert arm["muscle_model"]["rules"][1]["outputs"][0] == topics.MUSCLE_JOINT_DAMPING
    assert arm["arm_dynamics"]["damping_topic"] == topics.MUSCLE_JOINT_DAMPING
    assert len(arm["muscle_model"]["messages"][topics.MUSCLE_STATE]["entities"]) == 39
    reflex = floor_specs(load_scenario("arm-stretch-reflex"))   # drive(k) after rates(k-1)
    assert done(topics.AFFERENT_RATES, 1) in reflex["spindle_reflex"]["rules"][0]["inputs"]


def test_floor_refuses_a_marker_replay():
    with pytest.raises(FloorError, match="ik"):
        floor_scenario(load_scenario("mocap-replay-arm26"))


def test_floor_node_takes_its_name_from_the_parameter_file(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("muscle_model:\n  ros__parameters: {floor: '{}'}\n")
    assert node_name_from_arguments(["x", "--ros-args", "--params-file", str(path)]) == \
        "muscle_model"
    with pytest.raises(FloorError, match="params-file"):
        node_name_from_arguments(["x"])


@pytest.mark.graph
@pytest.mark.parametrize("name", ["forearm", "torso-lyapunov"])   # muscles; a torque CNS + plant outputs
def test_floor_bag_has_the_real_graphs_message_pattern(runs, tmp_path, name):
    # the real runs shared with the other graph tests (test_graph_equals_inprocess's keys)
    key, args = ("case1", ("--case", "1")) if name == "forearm" else (name, ())
    real = open_bag(runs.get(key, *args, scenario=name) / "bag")
    scenario = load_scenario(name, "1" if name == "forearm" else None)
    floor = floor_scenario(scenario)
    # the floor runs under the real scenario's run label: run ids, and so messages, of one size
    GraphRun(floor, tmp_path / "floor", domain_id=next_domain_id(),
             run_info=RunInfo.for_scenario(scenario)).run()
    got, want = pattern(open_bag(tmp_path / "floor" / "bag")), pattern(real)
    assert set(got) == set(want)
    for topic, (msgtype, stamps, shapes) in want.items():
        assert got[topic][0] == msgtype, topic
        assert got[topic][1] == stamps, f"{topic}: message count or stamps differ"
        assert got[topic][2] == shapes, f"{topic}: message sizes differ"


@pytest.mark.graph
def test_floor_plant_takes_the_real_plants_parameter_types(tmp_path):
    """An integer duration (YAML ``1``), which the real plant takes as 1.0 s, runs the floor
    too (the floor plant declares the real plant's parameters: it crashed on the int)."""
    floor = floor_scenario(load_scenario("forearm", "1", ["arm_dynamics.duration=1"]))
    GraphRun(floor, tmp_path / "floor", domain_id=next_domain_id()).run()
    stamps = [t for t, _ in read_messages(open_bag(tmp_path / "floor" / "bag"), topics.JOINT_STATES)]
    step = load_scenario("forearm", "1").parameters["arm_dynamics"]["step_size"]
    assert len(stamps) == round(1 / step) + 1
