"""The reusable messages of the nodes (ArrayMessage, JointStateMessage) serialize to exactly the
bytes of a freshly built message, step after step (exact equality, no tolerance)."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("std_msgs")
from rclpy.serialization import serialize_message  # noqa: E402

from neuromuscular_common.joint_state import JointStateMessage, to_joint_state  # noqa: E402
from neuromuscular_common.stamped_array import ArrayMessage, to_message  # noqa: E402


def test_a_refilled_array_message_is_the_fresh_message():
    names, fields = ("bicep_lh", "bicep_sh", "tricep_lat"), ("force", "activation")
    message = ArrayMessage(names, fields)
    rng = np.random.default_rng(0)
    for k in range(3):
        values = rng.normal(size=(3, 2))
        assert serialize_message(message.fill(k * 1_000_000, values)) == \
            serialize_message(to_message(k * 1_000_000, names, fields, values))
    with pytest.raises(ValueError, match="shape"):
        message.fill(0, np.zeros((2, 2)))


def test_a_refilled_joint_state_is_the_fresh_message():
    names = ("shoulder", "elbow")
    message = JointStateMessage(names)
    for k, (q, v, e) in enumerate((([0.1, 0.2], [1.0, 2.0], [3.0, 4.0]), ((), (), [5.0, 6.0]))):
        stamp = 1_500_000_000 + k
        assert serialize_message(message.fill(stamp, q, v, e)) == \
            serialize_message(to_joint_state(stamp, names, q, v, e))
