"""What a model publishes besides the fixed topics of its role: topic, message type, layout.

A plant kind may declare extra per-step outputs (e.g. the torso's base reaction) and a
controller kind declares everything it publishes; the node creates one publisher per
:class:`Output` and the in-process runner records the same tables, so neither needs to know
which body or law it runs.

Values: an ``ARRAY_TYPE`` output is an array of shape (len(entities), len(fields)); a
``JOINT_STATE_TYPE`` output is a :class:`JointValues` over the plant's joint names.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from . import topics
from .joint_state import JointStateMessage
from .stamped_array import ArrayMessage


@dataclass(frozen=True)
class Output:
    """One published topic of a model: its type and, for arrays, its entity and field names."""

    topic: str
    type: str = topics.ARRAY_TYPE
    entities: tuple[str, ...] = ()
    fields: tuple[str, ...] = ()


@dataclass(frozen=True)
class JointValues:
    """position / velocity / effort (each (n_joints,) or empty) of a JointState output."""

    position: Sequence[float] = ()
    velocity: Sequence[float] = ()
    effort: Sequence[float] = ()


class OutputPublishers:
    """One publisher per declared output on an rclpy node; ``publish`` sends a step's values."""

    def __init__(self, node: Any, outputs: Sequence[Output], qos: Any,
                 joint_names: Sequence[str]) -> None:
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray

        self.joint_names = tuple(joint_names)
        self.outputs = {o.topic: o for o in outputs}
        self.publishers = {
            o.topic: node.create_publisher(
                JointState if o.type == topics.JOINT_STATE_TYPE else Float64MultiArray, o.topic, qos)
            for o in outputs}
        # one message per publisher, refilled every step (labels and joint names set once)
        self.messages = {o.topic: ArrayMessage(o.entities, o.fields) for o in outputs
                         if o.type != topics.JOINT_STATE_TYPE}
        self.joint_messages = {o.topic: JointStateMessage(self.joint_names) for o in outputs
                               if o.type == topics.JOINT_STATE_TYPE}

    def publish(self, stamp_ns: int, values: Mapping[str, Any]) -> None:
        """Publish every output present in ``values`` (topic → value) for step ``stamp_ns``."""
        for topic, value in values.items():
            if topic in self.messages:
                msg = self.messages[topic].fill(stamp_ns, np.atleast_2d(value))
            else:
                msg = self.joint_messages[topic].fill(stamp_ns, value.position, value.velocity,
                                                      value.effort)
            self.publishers[topic].publish(msg)
