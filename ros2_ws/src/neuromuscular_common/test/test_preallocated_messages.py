"""The reusable messages of the nodes (ArrayMessage, JointStateMessage) are, step after step,
exactly the freshly built message (exact equality of every field, no tolerance), and their CDR
round trip decodes to it.

The serialized bytes themselves are not compared: the rmw's CDR serializer leaves the alignment
padding (before a float64 sequence, after a string) uninitialized, so two serializations of one
message may differ in those bytes (CI saw it: 939 passed, this one failed on padding only)."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("std_msgs")
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402

from neuromuscular_common.joint_state import JointStateMessage, to_joint_state  # noqa: E402
from neuromuscular_common.stamped_array import ArrayMessage, to_message  # noqa: E402


def _assert_same_message(refilled, fresh) -> None:
    """Field-for-field equal, of equal serialized size, and equal after a CDR round trip."""
    assert refilled == fresh
    wire = serialize_message(refilled)
    assert len(wire) == len(serialize_message(fresh))
    assert deserialize_message(wire, type(fresh)) == fresh


def test_a_refilled_array_message_is_the_fresh_message():
    names, fields = ("bicep_lh", "bicep_sh", "tricep_lat"), ("force", "activation")
    message = ArrayMessage(names, fields)
    rng = np.random.default_rng(0)
    for k in range(3):
        values = rng.normal(size=(3, 2))
        _assert_same_message(message.fill(k * 1_000_000, values),
                             to_message(k * 1_000_000, names, fields, values))
    with pytest.raises(ValueError, match="shape"):
        message.fill(0, np.zeros((2, 2)))


def test_a_refilled_joint_state_is_the_fresh_message():
    names = ("shoulder", "elbow")
    message = JointStateMessage(names)
    for k, (q, v, e) in enumerate((([0.1, 0.2], [1.0, 2.0], [3.0, 4.0]), ((), (), [5.0, 6.0]))):
        stamp = 1_500_000_000 + k
        _assert_same_message(message.fill(stamp, q, v, e),
                             to_joint_state(stamp, names, q, v, e))
