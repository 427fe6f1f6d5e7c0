"""The run id on messages: written, read back from messages and from their CDR bytes, checked."""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from neuromuscular_common.joint_state import JointStateMessage, to_joint_state
from neuromuscular_common.run_identity import (ForeignMessage, RunCheck, array_run_id,
                                               cdr_array_run_id, cdr_joint_state_run_id,
                                               check_run_id, joint_state_run_id,
                                               set_array_run_id, set_joint_state_run_id)
from neuromuscular_common.cdr_stamps import cdr_array_stamp_ns, cdr_time_ns
from neuromuscular_common.stamped_array import ArrayMessage, from_message, to_message

RUN = "forearm_case1-4242-0badc0de"


@pytest.mark.parametrize("entities,fields", [(("biceps", "triceps"), ("force", "activation")),
                                             ((), ()), (("a",), ("xyz_long_field_name",))])
def test_an_array_carries_its_run_and_reads_the_same(entities, fields):
    values = np.arange(len(entities) * len(fields), dtype=float).reshape(len(entities), len(fields))
    msg = set_array_run_id(to_message(123_000_000, entities, fields, values), RUN)
    assert array_run_id(msg) == RUN
    assert [d.size for d in msg.layout.dim][2] == 1
    table = from_message(msg, "/t")
    assert (table.stamp_ns, table.entities, table.fields) == (123_000_000, entities, fields)
    np.testing.assert_array_equal(table.values, values)
    data = serialize_message(msg)
    assert cdr_array_run_id(data) == RUN
    assert cdr_array_stamp_ns(data) == 123_000_000
    # stamping again (a reused message) keeps one run dimension
    assert len(set_array_run_id(msg, RUN).layout.dim) == 3


def test_a_reused_array_message_keeps_its_run_dimension_when_refilled():
    reused = ArrayMessage(("m1", "m2"), ("f",))
    set_array_run_id(reused.msg, RUN)
    msg = reused.fill(5, np.ones((2, 1)))
    assert array_run_id(msg) == RUN and cdr_array_run_id(serialize_message(msg)) == RUN


def test_an_array_without_the_run_dimension_has_no_run():
    msg = to_message(0, ("a",), ("b",), np.zeros((1, 1)))
    assert array_run_id(msg) is None
    assert cdr_array_run_id(serialize_message(msg)) is None


@pytest.mark.parametrize("names", [("elbow",), ("shoulder_flex", "elbow", "wrist_dev_long")])
def test_a_joint_state_carries_its_run_in_the_frame_id(names):
    msg = set_joint_state_run_id(to_joint_state(7_000_000_001, names, np.ones(len(names))), RUN)
    assert joint_state_run_id(msg) == RUN
    data = serialize_message(msg)
    assert cdr_joint_state_run_id(data) == RUN
    assert cdr_time_ns(data) == 7_000_000_001
    reused = JointStateMessage(names)
    set_joint_state_run_id(reused.msg, RUN)
    assert cdr_joint_state_run_id(serialize_message(reused.fill(1, np.zeros(len(names))))) == RUN
    assert cdr_joint_state_run_id(serialize_message(to_joint_state(0, names))) == ""


def test_truncated_cdr_is_a_value_error():
    data = serialize_message(set_array_run_id(to_message(0, ("a",), ("b",), np.zeros((1, 1))), RUN))
    with pytest.raises(ValueError):
        cdr_array_run_id(data[:20])
    with pytest.raises(ValueError):
        cdr_joint_state_run_id(b"\x00\x01\x00\x00" + b"\x00" * 6)


def test_the_check_refuses_another_run_and_names_it_and_the_publishers():
    check = RunCheck(RUN, lambda topic: ["/cns_controller", "/stray", "/stray"])
    check.check("/cns/command", RUN)
    with pytest.raises(ForeignMessage) as err:
        check.check("/cns/command", "torso-3d-77-12345678")
    assert err.value.topic == "/cns/command"
    text = check.explain(err.value)
    assert "/cns/command" in text and "torso-3d-77-12345678" in text and RUN in text
    assert "/cns_controller" in text and "/stray (2 nodes of that name)" in text
    with pytest.raises(ForeignMessage, match=r"\(none\)"):
        check.check("/cns/command", None)       # a message that carries no run id


def test_a_node_started_by_hand_adopts_the_first_run_it_hears():
    check = RunCheck("", lambda topic: [])
    check.check("/joint_states", "")              # e.g. a test's own publisher, no run id
    check.check("/joint_states", None)
    with pytest.raises(ForeignMessage):
        check.check("/joint_states", RUN)
    adopting = RunCheck("", lambda topic: [])
    adopting.check("/joint_states", RUN)
    adopting.check("/muscle/state", RUN)
    with pytest.raises(ForeignMessage):
        adopting.check("/muscle/state", "other")


def test_a_clock_topic_with_two_publishers_is_refused():
    check = RunCheck(RUN, lambda topic: ["/arm_dynamics", "/arm_dynamics"])
    check.check_single_publisher("/clock", 1)
    with pytest.raises(ForeignMessage, match=r"/clock: 2 publishers") as err:
        check.check_single_publisher("/clock", 2)
    assert "/arm_dynamics (2 nodes of that name)" in check.explain(err.value)


def test_a_publisher_discovery_has_not_named_yet_is_told_apart():
    names = ["/cns_controller", "_NODE_NAMESPACE_UNKNOWN_/_NODE_NAME_UNKNOWN_"]
    check = RunCheck(RUN, lambda topic: names)
    assert not check.publishers_named("/cns/command")
    names[1] = "/stray_publisher"
    assert check.publishers_named("/cns/command")


@pytest.mark.parametrize("bad", ["a,b", "with space", "tab\there"])
def test_a_run_id_is_a_label(bad):
    with pytest.raises(ValueError, match="run_id"):
        check_run_id(bad)
